"""
Helpers of the estimator tests: bags of a car's standard topics, written with rosbags.

A drive of the demo car (config/vehicle_pair.yaml): a steady left turn at 15 m/s on a
50 m radius, then braking in the turn at 6 m/s^2. The wheel speeds are those of chosen
slip ratios (KAPPA_TURN, KAPPA_BRAKE) over the rigid-body wheel-centre speeds, and the
odometry velocity is linear in time within each phase, so the 50 Hz odometry interpolated
at a 100 Hz joint_states stamp is exact and the estimated slip ratios are the chosen ones.
Stamps: joint_states at 100 Hz, IMU at 200 Hz, odometry at 50 Hz, on one clock from T0.
"""

import math

from bag_test_utils import write_messages
import numpy as np
from tire_force_node.bag.store import TYPESTORE
from tire_force_node.estimation import build_config
from tire_force_node.estimation.kinematics import wheel_frame_velocity
from tire_force_node.messages.vehicle import IMU, JOINT_STATE, ODOMETRY

NS = 1_000_000_000
T0 = 1 * NS
G = 9.81
TURN_S = 1.0
SPEED = 15.0
YAW_RATE = 0.3
BRAKING = 6.0
KAPPA_TURN = np.array([0.0, 0.0, 0.01, 0.01])
KAPPA_BRAKE = np.array([-0.08, -0.08, -0.05, -0.05])
STEERING = math.atan(2.7 / 50.0)
WHEELS = ('front_left', 'front_right', 'rear_left', 'rear_right')
_TYPES = TYPESTORE.types


def motion(t):
    """Return (vx, vy, yaw rate, f_x, f_y, f_z) of the drive at times ``t`` (s from T0)."""
    t = np.asarray(t, dtype=float)
    braking = np.maximum(t - TURN_S, 0.0)
    vx = SPEED - BRAKING * braking
    vy = np.full_like(t, 0.1)
    r = np.full_like(t, YAW_RATE)
    fx = np.where(t > TURN_S, -BRAKING, 0.0)
    return vx, vy, r, fx, vx * r, np.full_like(t, G)


def wheel_speeds(t, radius=0.3):
    """Return the wheel joint velocities (N, 4), rad/s, of the drive's chosen slip ratios."""
    vx, vy, r, *_ = motion(t)
    config = build_config({})
    steering = np.tile([STEERING, STEERING, 0.0, 0.0], (len(vx), 1))
    v_x, _ = wheel_frame_velocity(config.x, config.y, vx, vy, r, steering)
    kappa = np.where((np.asarray(t) > TURN_S)[:, None], KAPPA_BRAKE, KAPPA_TURN)
    return v_x * (1.0 + kappa) / radius


def _header(stamp, frame):
    sec, nanosec = divmod(int(stamp), NS)
    return _TYPES['std_msgs/msg/Header'](
        stamp=_TYPES['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec), frame_id=frame)


def _vector(x, y, z):
    return _TYPES['geometry_msgs/msg/Vector3'](x=float(x), y=float(y), z=float(z))


def joint_state_msg(stamp, names, velocity, position):
    """Return a rosbags JointState."""
    return _TYPES[JOINT_STATE](header=_header(stamp, ''), name=list(names),
                               position=np.array(position, dtype=float),
                               velocity=np.array(velocity, dtype=float),
                               effort=np.zeros(0))


def imu_msg(stamp, fx, fy, fz, yaw_rate):
    """Return a rosbags Imu with the specific force and yaw rate given."""
    return _TYPES[IMU](
        header=_header(stamp, 'imu_link'),
        orientation=_TYPES['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0),
        orientation_covariance=np.zeros(9), angular_velocity=_vector(0.0, 0.0, yaw_rate),
        angular_velocity_covariance=np.zeros(9), linear_acceleration=_vector(fx, fy, fz),
        linear_acceleration_covariance=np.zeros(9))


def odom_msg(stamp, vx, vy, yaw_rate):
    """Return a rosbags Odometry whose child-frame twist is (vx, vy, yaw rate)."""
    pose = _TYPES['geometry_msgs/msg/Pose'](
        position=_TYPES['geometry_msgs/msg/Point'](x=0.0, y=0.0, z=0.0),
        orientation=_TYPES['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0))
    twist = _TYPES['geometry_msgs/msg/Twist'](linear=_vector(vx, vy, 0.0),
                                              angular=_vector(0.0, 0.0, yaw_rate))
    return _TYPES[ODOMETRY](
        header=_header(stamp, 'odom'), child_frame_id='base_link',
        pose=_TYPES['geometry_msgs/msg/PoseWithCovariance'](pose=pose, covariance=np.zeros(36)),
        twist=_TYPES['geometry_msgs/msg/TwistWithCovariance'](twist=twist,
                                                              covariance=np.zeros(36)))


JOINT_NAMES = tuple(f'{w}_wheel_joint' for w in WHEELS) + (
    'front_left_steering_joint', 'front_right_steering_joint')


def drive_messages(duration=2.0, joint_names=JOINT_NAMES, skip_odom=(), missing=(),
                   start_ns=T0, odom_every=4):
    """
    Return [(topic, msgtype, log time, message)] of the drive, in stamp order.

    ``skip_odom``: (start s, end s) ranges without odometry; ``missing``: joint_states
    indices whose message lacks the front_right wheel joint; ``start_ns``: the first stamp;
    ``odom_every``: odometry at every n-th 5 ms step (4: 50 Hz, 2: 100 Hz).
    """
    messages = []
    for i, t in enumerate(np.arange(0.0, duration, 0.005)):
        stamp = start_ns + i * 5_000_000
        vx, vy, r, fx, fy, fz = (float(v[0]) for v in motion(np.array([t])))
        if i % 2 == 0:
            omega = wheel_speeds(np.array([t]))[0]
            names, velocity = list(joint_names), list(omega) + [0.0, 0.0]
            if i // 2 in missing:
                del names[1], velocity[1]
            messages.append(('/joint_states', JOINT_STATE, stamp, joint_state_msg(
                stamp, names, velocity, [0.0] * 4 + [STEERING, STEERING])))
        messages.append(('/imu', IMU, stamp, imu_msg(stamp, fx, fy, fz, r)))
        if i % odom_every == 0 and not any(a <= t < b for a, b in skip_odom):
            messages.append(('/odom', ODOMETRY, stamp, odom_msg(stamp, vx, vy, r)))
    return messages


def write_drive_bag(path, storage='sqlite3', extra=(), **options):
    """Write the drive (plus ``extra`` messages) as a bag at ``path``; return the path."""
    return write_messages(path, storage, drive_messages(**options) + list(extra))
