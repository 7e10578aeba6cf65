"""
The body's motion at each joint_states stamp: levelled specific force, yaw rate, v_y, attitude.

From the aligned IMU and odometry rows (:mod:`tire_force_node.messages.vehicle`), in order:

0. the calibration's corrections: the gyro's bias (``imu.gyro_bias_*``, the sensor's own)
   off its rates, and the odometry twist moved into the vehicle frame
   (``odom.lateral_velocity_offset`` off v_y, then turned by ``odom.yaw_offset``);
1. the IMU's readings turned into the vehicle frame by its mounting rotation
   (:mod:`~tire_force_node.estimation.mounting`), and the specific force moved from the
   IMU to the CG (the lever-arm terms w' x r + w x (w x r) removed);
2. roll and pitch by ``attitude_source``: ``auto`` the IMU's orientation where provided
   (REP 145), else the odometry pose's; ``odom`` the pose's; ``filter`` the attitude filter
   (:class:`~tire_force_node.estimation.attitude.AttitudeFilter`); ``none`` level;
3. the specific force levelled into the heading frame and the yaw rate about the vertical
   (:mod:`~tire_force_node.estimation.attitude`), or the odometry's yaw rate; with
   ``lateral_acceleration_source`` ``odom`` (a log without a lateral accelerometer) its y
   is r v_x (the observed forces add v_y', :mod:`~tire_force_node.estimation.observed_forces`);
4. the lateral velocity of the reference point: the odometry's, or the observer's
   (:mod:`~tire_force_node.estimation.sideslip`), v_y,ref = v_y,CG - r reference_to_cg.

:class:`BodyMotion` holds the state of the steps that have one (w' of the lever arm, the
attitude filter, the observer) and takes rows in stamp order; without any of those it
computes a whole block at once. The node keeps one per parameter set and gives it one row
per joint_states message; the offline tool gives it a bag's rows in stamp order: the same
numbers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np
from tire_force_node.estimation.attitude import AttitudeFilter, level, roll_pitch, vertical_rate
from tire_force_node.estimation.mounting import arm_of, LeverArm, rotation
from tire_force_node.estimation.parameters import EstimatorConfig
from tire_force_node.estimation.sideslip import LateralVelocityObserver

#: Columns of an IMU row: specific force, body rates, up direction, orientation provided.
FORCE, RATES, UP, PROVIDED = slice(0, 3), slice(3, 6), slice(6, 9), 9
#: Columns of an odometry row: vx, vy, yaw rate, up direction.
VX, VY, YAW_RATE, ODOM_UP = 0, 1, 2, slice(3, 6)


@dataclass(frozen=True)
class Motion:
    """
    The body's motion at N stamps (SI units).

    ``specific_force`` (N, 3): at the CG in the heading frame (x forward horizontal, z up);
    ``yaw_rate`` (N,): about the vertical, rad/s; ``vx``, ``vy`` (N,): the odometry child
    frame's origin, m/s; ``roll``, ``pitch`` (N,): rad, or None where the body is level.
    """

    specific_force: np.ndarray
    yaw_rate: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    roll: Optional[np.ndarray]
    pitch: Optional[np.ndarray]


class BodyMotion:
    """The module's steps for one parameter set, with the state of those that have one."""

    def __init__(self, config: EstimatorConfig) -> None:
        """Prepare the steps ``config`` asks for."""
        values = config.values
        self.config = config
        angles = (values['imu.roll'], values['imu.pitch'], values['imu.yaw'])
        self.mounting: Optional[np.ndarray] = rotation(*angles).T if any(angles) else None
        arm = arm_of(values)
        self.lever = LeverArm(arm) if any(arm) else None
        self.source = values['attitude_source']
        self.filter = AttitudeFilter(values['attitude_filter.time_constant']) \
            if self.source == 'filter' else None
        self.observer = LateralVelocityObserver(values) \
            if values['lateral_velocity_source'] == 'observer' else None
        self.gyro_bias = np.array([values[f'imu.gyro_bias_{axis}'] for axis in 'xyz'])
        self.front = np.flatnonzero(config.steered)
        self.stateful = any(part is not None for part in (self.lever, self.filter,
                                                          self.observer))
        self._last_ns: Optional[int] = None

    def rows(self, stamp_ns: np.ndarray, imu: np.ndarray, odom: np.ndarray,
             steering: np.ndarray) -> Motion:
        """
        Return the motion of N rows given in stamp order (after any given before).

        :param stamp_ns: (N,) int stamps; ``imu`` (N, 10) and ``odom`` (N, 6) aligned rows;
            ``steering`` (N, wheels) rad.
        """
        if not self.stateful:
            return self._block(imu, odom, steering, 0.0)
        parts = []
        for i, stamp in enumerate(int(s) for s in stamp_ns):
            dt = 0.0 if self._last_ns is None else (stamp - self._last_ns) * 1e-9
            self._last_ns = stamp if self._last_ns is None else max(stamp, self._last_ns)
            parts.append(self._block(imu[i:i + 1], odom[i:i + 1], steering[i:i + 1], dt))
        if len(parts) == 1:
            return parts[0]
        count = [len(p.vx) for p in parts]
        return Motion(*(np.concatenate([
            np.zeros(n) if getattr(p, name) is None else getattr(p, name)
            for p, n in zip(parts, count)]) for name in Motion.__dataclass_fields__))

    def _block(self, imu: np.ndarray, odom: np.ndarray, steering: np.ndarray,
               dt: float) -> Motion:
        """Return the motion of rows (one row when there is state to step, by ``dt`` s)."""
        values = self.config.values
        # The gyro's bias is the sensor's own, in its frame: off before anything turns it.
        force, rates, up = imu[:, FORCE], imu[:, RATES] - self.gyro_bias, imu[:, UP]
        if self.mounting is not None:
            force, rates, up = force @ self.mounting, rates @ self.mounting, up @ self.mounting
        if self.lever is not None:
            force = np.array([self.lever.step(dt, tuple(rates[0].tolist()),
                                              tuple(force[0].tolist()))])
        vx, odom_vy = odom_velocity(self.config, odom[:, VX], odom[:, VY])
        if self.filter is not None:
            roll, pitch = (np.array([angle]) for angle in self.filter.step(
                dt, tuple(rates[0].tolist()), tuple(force[0].tolist()), float(vx[0]),
                float(odom_vy[0])))
        elif self.source == 'none':
            roll = pitch = np.zeros(len(imu))
        else:
            pose = odom[:, ODOM_UP]
            if self.source == 'auto':
                pose = np.where(imu[:, PROVIDED, None] >= 1.0, up, pose)
            roll, pitch = roll_pitch(pose)
        if self.filter is None and not (roll.any() or pitch.any()):
            # Level (no IMU orientation, a planar pose): nothing to turn, the flat numbers.
            levelled, body_yaw_rate, roll, pitch = force, rates[:, 2], None, None
        else:
            levelled = level(force, roll, pitch)
            body_yaw_rate = vertical_rate(rates, roll, pitch)
        yaw_rate = body_yaw_rate if values['yaw_rate_source'] == 'imu' else odom[:, YAW_RATE]
        if values['lateral_acceleration_source'] == 'odom':
            # No lateral accelerometer: the centripetal part r v_x (the CG is on the x axis).
            levelled = np.column_stack([levelled[:, 0], yaw_rate * vx, levelled[:, 2]])
        if self.observer is None:
            vy = odom_vy
        else:
            steer = float(steering[0, self.front].mean()) if self.front.size else 0.0
            cg = self.observer.step(dt, float(levelled[0, 0]), float(levelled[0, 1]),
                                    float(yaw_rate[0]), float(vx[0]), steer)
            vy = np.array([cg - float(yaw_rate[0]) * values['vehicle.reference_to_cg']])
        return Motion(levelled, yaw_rate, vx, vy, roll, pitch)


def odom_velocity(config: EstimatorConfig, twist_x: np.ndarray, twist_y: np.ndarray
                  ) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return the vehicle-frame (vx, vy) of the odometry twist's linear (x, y), m/s.

    ``odom.lateral_velocity_offset`` is subtracted from y, then the vector is rotated by
    ``odom.yaw_offset`` about z (both 0 by default: the twist unchanged).
    """
    angle = config['odom.yaw_offset']
    lateral = twist_y - config['odom.lateral_velocity_offset']
    if angle == 0.0:
        return twist_x, lateral
    cos, sin = np.cos(angle), np.sin(angle)
    return cos * twist_x - sin * lateral, sin * twist_x + cos * lateral
