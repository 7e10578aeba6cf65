"""
Forces observed from the car's own motion: axle lateral forces, total Fx, wheel Fx.

Rigid body in the plane, IMU specific force f (m/s^2, gravity excluded: what the tyres and
the air push), yaw rate r, CG at ``a`` behind the front axle and ``b`` ahead of the rear
one (wheelbase L = a + b):

* total longitudinal tyre force (vehicle frame x): ``Fx = m f_x + D``, the drag
  ``D = 1/2 rho CdA v |v|``;
* single-track lateral balance: ``Fy_f + Fy_r = m f_y`` and ``a Fy_f - b Fy_r = I_z r'``,
  so ``Fy_f = (b m f_y + I_z r') / L`` and ``Fy_r = (a m f_y - I_z r') / L`` (vehicle
  frame y). These are the single-track equivalents of the axle forces: the yaw moments of
  the aligning torques and of unequal left/right Fx are in them; :func:`balance_of` maps a
  model's per-wheel forces through the same balance, so a perfect model matches them;
* a wheel whose drive/brake torque T is known: ``I_w w' = T - R Fx - f R Fz``, so
  ``Fx = (T - I_w w') / R - f Fz`` (wheel frame, ``f`` the rolling-resistance
  coefficient of its moment); not observed when the wheel is (nearly) stopped, where a
  brake's torque is not the applied one.

Without a lateral accelerometer (``lateral_acceleration_source`` odom) f_y is the
odometry's ``r v_x + v_y'`` at the CG: exact on a level road, a bank's gravity not in it.

Derivatives and levels come from a least-squares line over ``n`` samples (odd): centred
(offline, zero lag) or the last ``n`` (live, causal: value and slope at the window's
middle, a lag of (n - 1)/2 sample periods). Every input is levelled by the same window,
so the forces of one instant see the same lag. Noise: a level of white noise sigma has
sigma / sqrt(n), a slope sigma / sqrt(sum (t - t_mean)^2) (= sigma sqrt(12 / (n (n^2 - 1))) / dt
at a steady period dt). Each force's standard deviation adds, in quadrature, those of the
inputs and the relative errors of the mass, yaw and wheel inertias.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, NamedTuple, Optional, Tuple

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from tire_force_node.estimation.estimator import Inputs
from tire_force_node.estimation.parameters import EstimatorConfig

#: Wheel speeds below this (rad/s * radius = m/s) are not used for a wheel's Fx.
MIN_WHEEL_SPEED = 1.0


class Line(NamedTuple):
    """Least-squares line of each window: level (value at its mean time), slope, noise gains."""

    level: np.ndarray
    slope: np.ndarray
    slope_gain: np.ndarray  # slope sigma per unit input sigma, 1/s
    valid: np.ndarray       # the window is complete


def local_line(time: np.ndarray, values: np.ndarray, samples: int, causal: bool) -> Line:
    """
    Return the least-squares line over ``samples`` samples around (or up to) each one.

    :param time: (N,) s, increasing.
    :param values: (N,) or (N, k).
    :param samples: odd window length >= 3.
    :param causal: the last ``samples`` (live) instead of the centred ones (offline).
    Incomplete windows (the first/last ones) are NaN and not ``valid``.
    """
    if samples < 3 or samples % 2 == 0:
        raise ValueError(f'window must be an odd number of samples >= 3, got {samples}')
    values = np.asarray(values, dtype=float)
    shape = values.shape
    flat = values.reshape(len(time), -1)
    count = len(time)
    level = np.full(flat.shape, np.nan)
    slope = np.full(flat.shape, np.nan)
    gain = np.full(count, np.nan)
    valid = np.zeros(count, bool)
    if count >= samples:
        line = window_line(sliding_window_view(np.asarray(time, dtype=float), samples),
                           sliding_window_view(flat, samples, axis=0))
        first = samples - 1 if causal else samples // 2
        rows = slice(first, first + len(line.level))
        level[rows], slope[rows], gain[rows] = line.level, line.slope, line.slope_gain
        valid[rows] = True
    return Line(level.reshape(shape), slope.reshape(shape), gain, valid)


def window_line(time: np.ndarray, values: np.ndarray) -> Line:
    """
    Return the least-squares line of each of M complete windows of n samples.

    :param time: (M, n) s; :param values: (M, k, n). The one computation of both forms:
    :func:`local_line` (every window of a log) and the live observer (its last window).
    """
    centred = time - time.mean(axis=1, keepdims=True)
    spread = np.sum(centred * centred, axis=1)
    mean = values.mean(axis=2)
    tilt = np.einsum('mkn,mn->mk', values - mean[:, :, None], centred) / spread[:, None]
    return Line(mean, tilt, 1.0 / np.sqrt(spread), np.ones(len(time), bool))


@dataclass(frozen=True)
class ObserverSettings:
    """What the observation needs of the car and its sensors (SI; 0 = unknown)."""

    mass: float
    cg_to_front_axle: float
    wheelbase: float
    yaw_inertia: float                 # kg m^2; 0: no axle lateral forces
    drag_area: float                   # m^2, CdA
    air_density: float                 # kg/m^3
    rolling_resistance: float          # f of each wheel's moment f R Fz
    radius: np.ndarray                 # (4,) m
    wheel_inertia: np.ndarray          # (4,) kg m^2; 0: no Fx of that wheel
    torque_known: np.ndarray           # (4,) bool: effort is a torque and inertia > 0
    effort_sign: np.ndarray            # (4,) +-1: makes a forward-driving torque positive
    window: int                        # samples of the differentiator, odd
    acceleration_noise: float          # m/s^2, each axis
    yaw_rate_noise: float              # rad/s
    wheel_speed_noise: float           # rad/s
    effort_noise: float                # N m
    mass_error: float                  # relative standard errors of the parameters
    yaw_inertia_error: float
    wheel_inertia_error: float


def settings_from(values: Mapping[str, object], wheels: Tuple[str, ...],
                  radius: np.ndarray) -> ObserverSettings:
    """Return the settings from the estimator's validated parameter values by ROS name."""
    def per_wheel(leaf: str) -> np.ndarray:
        return np.array([float(values[f'{w}.{leaf}']) for w in wheels])
    inertia = per_wheel('inertia')
    torque = np.array([bool(values[f'{w}.effort_is_torque']) for w in wheels])
    return ObserverSettings(
        mass=float(values['vehicle.mass']),
        cg_to_front_axle=float(values['vehicle.cg_to_front_axle']),
        wheelbase=float(values['vehicle.wheelbase']),
        yaw_inertia=float(values['vehicle.yaw_inertia']),
        drag_area=float(values['vehicle.drag_area']),
        air_density=float(values['vehicle.air_density']),
        rolling_resistance=float(values['vehicle.rolling_resistance']),
        radius=np.asarray(radius, float), wheel_inertia=inertia,
        torque_known=torque & (inertia > 0.0), effort_sign=per_wheel('effort_sign'),
        window=int(values['observed_force.window']),
        acceleration_noise=float(values['observed_force.acceleration_noise']),
        yaw_rate_noise=float(values['observed_force.yaw_rate_noise']),
        wheel_speed_noise=float(values['observed_force.wheel_speed_noise']),
        effort_noise=float(values['observed_force.effort_noise']),
        mass_error=float(values['observed_force.mass_error']),
        yaw_inertia_error=float(values['observed_force.yaw_inertia_error']),
        wheel_inertia_error=float(values['observed_force.wheel_inertia_error']))


@dataclass(frozen=True)
class Motion:
    """
    The measured motion of N instants (joint_states stamps), SI units.

    ``specific_force`` (N, 3) IMU, vehicle frame; ``yaw_rate`` (N,); ``speed`` (N,) the
    vehicle's forward speed (odometry vx) for the drag; ``wheel_speed`` (N, 4) rad/s,
    forward positive; ``effort`` (N, 4) the joints' effort, NaN where absent;
    ``normal_load`` (N, 4) N; ``lateral_velocity`` (N,) v_y of the CG, m/s, where the
    lateral specific force is the odometry's (``lateral_acceleration_source`` odom: the
    ``specific_force`` y is then r v_x, and v_y' is added here), else None.
    """

    time: np.ndarray
    specific_force: np.ndarray
    yaw_rate: np.ndarray
    speed: np.ndarray
    wheel_speed: np.ndarray
    effort: np.ndarray
    normal_load: np.ndarray
    lateral_velocity: Optional[np.ndarray] = None


@dataclass(frozen=True)
class ObservedForces:
    """
    Forces of N instants and their standard deviations (N); NaN where not observed.

    ``front``, ``rear``: axle lateral force, vehicle frame y (NaN without a yaw inertia);
    ``longitudinal``: total tyre Fx, vehicle frame x; ``yaw_moment`` I_z r', N m;
    ``lateral`` m f_y; ``wheel_fx`` (N, 4) wheel frame x. ``*_sigma`` alike.
    """

    front: np.ndarray
    rear: np.ndarray
    longitudinal: np.ndarray
    lateral: np.ndarray
    yaw_moment: np.ndarray
    wheel_fx: np.ndarray
    front_sigma: np.ndarray
    rear_sigma: np.ndarray
    longitudinal_sigma: np.ndarray
    wheel_fx_sigma: np.ndarray

    def at(self, row: int) -> Tuple[float, float, float, float, float, Tuple[float, ...]]:
        """Return (longitudinal, lateral, yaw moment, front, rear, wheel Fx) of one row."""
        return (float(self.longitudinal[row]), float(self.lateral[row]),
                float(self.yaw_moment[row]), float(self.front[row]), float(self.rear[row]),
                tuple(float(v) for v in self.wheel_fx[row]))


def body_values(motion: Motion) -> np.ndarray:
    """
    Return the (N, 4) inputs of the body balance: f_x, f_y, speed, yaw rate.

    A fifth column, the CG's lateral velocity, where f_y is the odometry's (its slope is
    v_y' of a_y = r v_x + v_y').
    """
    columns = [motion.specific_force[:, :2], motion.speed, motion.yaw_rate]
    if motion.lateral_velocity is not None:
        columns.append(motion.lateral_velocity)
    return np.column_stack(columns)


def wheel_values(settings: ObserverSettings, motion: Motion) -> np.ndarray:
    """Return the (N, 12) inputs of the wheels' spin balance: speeds, torques, loads."""
    return np.column_stack([motion.wheel_speed, motion.effort * settings.effort_sign,
                            motion.normal_load])


def observe(settings: ObserverSettings, motion: Motion, causal: bool) -> ObservedForces:
    """Return the forces observed from ``motion`` (offline: ``causal`` False, zero lag)."""
    n = settings.window
    body = local_line(motion.time, body_values(motion), n, causal)
    wheels = local_line(motion.time, wheel_values(settings, motion), n, causal) \
        if settings.torque_known.any() else None
    return forces_of(settings, body, wheels)


def forces_of(s: ObserverSettings, body: Line, wheels: Optional[Line]) -> ObservedForces:
    """
    Return the forces of N instants from the lines of their inputs (the equations).

    ``body``: the line of :func:`body_values`; ``wheels``: of :func:`wheel_values`, None
    when no wheel's torque is known. Shared by the batch :func:`observe` and the live
    :class:`~tire_force_node.estimation.live_observer.LiveObserver`.
    """
    fx, fy, speed = body.level[:, 0], body.level[:, 1], body.level[:, 2]
    if body.level.shape[1] > 4:  # a_y = r v_x + v_y' at the CG: v_y's slope added
        fy = fy + body.slope[:, 4]
    yaw_acceleration = body.slope[:, 3]
    level_gain = 1.0 / np.sqrt(s.window)
    length, a = s.wheelbase, s.cg_to_front_axle
    b = length - a
    drag = 0.5 * s.air_density * s.drag_area * speed * np.abs(speed)
    longitudinal = s.mass * fx + drag
    lateral = s.mass * fy
    longitudinal_sigma = np.hypot(s.mass * s.acceleration_noise * level_gain,
                                  s.mass * fx * s.mass_error)
    nan = np.full(len(fx), np.nan)
    if s.yaw_inertia > 0.0:
        moment = s.yaw_inertia * yaw_acceleration
        front, rear = (b * lateral + moment) / length, (a * lateral - moment) / length
        moment_sigma = np.hypot(s.yaw_inertia * s.yaw_rate_noise * body.slope_gain,
                                moment * s.yaw_inertia_error)
        lateral_sigma = np.hypot(s.mass * s.acceleration_noise * level_gain,
                                 lateral * s.mass_error)
        front_sigma = np.hypot(b * lateral_sigma, moment_sigma) / length
        rear_sigma = np.hypot(a * lateral_sigma, moment_sigma) / length
    else:
        moment = front = rear = front_sigma = rear_sigma = nan
    wheel_fx, wheel_sigma = _wheel_forces(s, wheels, len(fx))
    return ObservedForces(front=front, rear=rear, longitudinal=longitudinal, lateral=lateral,
                          yaw_moment=moment, wheel_fx=wheel_fx, front_sigma=front_sigma,
                          rear_sigma=rear_sigma, longitudinal_sigma=longitudinal_sigma,
                          wheel_fx_sigma=wheel_sigma)


def _wheel_forces(s: ObserverSettings, line: Optional[Line],
                  count: int) -> Tuple[np.ndarray, np.ndarray]:
    """Return (Fx, sigma) (N, 4) of the wheels with a known torque; NaN elsewhere."""
    fx = np.full((count, 4), np.nan)
    sigma = np.full((count, 4), np.nan)
    if line is None:
        return fx, sigma
    omega, spin_rate = line.level[:, :4], line.slope[:, :4]
    level, load = line.level[:, 4:8], line.level[:, 8:]
    value = (level - s.wheel_inertia * spin_rate) / s.radius - s.rolling_resistance * load
    rolling = np.abs(omega) * s.radius >= MIN_WHEEL_SPEED
    known = s.torque_known & rolling & np.isfinite(value)
    fx[known] = value[known]
    spread = np.sqrt((s.effort_noise / np.sqrt(s.window)) ** 2
                     + (s.wheel_inertia * s.wheel_speed_noise * line.slope_gain[:, None]) ** 2
                     + (s.wheel_inertia * spin_rate * s.wheel_inertia_error) ** 2) / s.radius
    sigma[known] = spread[known]
    return fx, sigma


def motion_of(config: EstimatorConfig, time: np.ndarray, inputs: Inputs, effort: np.ndarray,
              normal_load: np.ndarray, usable: Optional[np.ndarray] = None) -> Motion:
    """
    Return the :class:`Motion` of the estimator's aligned ``inputs`` of N instants.

    :param time: (N,) s of the joint_states stamps; :param effort: (N, 4) the wheel
    joints' effort (NaN absent); :param normal_load: (N, 4) the estimated loads, N;
    :param usable: (N, 4) whether each wheel's joints were in the message (a missing
    joint's speed is NaN: no Fx of that wheel from a window holding it).
    """
    wheel_speed = inputs.joint_velocity * config.joint_sign
    if usable is not None:
        wheel_speed = np.where(usable, wheel_speed, np.nan)
    odometry = config['lateral_acceleration_source'] == 'odom'
    return Motion(time=np.asarray(time, float), specific_force=inputs.specific_force,
                  yaw_rate=inputs.yaw_rate, speed=inputs.vx, wheel_speed=wheel_speed,
                  effort=effort, normal_load=normal_load,
                  lateral_velocity=inputs.vy + inputs.yaw_rate
                  * config['vehicle.reference_to_cg'] if odometry else None)


def observe_motion(config: EstimatorConfig, time: np.ndarray, inputs: Inputs,
                   effort: np.ndarray, normal_load: np.ndarray, causal: bool,
                   usable: Optional[np.ndarray] = None) -> ObservedForces:
    """
    Return the forces observed from the estimator's aligned ``inputs`` of N instants.

    The batch form (the offline tool: ``causal`` False); the live node steps
    :class:`tire_force_node.estimation.live_observer.LiveObserver`, which calls
    :func:`observe` on its last ``window`` rows. Arguments as :func:`motion_of`.
    """
    settings = settings_from(config.values, config.wheels, config.radius)
    return observe(settings, motion_of(config, time, inputs, effort, normal_load, usable),
                   causal)
