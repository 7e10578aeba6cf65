"""
The estimation of one call: per-wheel slips, camber, load and speed from aligned inputs.

:func:`estimate` is the one function the node (one row per joint_states message) and the
offline tool (every row of a bag at once) both call; rows are independent, so a row gives
the same numbers whichever way it is called (asserted in the tests).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from tire_force_node.estimation.body_motion import BodyMotion
from tire_force_node.estimation.kinematics import slips, wheel_frame_velocity
from tire_force_node.estimation.loads import normal_loads
from tire_force_node.estimation.parameters import EstimatorConfig


@dataclass(frozen=True)
class Inputs:
    """
    Aligned inputs of N instants (one per joint_states stamp), SI units.

    ``joint_velocity`` (N, 4): wheel joint velocities, rad/s, as the joints report them
    (``W.joint_sign`` makes rolling forward positive); ``steering`` (N, 4): steering angle
    of each wheel, rad (0 for an unsteered wheel); ``vx``, ``vy`` (N,): velocity of the
    odometry child frame's origin in that frame, m/s; ``yaw_rate`` (N,): about the
    vertical, rad/s; ``specific_force`` (N, 3): at the CG in the heading frame (REP 145
    sign: +9.81 on z at rest), m/s^2; ``roll``, ``pitch`` (N,): the body's attitude, rad
    (None: level), which moves the CG over the wheels.
    """

    joint_velocity: np.ndarray
    steering: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    yaw_rate: np.ndarray
    specific_force: np.ndarray
    roll: Optional[np.ndarray] = None
    pitch: Optional[np.ndarray] = None

    def row(self, index: int) -> 'Inputs':
        """Return instant ``index`` alone (every array one row long, None kept None)."""
        return Inputs(*(None if value is None else value[index:index + 1] for value in (
            self.joint_velocity, self.steering, self.vx, self.vy, self.yaw_rate,
            self.specific_force, self.roll, self.pitch)))


@dataclass(frozen=True)
class Estimates:
    """
    Per-wheel outputs, each of shape (N, 4) in the order of ``wheels``.

    ``slip_ratio`` (-), ``slip_angle`` (rad), ``camber`` (rad), ``normal_load`` (N, 0 when
    airborne), ``speed`` (m/s: the wheel centre's velocity along the wheel's heading,
    negative in reverse), ``airborne`` (bool).
    """

    slip_ratio: np.ndarray
    slip_angle: np.ndarray
    camber: np.ndarray
    normal_load: np.ndarray
    speed: np.ndarray
    airborne: np.ndarray


def aligned_inputs(motion: BodyMotion, stamp_ns: np.ndarray, joint_velocity: np.ndarray,
                   steering: np.ndarray, imu: np.ndarray, odom: np.ndarray) -> Inputs:
    """
    Return the :class:`Inputs` of N instants (in stamp order) from aligned rows of the topics.

    :param motion: the body-motion steps of the config (and their state), which turn the
        rows into the levelled specific force, the yaw rate, v_y and the attitude.
    :param stamp_ns: (N,) the joint_states stamps, ascending.
    :param imu: (N, 10) IMU rows at those stamps (:data:`~tire_force_node.messages.vehicle.
        IMU_WIDTH`: specific force, body rates, up direction, orientation provided).
    :param odom: (N, 6) odometry rows (vx, vy, yaw rate, up direction) at the same stamps.
    """
    body = motion.rows(stamp_ns, imu, odom, steering)
    return Inputs(joint_velocity=joint_velocity, steering=steering, vx=body.vx, vy=body.vy,
                  yaw_rate=body.yaw_rate, specific_force=body.specific_force,
                  roll=body.roll, pitch=body.pitch)


def estimate(config: EstimatorConfig, inputs: Inputs) -> Estimates:
    """Return the per-wheel estimates of ``inputs`` with the geometry of ``config``."""
    v_x, v_y = wheel_frame_velocity(config.x, config.y, inputs.vx, inputs.vy,
                                    inputs.yaw_rate, inputs.steering)
    circumferential = inputs.joint_velocity * config.joint_sign * config.radius
    kappa, alpha = slips(v_x, v_y, circumferential, config.min_speed)
    loads, airborne = normal_loads(config.values, inputs.specific_force, inputs.roll,
                                   inputs.pitch)
    return Estimates(slip_ratio=kappa, slip_angle=alpha,
                     camber=np.broadcast_to(config.camber, kappa.shape),
                     normal_load=loads, speed=v_x, airborne=airborne)
