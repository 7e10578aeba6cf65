"""
The standard vehicle topics read into the estimator's inputs: JointState, Imu, Odometry.

Shared by the node ``tire_slip_estimator`` and the offline tool ``tire_force_estimate``
(by field name, so rclpy's and rosbags' message objects alike), with the same checks:

* ``sensor_msgs/JointState``: name[], velocity[] (rad/s), position[] (rad); per joint the
  estimator's :class:`~tire_force_node.estimation.joints.JointReader` decides what is
  missing;
* ``sensor_msgs/Imu``: linear_acceleration (the specific force, REP 145, m/s^2) and
  angular_velocity.z (yaw rate, rad/s), body frame;
* ``nav_msgs/Odometry``: twist.twist.linear.x, .y (m/s) and twist.twist.angular.z (rad/s),
  in the child frame.

Every message needs a non-zero header stamp (the inputs are aligned by stamp) and finite
values; otherwise ``InputError`` says which field.
"""

from __future__ import annotations

import math
from typing import Any, Sequence, Tuple

from tire_force_node.messages.conversion import InputError, stamp_ns

JOINT_STATE = 'sensor_msgs/msg/JointState'
IMU = 'sensor_msgs/msg/Imu'
ODOMETRY = 'nav_msgs/msg/Odometry'
#: The values of each IMU and odometry row, in order.
IMU_FIELDS = ('linear_acceleration.x', 'linear_acceleration.y', 'linear_acceleration.z',
              'angular_velocity.z')
ODOM_FIELDS = ('twist.twist.linear.x', 'twist.twist.linear.y', 'twist.twist.angular.z')


def _stamp(msg: Any) -> int:
    stamp = stamp_ns(msg.header)
    if stamp == 0:
        raise InputError('header stamp is zero: inputs are aligned by stamp, so every '
                         'message must be stamped')
    return stamp


def _row(msg: Any, fields: Sequence[str]) -> Tuple[float, ...]:
    row = []
    for field in fields:
        value = msg
        for part in field.split('.'):
            value = getattr(value, part)
        number = float(value)
        if not math.isfinite(number):
            raise InputError(f'{field} is {number} (not finite)')
        row.append(number)
    return tuple(row)


def imu_from_msg(msg: Any) -> Tuple[int, Tuple[float, ...]]:
    """Return (stamp ns, (f_x, f_y, f_z m/s^2, yaw rate rad/s)) of an Imu message."""
    return _stamp(msg), _row(msg, IMU_FIELDS)


def odom_from_msg(msg: Any) -> Tuple[int, Tuple[float, ...]]:
    """Return (stamp ns, (vx, vy m/s, yaw rate rad/s)) of an Odometry message."""
    return _stamp(msg), _row(msg, ODOM_FIELDS)


def joint_state_from_msg(msg: Any) -> Tuple[int, Sequence[str], Sequence[float],
                                            Sequence[float]]:
    """Return (stamp ns, names, velocities, positions) of a JointState message."""
    return _stamp(msg), list(msg.name), msg.velocity, msg.position
