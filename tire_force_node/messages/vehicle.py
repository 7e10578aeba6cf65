"""
The standard vehicle topics read into the estimator's inputs: JointState, Imu, Odometry.

Shared by the node ``tire_slip_estimator`` and the offline tool ``tire_force_estimate``
(by field name, so rclpy's and rosbags' message objects alike), with the same checks:

* ``sensor_msgs/JointState``: name[], velocity[] (rad/s), position[] (rad); per joint the
  estimator's :class:`~tire_force_node.estimation.joints.JointReader` decides what is
  missing;
* ``sensor_msgs/Imu``: linear_acceleration (the specific force, REP 145, m/s^2) and
  angular_velocity (rad/s) in the sensor frame, and the orientation when it is provided
  (REP 145: ``orientation_covariance[0]`` is not -1, and the quaternion is not all zero),
  as the up direction (the world's +z)
  in the sensor frame: 1 - 2(x^2 + y^2) etc. of the quaternion's rotation matrix, so that
  rows interpolate smoothly and carry no yaw;
* ``nav_msgs/Odometry``: twist.twist.linear.x, .y (m/s) and twist.twist.angular.z (rad/s),
  in the child frame, and the up direction of the pose's orientation in the child frame
  (an all-zero quaternion, as some stacks leave it, reads as level).

Every message needs a non-zero header stamp (the inputs are aligned by stamp) and finite
values; an orientation used must be a unit quaternion (within :data:`UNIT_TOLERANCE`);
otherwise ``InputError`` says which field.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple, Sequence, Tuple

from tire_force_node.messages import cdr
from tire_force_node.messages.conversion import InputError, stamp_from_fields, stamp_ns

JOINT_STATE = 'sensor_msgs/msg/JointState'
IMU = 'sensor_msgs/msg/Imu'
ODOMETRY = 'nav_msgs/msg/Odometry'
#: The message fields read into each IMU and odometry row, in order.
IMU_FIELDS = ('linear_acceleration.x', 'linear_acceleration.y', 'linear_acceleration.z',
              'angular_velocity.x', 'angular_velocity.y', 'angular_velocity.z')
ODOM_FIELDS = ('twist.twist.linear.x', 'twist.twist.linear.y', 'twist.twist.angular.z')
#: The row's values after the fields: the up direction (x, y, z) in the message's frame,
#: then (IMU only) 1 where the orientation is provided, 0 where not.
IMU_WIDTH = len(IMU_FIELDS) + 4
ODOM_WIDTH = len(ODOM_FIELDS) + 3
#: Largest | |q| - 1 | of an orientation quaternion accepted.
UNIT_TOLERANCE = 1e-3


def _stamp(msg: Any) -> int:
    return _nonzero(stamp_ns(msg.header))


def _nonzero(stamp: int) -> int:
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


def up_direction(quaternion: Any, field: str, zero_is_level: bool = False
                 ) -> Tuple[float, float, float]:
    """
    Return the world's +z in the frame a unit quaternion (x, y, z, w) orients, or raise.

    It is the third row of the rotation matrix: (2(xz - wy), 2(yz + wx), 1 - 2(x^2 + y^2)).
    """
    x, y, z, w = (float(getattr(quaternion, name)) for name in 'xyzw')
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not math.isfinite(norm):
        raise InputError(f'{field} is not finite')
    if norm == 0.0 and zero_is_level:
        return 0.0, 0.0, 1.0
    if abs(norm - 1.0) > UNIT_TOLERANCE:
        raise InputError(f'{field} is not a unit quaternion (norm {norm:.6g})')
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return 2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)


def imu_from_msg(msg: Any) -> Tuple[int, Tuple[float, ...]]:
    """
    Return (stamp ns, row) of an Imu message, ``IMU_WIDTH`` values.

    The row: f_x, f_y, f_z (m/s^2), angular velocity x, y, z (rad/s), the up direction in
    the sensor frame (level (0, 0, 1) when no orientation is provided), provided (1 or 0).
    """
    return _imu_row(_stamp(msg), _row(msg, IMU_FIELDS), msg.orientation,
                    float(msg.orientation_covariance[0]))


def _imu_row(stamp: int, row: Tuple[float, ...], orientation: Any,
             covariance_0: float) -> Tuple[int, Tuple[float, ...]]:
    # An all-zero quaternion is a driver that never set it: no orientation, as REP 145's -1.
    provided = covariance_0 != -1.0 and any(
        float(getattr(orientation, name)) != 0.0 for name in 'xyzw')
    up = up_direction(orientation, 'orientation') if provided else (0.0, 0.0, 1.0)
    return stamp, row + up + (1.0 if provided else 0.0,)


def odom_from_msg(msg: Any) -> Tuple[int, Tuple[float, ...]]:
    """Return (stamp ns, (vx, vy m/s, yaw rate rad/s, up x, y, z)) of an Odometry message."""
    if len(msg.child_frame_id.encode()) + 1 > cdr.MAX_FRAME_ID_BYTES:
        raise InputError(f'malformed message: a child_frame_id of {len(msg.child_frame_id)} '
                         f'characters: longer than the {cdr.MAX_FRAME_ID_BYTES} bytes allowed')
    return _stamp(msg), _row(msg, ODOM_FIELDS) + up_direction(
        msg.pose.pose.orientation, 'pose.pose.orientation', zero_is_level=True)


class _Quaternion(NamedTuple):
    x: float
    y: float
    z: float
    w: float


#: float64 fields of a serialized Imu after its header: orientation (4), its covariance
#: (9), angular_velocity (3), its covariance (9), linear_acceleration (3), its covariance.
_IMU_FLOATS = 37
#: ... of an Odometry after its header and child_frame_id: pose (position 3, orientation
#: 4, covariance 36), then twist (linear 3, angular 3, covariance 36).
_ODOM_FLOATS = 85


def _checked(fields: Sequence[str], values: Sequence[float]) -> Tuple[float, ...]:
    for field, value in zip(fields, values):
        if not math.isfinite(value):
            raise InputError(f'{field} is {value} (not finite)')
    return tuple(values)


def imu_from_cdr(data: bytes) -> Tuple[int, Tuple[float, ...]]:
    """
    Read serialized Imu bytes (plain CDR) as :func:`imu_from_msg` reads the message.

    Raises ``InputError`` as it does (``malformed message: ...`` for bytes too short), and
    ``cdr.UnsupportedEncoding`` for another encoding (deserialize and use the msg form).
    """
    try:
        sec, nanosec, v = cdr.read_after_strings(data, 1, _IMU_FLOATS)
    except cdr.MalformedMessage as error:
        raise InputError(f'malformed message: {error}') from None
    row = _checked(IMU_FIELDS, v[25:28] + v[13:16])
    return _imu_row(_nonzero(stamp_from_fields(sec, nanosec)), row, _Quaternion(*v[0:4]), v[4])


def odom_from_cdr(data: bytes) -> Tuple[int, Tuple[float, ...]]:
    """Read serialized Odometry bytes as :func:`odom_from_msg` (see :func:`imu_from_cdr`)."""
    try:
        sec, nanosec, v = cdr.read_after_strings(data, 2, _ODOM_FLOATS)
    except cdr.MalformedMessage as error:
        raise InputError(f'malformed message: {error}') from None
    row = _checked(ODOM_FIELDS, (v[43], v[44], v[48]))
    return _nonzero(stamp_from_fields(sec, nanosec)), row + up_direction(
        _Quaternion(*v[3:7]), 'pose.pose.orientation', zero_is_level=True)


def joint_state_from_msg(msg: Any) -> Tuple[int, Sequence[str], Sequence[float],
                                            Sequence[float]]:
    """Return (stamp ns, names, velocities, positions) of a JointState message."""
    return _stamp(msg), list(msg.name), msg.velocity, msg.position
