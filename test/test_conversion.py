"""Message conversion: the same code reads and builds rclpy and rosbags messages."""

import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Vector3, Vector3Stamped, Wrench, WrenchStamped
import pytest
from rosbags.typesys import get_typestore, Stores
from std_msgs.msg import Header

from tire_force_node.messages import conversion

RCLPY = conversion.MessageClasses(time=Time, header=Header, vector3=Vector3, wrench=Wrench,
                                  wrench_stamped=WrenchStamped)
_TYPES = get_typestore(Stores.ROS2_JAZZY).types
ROSBAGS = conversion.MessageClasses(
    time=_TYPES['builtin_interfaces/msg/Time'], header=_TYPES['std_msgs/msg/Header'],
    vector3=_TYPES['geometry_msgs/msg/Vector3'], wrench=_TYPES['geometry_msgs/msg/Wrench'],
    wrench_stamped=_TYPES['geometry_msgs/msg/WrenchStamped'])


@pytest.mark.parametrize('classes', [RCLPY, ROSBAGS], ids=['rclpy', 'rosbags'])
def test_build_and_read_back_wrench(classes):
    msg = conversion.build_wrench_stamped(classes, 12 * 10**9 + 345, 'front_left',
                                          1.0, -2.0, 4000.0, 3.5)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (12, 345)
    assert msg.header.frame_id == 'front_left'
    assert (msg.wrench.torque.x, msg.wrench.torque.y) == (0.0, 0.0)
    assert conversion.wrench_from_msg(msg) == (12 * 10**9 + 345, 1.0, -2.0, 4000.0, 3.5)


def test_slip_fields_and_rejections():
    msg = Vector3Stamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 3, 5
    msg.vector.x, msg.vector.y, msg.vector.z = -0.1, 0.02, 0.01
    assert conversion.slip_from_msg(msg) == conversion.SlipInput(3 * 10**9 + 5, -0.1, 0.02,
                                                                 0.01)
    msg.vector.y = math.nan
    with pytest.raises(conversion.InputError, match='slip angle'):
        conversion.slip_from_msg(msg)
    msg.vector.y = 0.0
    msg.header.stamp.sec = -1
    with pytest.raises(conversion.InputError, match='stamp'):
        conversion.slip_from_msg(msg)


def test_load_keeps_negative_and_rejects_infinite():
    msg = WrenchStamped()
    msg.wrench.force.z = -50.0
    assert conversion.load_from_msg(msg) == (0, -50.0)
    assert conversion.published_load(-50.0) == 0.0
    msg.wrench.force.z = math.inf
    with pytest.raises(conversion.InputError, match='normal load'):
        conversion.load_from_msg(msg)
