"""
A four-wheel car simulated on flat ground: test and demo scaffolding for the slip estimator.

Double-track chassis in the horizontal plane (vx, vy, yaw rate r of O, the ground point
below the static centre of gravity, body frame x forward, y left, z up), a body on it that
rolls and pitches on springs and dampers with the CG moving with it and an IMU riding on it
off the CG and turned (:mod:`tire_force_node.simulation.sprung_body`), four wheels spinning under
drive, brake, tyre and rolling-resistance torques, the ``mf61`` tyre (by default a scaled
copy of the shipped passenger-car file, :func:`true_tyre`; the rear axle's may be another),
Ackermann steering of the front wheels. The normal loads are the static split plus the
moments the suspension carries (front_roll_share of the roll moment on the front axle): in a
steady state the quasi-static load transfer of the rolled and pitched body, in transients
more or less as the body swings. They use the body of the previous step (1 ms earlier),
which closes the loop load -> force -> acceleration -> load without iterating.

Per wheel i at (x_i, y_i) steered by delta_i, the wheel-frame velocity is the body
velocity at the wheel centre, v + r x p_i, rotated by -delta_i; the slips are
kappa = (omega R - vx_w) / max(|vx_w|, SLIP_SPEED_FLOOR) and
alpha = atan2(vy_w, max(|vx_w|, SLIP_SPEED_FLOOR)): the issue's definitions above the floor
(1 m/s), with the damping at standstill every simulator's tyre needs below it. The tyre
ignores rolling-radius changes with load: omega R is the wheel's circumferential speed.

Integration: fixed step (default 1 ms), semi-implicit Euler for the body, a linearly
implicit step for each wheel's spin (the tyre's slip stiffness makes it stiff at low
speed), a brake that can stop a wheel but never turn it backwards (a locked wheel has
kappa = -1). No randomness: the same inputs give the same drive.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from pathlib import Path
import re
import tempfile
from types import SimpleNamespace
from typing import Any, Callable, Dict, Mapping, NamedTuple, Optional, Tuple

import numpy as np
from tire_force_node.models import make_model, TireModel
from tire_force_node.models.tir_model import resolve_tir_path
from tire_force_node.simulation.sprung_body import (body_rates, BodyState, imu_orientation,
                                                    imu_reading, ImuMount, Suspension)

GRAVITY = 9.81
#: Below this wheel-plane speed (m/s) the slips are taken over this speed instead.
SLIP_SPEED_FLOOR = 1.0
#: Slip-ratio step of the tyre's longitudinal slope used by the implicit wheel step.
SLOPE_STEP = 1e-4
#: The simulated car's tyre by default: the shipped passenger-car file with four of its
#: scaling factors changed (less grip, stiffer in x, softer in y), so that no compared model
#: is given the true tyre (mf61 takes the file as shipped, mf52 the van tyre).
BASE_TIR_FILE = 'car_205_60R15.tir'
TRUE_TYRE_SCALING = {'LMUX': 0.85, 'LMUY': 0.9, 'LKX': 1.25, 'LKY': 0.8}


@dataclass(frozen=True)
class Car:
    """
    The simulated car: SI units; geometry as the estimator's ``vehicle.*`` parameters.

    Wheels in the order front left, front right, rear left, rear right.
    """

    mass: float = 1600.0                 # kg
    wheelbase: float = 2.7               # m
    cg_to_front_axle: float = 1.2        # m
    cg_height: float = 0.55              # m
    track_front: float = 1.6             # m
    track_rear: float = 1.6              # m
    wheel_radius: float = 0.3            # m, rolling radius of every wheel
    front_roll_share: float = 1.2 / 2.7  # share of the lateral load transfer on the front
    yaw_inertia: float = 2700.0          # kg m^2
    wheel_inertia: float = 1.0           # kg m^2, each wheel about its axle
    drag_area: float = 0.65              # m^2, drag coefficient times frontal area
    air_density: float = 1.2             # kg/m^3
    #: The tyre's .tir file (a shipped name or a path); None: the default true tyre.
    tir_file: Optional[str] = None
    #: The rear tyres' .tir file when they differ from the front ones; None: the same.
    rear_tir_file: Optional[str] = None
    suspension: Suspension = Suspension()
    imu: ImuMount = ImuMount()

    @property
    def positions(self) -> Tuple[np.ndarray, np.ndarray]:
        """Return the wheel centres (x, y) relative to the CG, m, in the body frame."""
        a = self.cg_to_front_axle
        b = self.wheelbase - a
        x = np.array([a, a, -b, -b])
        y = np.array([self.track_front, -self.track_front,
                      self.track_rear, -self.track_rear]) / 2.0
        return x, y

    def static_loads(self) -> np.ndarray:
        """Return the four wheels' loads at rest, N (they sum to m g)."""
        a = self.cg_to_front_axle
        b = self.wheelbase - a
        half = self.mass * GRAVITY / (2.0 * self.wheelbase)
        return half * np.array([b, b, a, a])

    def loads(self, specific_x: float, specific_y: float) -> np.ndarray:
        """
        Return the quasi-static loads, N, under the body's specific force (m/s^2).

        Longitudinal transfer m ax h / L from front to rear; lateral transfer m ay h, split
        ``front_roll_share`` / rest between the axles, over each axle's track, onto the
        right wheels when ay > 0 (a left turn). Loads below 0 are 0 (airborne).
        """
        longitudinal = self.mass * specific_x * self.cg_height / self.wheelbase / 2.0
        lateral = self.mass * specific_y * self.cg_height
        front = self.front_roll_share * lateral / self.track_front
        rear = (1.0 - self.front_roll_share) * lateral / self.track_rear
        transfer = np.array([-longitudinal - front, -longitudinal + front,
                             longitudinal - rear, longitudinal + rear])
        return np.maximum(self.static_loads() + transfer, 0.0)

    def body_loads(self, roll_moment: float, pitch_moment: float) -> np.ndarray:
        """
        Return the loads, N, under the suspension's roll and pitch moments (N m).

        ``pitch_moment`` / L moves onto the front axle, ``roll_moment`` onto the right
        wheels (front_roll_share of it over the front track). Loads below 0 are 0.
        """
        longitudinal = pitch_moment / self.wheelbase / 2.0
        front = self.front_roll_share * roll_moment / self.track_front
        rear = (1.0 - self.front_roll_share) * roll_moment / self.track_rear
        transfer = np.array([longitudinal - front, longitudinal + front,
                             -longitudinal - rear, -longitudinal + rear])
        return np.maximum(self.static_loads() + transfer, 0.0)

    def steering(self, angle: float) -> np.ndarray:
        """
        Return the four road-wheel angles, rad, for a steering command ``angle`` (rad).

        Ackermann geometry about the rear axle: ``angle`` is the angle of a wheel at the
        front axle's middle; the inner front wheel steers more; rear wheels 0.
        """
        if angle == 0.0:
            return np.zeros(4)
        length, half = self.wheelbase, self.track_front / 2.0
        tangent = math.tan(angle)
        left = math.atan(length * tangent / (length - half * tangent))
        right = math.atan(length * tangent / (length + half * tangent))
        return np.array([left, right, 0.0, 0.0])


def scaled_tir_text(text: str, scaling: Mapping[str, float]) -> str:
    """Return the .tir ``text`` with each ``KEY = value`` of ``scaling`` multiplied by it."""
    for key, factor in scaling.items():
        pattern = re.compile(rf'^(\s*{key}\s*=\s*)([-+0-9.eE]+)', re.M)
        if len(pattern.findall(text)) != 1:
            raise ValueError(f'{key}: expected once in the .tir file')
        text = pattern.sub(lambda m: f'{m.group(1)}{float(m.group(2)) * factor:g}', text)
    return text


def true_tyre(tir_file: Optional[str] = None) -> TireModel:
    """
    Return the simulated car's ``mf61`` tyre, of ``tir_file`` or by default the true tyre.

    The default: the shipped BASE_TIR_FILE scaled by TRUE_TYRE_SCALING, written to a
    temporary file that is removed once the model has parsed it.
    """
    if tir_file is not None:
        return make_model('mf61', tir_file=tir_file)
    text = scaled_tir_text(resolve_tir_path(BASE_TIR_FILE).read_text(), TRUE_TYRE_SCALING)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / 'true_tyre.tir'
        path.write_text(text)
        return make_model('mf61', tir_file=str(path))


class Controls(NamedTuple):
    """A driver's command: steering angle (rad, + = left), per-wheel torques (N m)."""

    steer: float
    drive: np.ndarray  # 4 drive torques, + turns the wheel forward
    brake: np.ndarray  # 4 brake torques, >= 0, opposing the spin


#: A driver: (time s, body vx m/s) -> Controls.
Driver = Callable[[float, float], Controls]


@dataclass
class Drive:
    """
    A simulated drive, sampled every ``record_every`` steps (N samples, 4 wheels).

    Body: ``time`` (s from the start), ``vx``, ``vy`` (m/s, of O), ``yaw_rate`` (rad/s,
    about the vertical), ``x``, ``y`` (m), ``yaw`` (rad) in the odometry frame,
    ``specific_force`` (N x 3, m/s^2, the CG's, in the heading frame), ``roll``, ``pitch``
    (rad), and the IMU's ``imu_force`` (N x 3, m/s^2), ``imu_rates`` (N x 3, rad/s) in its
    frame and ``imu_orientation`` (N x 4, quaternion x, y, z, w). Per wheel (N x 4):
    ``steer`` (rad), ``omega``
    (rad/s), ``angle`` (rad, the wheel's rotation), ``kappa``, ``alpha`` (rad), ``load``,
    ``fx``, ``fy`` (N), ``mz`` (N m) in the wheel frame, ``speed`` (wheel-plane vx_w, m/s).
    """

    car: Car
    time: np.ndarray
    body: Dict[str, np.ndarray]
    wheels: Dict[str, np.ndarray]

    def __len__(self) -> int:
        """Return the number of samples."""
        return int(self.time.size)


BODY_FIELDS = ('vx', 'vy', 'yaw_rate', 'x', 'y', 'yaw', 'specific_force', 'roll', 'pitch',
               'imu_force', 'imu_rates', 'imu_orientation')
VECTOR_WIDTH = {'specific_force': 3, 'imu_force': 3, 'imu_rates': 3, 'imu_orientation': 4}
#: 'torque': the drive less the brake torque acting on each wheel (N m, + forward).
WHEEL_FIELDS = ('steer', 'omega', 'angle', 'kappa', 'alpha', 'load', 'fx', 'fy', 'mz', 'torque',
                'speed')


def simulate(car: Car, driver: Driver, samples: int, step: float = 1e-3,
             record_every: int = 5, initial_speed: float = 0.0) -> Drive:
    """
    Drive ``car`` under ``driver`` and return ``samples`` samples, ``record_every`` steps apart.

    ``step`` is the integration step, s; the car starts straight ahead at
    ``initial_speed`` m/s with its wheels rolling freely and the static loads.
    """
    tyre = true_tyre(car.tir_file)
    rear = tyre if car.rear_tir_file is None else true_tyre(car.rear_tir_file)
    # Each tyre mounted as on a car: the right ones mirror the left ones (mf61's tyre_side
    # mirroring, done here on the inputs and outputs so one call serves an axle's wheels).
    side = np.array([1.0, -1.0, 1.0, -1.0]) * np.array(
        [1.0 if t.coefficients.tyre_side == 'LEFT' else -1.0
         for t in (tyre, tyre, rear, rear)])
    wx, wy = car.positions
    radius, inertia = car.wheel_radius, car.wheel_inertia
    vx, vy, r = float(initial_speed), 0.0, 0.0
    px = py = yaw = 0.0
    omega = np.full(4, initial_speed / radius)
    angle = np.zeros(4)
    specific = np.zeros(2)
    sprung = BodyState()
    rates = np.zeros(3)
    body = {name: np.zeros((samples, VECTOR_WIDTH[name]) if name in VECTOR_WIDTH else samples)
            for name in BODY_FIELDS}
    wheels = {name: np.zeros((samples, 4)) for name in WHEEL_FIELDS}
    drag_factor = 0.5 * car.air_density * car.drag_area
    for number in range((samples - 1) * record_every + 1):
        now = number * step
        steer_cmd, drive_torque, brake_torque = driver(now, vx)
        steer = car.steering(steer_cmd)
        cos, sin = np.cos(steer), np.sin(steer)
        hub_x, hub_y = vx - r * wy, vy + r * wx
        speed = cos * hub_x + sin * hub_y
        lateral = -sin * hub_x + cos * hub_y
        floor = np.maximum(np.abs(speed), SLIP_SPEED_FLOOR)
        kappa = (omega * radius - speed) / floor
        alpha = np.arctan2(lateral, floor)
        load = car.body_loads(*sprung.moments(car.suspension))
        out = _outputs(tyre, rear, np.concatenate([kappa, kappa + SLOPE_STEP]),
                       np.tile(side * alpha, 2), np.tile(load, 2), np.tile(floor, 2))
        fx, fy, mz, my = out.fx[:4], side * out.fy[:4], side * out.mz[:4], out.my[:4]
        body_fx = cos * fx - sin * fy
        body_fy = sin * fx + cos * fy
        drag = drag_factor * vx * abs(vx)
        specific = np.array([(body_fx.sum() - drag) / car.mass, body_fy.sum() / car.mass])
        relative = sprung.cg_relative_acceleration(car.cg_height)
        base = (specific[0] - relative[0], specific[1] - relative[1])
        new_rates = body_rates(sprung.roll, sprung.pitch, sprung.roll_rate, sprung.pitch_rate, r)
        rate_derivative = (new_rates - rates) / step if number else np.zeros(3)
        rates = new_rates
        if number % record_every == 0:
            row = number // record_every
            for name, value in (('vx', vx), ('vy', vy), ('yaw_rate', r), ('x', px),
                                ('y', py), ('yaw', yaw)):
                body[name][row] = value
            body['specific_force'][row] = (specific[0], specific[1], GRAVITY)
            body['roll'][row], body['pitch'][row] = sprung.roll, sprung.pitch
            body['imu_force'][row], body['imu_rates'][row] = imu_reading(
                car.imu, sprung.roll, sprung.pitch, specific, rates, rate_derivative)
            body['imu_orientation'][row] = imu_orientation(car.imu, sprung.roll, sprung.pitch,
                                                           yaw)
            for name, value in (('steer', steer), ('omega', omega), ('angle', angle),
                                ('kappa', kappa), ('alpha', alpha), ('load', load),
                                ('fx', fx), ('fy', fy), ('mz', mz), ('speed', speed),
                                ('torque', np.asarray(drive_torque, float)
                                 - np.sign(omega) * np.asarray(brake_torque, float))):
                wheels[name][row] = value
        omega = _spin(omega, fx, out.fx[4:], my, floor, np.asarray(drive_torque, float),
                      np.asarray(brake_torque, float), radius, inertia, step)
        yaw_moment = float(np.sum(wx * body_fy - wy * body_fx) + mz.sum())
        sprung.step(car.suspension, car.mass, car.cg_height, base, step)
        vx += step * (base[0] + r * vy)
        vy += step * (base[1] - r * vx)
        r += step * yaw_moment / car.yaw_inertia
        yaw += step * r
        px += step * (vx * math.cos(yaw) - vy * math.sin(yaw))
        py += step * (vx * math.sin(yaw) + vy * math.cos(yaw))
        angle = angle + step * omega
    time = np.arange(samples) * (step * record_every)
    return Drive(car, time, body, wheels)


def _outputs(front: TireModel, rear: TireModel, kappa: np.ndarray, alpha: np.ndarray,
             load: np.ndarray, speed: np.ndarray) -> Any:
    """Return the tyres' outputs of two sets of the four wheels (front, front, rear, rear)."""
    if rear is front:
        return front.outputs(kappa, alpha, load, speed)
    axle = np.tile([True, True, False, False], kappa.size // 4)
    parts = [model.outputs(kappa[mask], alpha[mask], load[mask], speed[mask])
             for model, mask in ((front, axle), (rear, ~axle))]

    def joined(name: str) -> np.ndarray:
        whole = np.empty(kappa.size)
        for part, mask in zip(parts, (axle, ~axle)):
            whole[mask] = getattr(part, name)
        return whole
    return SimpleNamespace(**{name: joined(name) for name in ('fx', 'fy', 'mz', 'my')})


def _spin(omega: np.ndarray, fx: np.ndarray, fx_ahead: np.ndarray, my: np.ndarray,
          floor: np.ndarray, drive: np.ndarray, brake: np.ndarray, radius: float,
          inertia: float, step: float) -> np.ndarray:
    """
    Return the wheel speeds (rad/s) one step on: J domega/dt = T - R Fx + My - brake.

    Linearly implicit in the tyre force (its slope dFx/domega = dFx/dkappa R / floor,
    taken >= 0: past the peak the wheel may run away, as it does), the rolling resistance
    My (< 0, from the tyre) faded in over the first SLIP_SPEED_FLOOR of wheel speed so it
    never spins a wheel at rest; the brake then takes the speed towards 0, never past it.
    """
    slope = np.maximum((fx_ahead - fx) / SLOPE_STEP, 0.0) * radius / floor
    effective = inertia + step * radius * slope
    rolling = my * np.clip(omega * radius / SLIP_SPEED_FLOOR, -1.0, 1.0)
    free = omega + step * (drive - radius * fx + rolling) / effective
    stopping = step * brake / effective
    return np.sign(free) * np.maximum(np.abs(free) - stopping, 0.0)


def _smoothstep(time: float, start: float, rise: float) -> float:
    """Return 0 before ``start``, 1 after ``start + rise``, a cosine ramp between."""
    fraction = min(max((time - start) / rise, 0.0), 1.0)
    return 0.5 - 0.5 * math.cos(math.pi * fraction)


def _pulse(time: float, start: float, rise: float, end: float) -> float:
    """Return a smooth 0 -> 1 -> 0 pulse: up from ``start``, down to 0 at ``end``."""
    return _smoothstep(time, start, rise) * (1.0 - _smoothstep(time, end - rise, rise))


@dataclass(frozen=True)
class Manoeuvre:
    """
    The demo drive (25 s): rest, accelerate, brake in a left turn, slalom.

    0-1 s at rest; 1-9 s full throttle (rear-wheel drive, ~2.6 m/s^2, to ~19 m/s); coast;
    10-14.5 s a left turn (steering up to ``turn_steer``, 3-5 m/s^2 lateral) with the
    brakes from 11 to 13 s (65 % front, torques for ``brake_accel``, no ABS: the unloaded
    inner rear wheel locks, kappa = -1, for about a second and the rear slides, alpha up to
    0.13 rad); from 15 s a slalom (``slalom_steer`` at ``slalom_hz``, ~3.3 m/s^2 lateral)
    with the speed held at ``slalom_speed`` by the throttle.
    """

    car: Car = Car()
    drive_torque: float = 700.0       # N m per rear wheel while accelerating
    turn_steer: float = 0.03          # rad
    brake_accel: float = 5.5          # m/s^2 of braking in the turn
    brake_front_share: float = 0.65
    slalom_steer: float = 0.07        # rad
    slalom_hz: float = 0.5
    slalom_speed: float = 14.0        # m/s
    speed_gain: float = 400.0         # N m per m/s of speed error (per rear wheel)

    def __call__(self, time: float, vx: float) -> Controls:
        """Return the driver's controls at ``time`` s with the car at ``vx`` m/s."""
        rear = np.array([0.0, 0.0, 1.0, 1.0])
        torque = self.drive_torque * _pulse(time, 1.0, 0.5, 9.0)
        steer = self.turn_steer * _pulse(time, 10.0, 0.8, 14.5)
        total_brake = self.brake_accel * self.car.mass * self.car.wheel_radius * \
            _pulse(time, 11.0, 0.3, 13.0)
        front, back = self.brake_front_share / 2.0, (1.0 - self.brake_front_share) / 2.0
        brake = total_brake * np.array([front, front, back, back])
        if time >= 15.0:
            fade = _smoothstep(time, 15.0, 1.0)
            steer = fade * self.slalom_steer * math.sin(2 * math.pi * self.slalom_hz
                                                        * (time - 15.0))
            torque = fade * min(max(self.speed_gain * (self.slalom_speed - vx), 0.0),
                                self.drive_torque)
        return Controls(steer, torque * rear, brake)
