"""The estimator's serialized Imu and Odometry readers against the message readers."""

import math

from nav_msgs.msg import Odometry
import pytest
from rclpy.serialization import serialize_message
from rosbags.typesys import get_typestore, Stores
from sensor_msgs.msg import Imu

from tire_force_node.messages import cdr, vehicle
from tire_force_node.messages.conversion import InputError

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def with_fields(msg, fields):
    """Return ``msg`` with each dotted field of ``fields`` (``'a.b': value``) set."""
    for name, value in fields.items():
        target, attribute = msg, name.split('.')
        for part in attribute[:-1]:
            target = getattr(target, part)
        setattr(target, attribute[-1], value)
    return msg


def imu(frame_id='imu_link', **fields):
    msg = Imu()
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1_700_000_000, 250_000_000
    msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = \
        0.5, -2.25, 9.75
    msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = 0.01, -0.02, 0.3
    # About 3 degrees of roll: up = (0, sin, cos) in the sensor frame.
    msg.orientation.x, msg.orientation.w = math.sin(0.026), math.cos(0.026)
    return with_fields(msg, fields)


def odom(frame_id='odom', child='base_link', **fields):
    msg = Odometry()
    msg.header.frame_id, msg.child_frame_id = frame_id, child
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1_700_000_000, 5
    msg.twist.twist.linear.x, msg.twist.twist.linear.y = 14.5, -0.35
    msg.twist.twist.angular.z = 0.125
    msg.twist.twist.linear.z, msg.twist.twist.angular.x = 99.0, 77.0  # not read
    msg.pose.pose.orientation.y, msg.pose.pose.orientation.w = math.sin(0.01), math.cos(0.01)
    msg.pose.pose.position.x = 1234.5
    return with_fields(msg, fields)


@pytest.mark.parametrize('frame_id', ['', 'a', 'imu', 'imu_lin', 'imu_link', 'x' * 13])
def test_imu_bytes_read_as_the_message(frame_id):
    msg = imu(frame_id)
    stamp, row = vehicle.imu_from_cdr(serialize_message(msg))
    assert (stamp, row) == vehicle.imu_from_msg(msg)
    assert stamp == 1_700_000_000_250_000_000
    assert row[:6] == (0.5, -2.25, 9.75, 0.01, -0.02, 0.3)  # specific force first, then rates
    assert row[6:9] == pytest.approx((0.0, math.sin(0.052), math.cos(0.052)))
    assert row[9] == 1.0


def test_imu_without_orientation_reads_level_as_the_message():
    for msg in (imu(**{'orientation.x': 0.0, 'orientation.w': 0.0}), imu()):
        if msg.orientation.w != 0.0:
            msg.orientation_covariance[0] = -1.0  # REP 145: no orientation
        stamp, row = vehicle.imu_from_cdr(serialize_message(msg))
        assert row == vehicle.imu_from_msg(msg)[1]
        assert row[6:] == (0.0, 0.0, 1.0, 0.0)


@pytest.mark.parametrize('frame_id, child', [('', ''), ('odom', 'base_link'),
                                             ('o', 'base_footprint_x'), ('map' * 5, 'b')])
def test_odometry_bytes_read_as_the_message(frame_id, child):
    msg = odom(frame_id, child)
    stamp, row = vehicle.odom_from_cdr(serialize_message(msg))
    assert (stamp, row) == vehicle.odom_from_msg(msg)
    assert row[:3] == (14.5, -0.35, 0.125)
    assert row[3:] == pytest.approx((-math.sin(0.02), 0.0, math.cos(0.02)))


def test_big_endian_bytes_read_alike():
    for message, type_name, read, reference in (
            (imu(), 'sensor_msgs/msg/Imu', vehicle.imu_from_cdr, vehicle.imu_from_msg),
            (odom(), 'nav_msgs/msg/Odometry', vehicle.odom_from_cdr, vehicle.odom_from_msg)):
        little = serialize_message(message)
        parsed = TYPESTORE.deserialize_cdr(little, type_name)
        big = bytes(TYPESTORE.serialize_cdr(parsed, type_name, little_endian=False))
        assert big[:2] == b'\x00\x00'
        assert read(big) == reference(message)


@pytest.mark.parametrize('read, message, field', [
    (vehicle.imu_from_cdr, imu(**{'linear_acceleration.y': math.nan}),
     'linear_acceleration.y'),
    (vehicle.imu_from_cdr, imu(**{'angular_velocity.z': math.inf}), 'angular_velocity.z'),
    (vehicle.odom_from_cdr, odom(**{'twist.twist.linear.y': -math.inf}),
     'twist.twist.linear.y'),
    (vehicle.odom_from_cdr, odom(**{'twist.twist.angular.z': math.nan}),
     'twist.twist.angular.z')])
def test_non_finite_field_refused_naming_it(read, message, field):
    with pytest.raises(InputError, match=field.replace('.', r'\.')):
        read(serialize_message(message))


def test_bad_orientation_and_zero_stamp_refused_as_the_message():
    bad = imu(**{'orientation.x': 0.5, 'orientation.w': 0.5})  # norm 0.71
    with pytest.raises(InputError, match='orientation is not a unit quaternion'):
        vehicle.imu_from_cdr(serialize_message(bad))
    zero = odom()
    zero.header.stamp.sec = zero.header.stamp.nanosec = 0
    with pytest.raises(InputError, match='header stamp is zero'):
        vehicle.odom_from_cdr(serialize_message(zero))
    with pytest.raises(InputError, match='child_frame_id of 300 characters'):
        vehicle.odom_from_msg(odom(child='c' * 300))
    with pytest.raises(InputError, match='malformed message: a string of 301 bytes'):
        vehicle.odom_from_cdr(serialize_message(odom(child='c' * 300)))


@pytest.mark.parametrize('cut', [3, 10, 20, 100, -1])
def test_truncated_bytes_are_malformed(cut):
    data = serialize_message(odom())
    with pytest.raises(InputError, match='malformed message'):
        vehicle.odom_from_cdr(data[:cut])
    with pytest.raises(InputError, match='malformed message'):
        vehicle.imu_from_cdr(serialize_message(imu())[:cut])


def test_other_encoding_left_to_the_middleware():
    data = b'\x00\x07\x00\x00' + serialize_message(imu())[4:]
    with pytest.raises(cdr.UnsupportedEncoding):
        vehicle.imu_from_cdr(data)
