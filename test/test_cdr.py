"""The node's serialized-message path: the same values and checks as the message path."""

import math
import struct

from builtin_interfaces.msg import Time
from geometry_msgs.msg import (Twist, TwistStamped, Vector3, Vector3Stamped, Wrench,
                               WrenchStamped)
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import get_typestore, Stores
from std_msgs.msg import Header

from tire_force_node.messages import cdr, conversion
from tire_force_node.node.raw_endpoints import read_input

NS = 1_000_000_000
RCLPY = conversion.MessageClasses(time=Time, header=Header, vector3=Vector3, wrench=Wrench,
                                  wrench_stamped=WrenchStamped, vector3_stamped=Vector3Stamped,
                                  twist=Twist, twist_stamped=TwistStamped)
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
#: frame_id lengths 0..16 put the first float64 at every padding (0 to 7 bytes).
FRAMES = [''.join('abcdefghijklmnopq'[:n]) for n in range(17)] + ['räder/vorn']


def slip_msg(frame_id, sec=12, nanosec=345, x=-0.125, y=0.0625, z=0.01):
    msg = Vector3Stamped()
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
    msg.vector.x, msg.vector.y, msg.vector.z = x, y, z
    return msg


@pytest.mark.parametrize('frame_id', FRAMES)
def test_serialized_inputs_read_as_the_messages(frame_id):
    slip = slip_msg(frame_id)
    assert conversion.slip_from_cdr(serialize_message(slip)) == conversion.slip_from_msg(slip)
    load = conversion.build_wrench_stamped(RCLPY, 7 * NS + 9, frame_id, 1.5, -2.5, 4321.0,
                                           0.75)
    load.wrench.torque.x = 99.0  # fields the node ignores stay ignored
    assert conversion.load_from_cdr(serialize_message(load)) == (7 * NS + 9, 4321.0)
    twist = TwistStamped()
    twist.header.frame_id = frame_id
    twist.header.stamp.sec = 3
    twist.twist.linear.x, twist.twist.linear.y, twist.twist.angular.z = 17.5, 1.0, 2.0
    assert conversion.speed_from_cdr(serialize_message(twist)) == (3 * NS, 17.5)
    assert conversion.speed_from_msg(twist) == (3 * NS, 17.5)


@pytest.mark.parametrize('little_endian', [True, False], ids=['little', 'big'])
def test_bytes_of_another_serializer_in_both_byte_orders(little_endian):
    # rosbags writes big-endian CDR too, which rclpy never does.
    types = TYPESTORE.types
    msg = types['geometry_msgs/msg/Vector3Stamped'](
        header=types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=5, nanosec=6), frame_id='fl'),
        vector=types['geometry_msgs/msg/Vector3'](x=0.25, y=-0.5, z=0.125))
    data = bytes(TYPESTORE.serialize_cdr(msg, 'geometry_msgs/msg/Vector3Stamped',
                                         little_endian=little_endian))
    assert data[:2] == (b'\x00\x01' if little_endian else b'\x00\x00')
    assert conversion.slip_from_cdr(data) == conversion.SlipInput(5 * NS + 6, 0.25, -0.5,
                                                                  0.125)


@pytest.mark.parametrize('frame_id', FRAMES)
def test_output_bytes_deserialize_to_the_built_message(frame_id):
    args = (1_700_000_000 * NS + 123_456_789, frame_id, -1200.5, 300.25, 4000.0, -12.0)
    data = conversion.wrench_stamped_cdr(*args)
    assert deserialize_message(data, WrenchStamped) == conversion.build_wrench_stamped(
        RCLPY, *args)
    assert TYPESTORE.deserialize_cdr(data, 'geometry_msgs/msg/WrenchStamped') \
        .wrench.torque.z == -12.0


@pytest.mark.parametrize('frame_id', FRAMES)
def test_estimator_output_bytes_deserialize_to_the_built_messages(frame_id):
    stamp = 1_700_000_000 * NS + 987_654_321
    cases = [
        (conversion.load_cdr(stamp, frame_id, 4321.5), WrenchStamped,
         conversion.build_load_msg(RCLPY, stamp, frame_id, 4321.5)),
        (conversion.speed_cdr(stamp, frame_id, -12.25), TwistStamped,
         conversion.build_speed_msg(RCLPY, stamp, frame_id, -12.25)),
        (conversion.slip_cdr(stamp, frame_id, 0.05, -0.125, 0.0175), Vector3Stamped,
         conversion.build_slip_msg(RCLPY, stamp, frame_id, 0.05, -0.125, 0.0175))]
    for data, msg_type, built in cases:
        assert deserialize_message(data, msg_type) == built
    # The fields land where the node reads them (x forward speed, z load; kappa, alpha, camber).
    assert deserialize_message(cases[0][0], WrenchStamped).wrench.force.z == 4321.5
    assert deserialize_message(cases[1][0], TwistStamped).twist.linear.x == -12.25
    assert conversion.slip_from_cdr(cases[2][0]) == conversion.SlipInput(stamp, 0.05, -0.125,
                                                                         0.0175)


def test_output_writer_stays_right_past_its_frame_cache():
    for n in range(200):  # more frame_ids than the writer caches
        frame_id = f'wheel_{n}'
        msg = deserialize_message(conversion.wrench_stamped_cdr(n, frame_id, n, 0, 0, 0),
                                  WrenchStamped)
        assert (msg.header.frame_id, msg.header.stamp.nanosec, msg.wrench.force.x) == \
            (frame_id, n, float(n))


@pytest.mark.parametrize('field, value, name', [
    ('x', math.nan, 'slip ratio'), ('y', math.inf, 'slip angle'), ('z', -math.inf, 'camber')])
def test_serialized_non_finite_slip_rejected_naming_the_field(field, value, name):
    data = serialize_message(slip_msg('fl', **{field: value}))
    with pytest.raises(conversion.InputError, match=name):
        conversion.slip_from_cdr(data)


def test_serialized_negative_stamp_rejected():
    with pytest.raises(conversion.InputError, match='invalid header stamp -1'):
        conversion.slip_from_cdr(serialize_message(slip_msg('fl', sec=-1)))


def test_malformed_bytes_rejected_with_the_reason():
    data = serialize_message(slip_msg('front_left'))
    for cut in (3, 10, 16, len(data) - 1):
        with pytest.raises(conversion.InputError, match='malformed message'):
            conversion.slip_from_cdr(data[:cut])
    # A string length that runs past the end, and the impossible length 0 (no NUL).
    for length in (10**6, 0):
        bad = data[:12] + struct.pack('<I', length) + data[16:]
        with pytest.raises(conversion.InputError, match='malformed message.*frame_id'):
            conversion.slip_from_cdr(bad)


def test_other_encodings_go_to_the_middleware_or_are_rejected():
    data = serialize_message(slip_msg('fl'))
    xcdr2 = b'\x00\x11' + data[2:]  # XCDR2 little-endian: not read here
    with pytest.raises(cdr.UnsupportedEncoding, match='0011'):
        conversion.slip_from_cdr(xcdr2)
    with pytest.raises(conversion.InputError, match='not plain CDR.*not deserializable'):
        read_input(xcdr2, conversion.slip_from_cdr, Vector3Stamped, conversion.slip_from_msg)
    # Fast CDR reads parameter-list encapsulation (00 03) with the same layout: the
    # fallback gives the same input as the direct path.
    parameter_list = b'\x00\x03' + data[2:]
    assert read_input(parameter_list, conversion.slip_from_cdr, Vector3Stamped,
                      conversion.slip_from_msg) == conversion.slip_from_cdr(data)
