"""
The estimator's parameters: specs (name, type, unit, range, default) and the validated config.

The names are the contract shared by the node ``tire_slip_estimator`` and the offline tool
``tire_force_estimate`` (both read them from the same ROS params YAML):

* ``wheels``: four names, in the roles front left, front right, rear left, rear right;
* per wheel W: ``W.joint``, ``W.steering_joint`` (empty: not steered), ``W.radius``,
  ``W.joint_sign``, ``W.camber``, ``W.steering_scale`` and ``W.steering_offset`` (the
  road-wheel angle is ``W.steering_scale * position + W.steering_offset``);
* ``vehicle.*``: mass, wheelbase, CG position and height, tracks, roll-stiffness share, and
  where the CG is relative to the odometry child frame;
* ``odom.yaw_offset``, ``odom.lateral_velocity_offset``: the odometry twist's misalignment;
  ``imu.gyro_bias_x``, ``_y``, ``_z``: the gyro's bias (all found by ``tire_force_calibrate``);
* ``min_speed``, ``imu_timeout``, ``odom_timeout``, ``odom_alignment``, ``yaw_rate_source``;
* ``imu.*``: the IMU's position and mounting rotation; ``attitude_source`` and
  ``attitude_filter.time_constant``; ``lateral_velocity_source``, ``observer.*`` and the
  axles' cornering stiffnesses ``vehicle.*_cornering_stiffness``.

:func:`build_config` turns a mapping of values (any subset; the rest take their defaults)
into an immutable :class:`EstimatorConfig`, or raises ``ValueError`` naming the first bad
parameter. ``vehicle.front_roll_share`` defaults to the rear static share
``cg_to_front_axle / wheelbase`` of the values given (:func:`default_value`).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import re
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

DEFAULT_WHEELS = ('front_left', 'front_right', 'rear_left', 'rear_right')
#: The roles of the four wheels, in the order of ``wheels``.
ROLES = ('front left', 'front right', 'rear left', 'rear right')
WHEEL_NAME = re.compile(r'^[A-Za-z][A-Za-z0-9_]*$')
#: Parameters whose default is derived from others (None in their spec).
FRONT_ROLL_SHARE = 'vehicle.front_roll_share'
YAW_RATE_SOURCES = ('imu', 'odom')
#: Where roll and pitch come from (docs/estimation.md, "Levelling").
ATTITUDE_SOURCES = ('auto', 'odom', 'filter', 'none')
LATERAL_VELOCITY_SOURCES = ('odom', 'observer')
LATERAL_ACCELERATION_SOURCES = ('imu', 'odom')
#: How far beyond each axle (in wheelbases) and each side (m) an IMU may sit in the car.
IMU_OVERHANG = 0.5
IMU_SIDE_MARGIN = 0.3
#: Highest an IMU may sit above the ground, m.
IMU_MAX_HEIGHT = 3.0


@dataclass(frozen=True)
class Spec:
    """
    One parameter: its ROS name, type, default, unit, meaning and allowed values.

    ``kind`` is ``float``, ``int``, ``bool``, ``string`` or ``string_list`` (the ROS
    parameter type).
    Numbers must lie in ``minimum``..``maximum`` (an end is excluded when its ``*_open``
    flag is set); ``choices`` lists the allowed values of a string or an int. A ``default``
    of None is derived from other values (:func:`default_value`). ``read_only``: fixed at
    start (the node cannot change it at runtime).
    """

    name: str
    kind: str
    default: Any
    unit: str
    description: str
    minimum: float = -math.inf
    maximum: float = math.inf
    minimum_open: bool = False
    maximum_open: bool = False
    choices: Tuple[Any, ...] = ()
    read_only: bool = False

    def range_text(self) -> str:
        """Return the allowed values as text (``[0, 1]``, ``(0, inf)``, ``one of ...``)."""
        if self.choices:
            return 'one of ' + ', '.join(str(c) for c in self.choices)
        if self.kind == 'string':
            return 'a string'
        if self.kind == 'bool':
            return 'true or false'
        if self.kind == 'string_list':
            return 'a list of strings'
        left = '(' if self.minimum_open or math.isinf(self.minimum) else '['
        right = ')' if self.maximum_open or math.isinf(self.maximum) else ']'
        return f'{left}{_number(self.minimum)}, {_number(self.maximum)}{right}'

    def check(self, value: Any) -> Any:
        """Return ``value`` in this spec's type, or raise ``ValueError`` naming the spec."""
        if self.kind in ('float', 'int'):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or (
                    self.kind == 'int' and not isinstance(value, int)):
                wanted = 'a whole number' if self.kind == 'int' else 'a number'
                raise ValueError(f'{self.name}: must be {wanted} in {self.range_text()}, '
                                 f'got {value!r}')
            number = int(value) if self.kind == 'int' else float(value)
            if not (math.isfinite(number) and self._in_range(number)):
                raise ValueError(f'{self.name}: must be a finite number in '
                                 f'{self.range_text()}, got {value!r}')
            return number
        if self.kind == 'bool':
            if not isinstance(value, bool):
                raise ValueError(f'{self.name}: must be true or false, got {value!r}')
            return value
        if self.kind == 'bool':
            if not isinstance(value, bool):
                raise ValueError(f'{self.name}: must be true or false, got {value!r}')
            return value
        if self.kind == 'string_list':
            if isinstance(value, str) or not all(isinstance(v, str) for v in value):
                raise ValueError(f'{self.name}: must be a list of strings, got {value!r}')
            return tuple(value)
        if not isinstance(value, str) or (self.choices and value not in self.choices):
            raise ValueError(f'{self.name}: must be {self.range_text()}, got {value!r}')
        return value

    def _in_range(self, number: float) -> bool:
        if self.choices:
            return number in self.choices
        low = number > self.minimum if self.minimum_open else number >= self.minimum
        high = number < self.maximum if self.maximum_open else number <= self.maximum
        return low and high


def _number(value: float) -> str:
    return ('-inf' if value < 0 else 'inf') if math.isinf(value) else f'{value:g}'


def _vehicle(name: str, default: Optional[float], unit: str, description: str,
             **limits: Any) -> Spec:
    return Spec(f'vehicle.{name}', 'float', default, unit, description, **limits)


#: What observing forces from the car's motion needs (estimation.observed_forces);
#: 0 for an inertia means unknown: that force is not observed.
OBSERVED_FORCE_SPECS: Tuple[Spec, ...] = (
    _vehicle('yaw_inertia', 0.0, 'kg m^2', 'Yaw moment of inertia about the centre of gravity; '
             '0 = unknown: no axle lateral forces are observed', minimum=0.0, maximum=1.0e7),
    _vehicle('drag_area', 0.0, 'm^2', 'Aerodynamic drag coefficient times frontal area (CdA); '
             '0 = no drag in the longitudinal balance', minimum=0.0, maximum=100.0),
    _vehicle('air_density', 1.2, 'kg/m^3', 'Air density of the drag', minimum=0.0,
             minimum_open=True, maximum=10.0),
    _vehicle('rolling_resistance', 0.0, '', "Rolling-resistance coefficient f of each wheel's "
             "moment f R Fz in its spin balance (0: none; the tyre models' Fx already carry "
             'the rolling resistance at the contact)', minimum=0.0, maximum=0.5),
    Spec('observed_force.window', 'int', 11, 'samples', 'Samples of the least-squares line '
         'that differentiates the yaw rate and wheel speeds and levels every input (odd): '
         'offline centred (no lag), live the last ones (lag (window - 1) / 2 periods)',
         minimum=3, maximum=1001),
    Spec('observed_force.acceleration_noise', 'float', 0.05, 'm/s^2', 'Standard deviation of '
         "each sample of the IMU's specific force x, y, for the forces' uncertainty",
         minimum=0.0, maximum=100.0),
    Spec('observed_force.yaw_rate_noise', 'float', 0.002, 'rad/s', 'Standard deviation of '
         'each yaw-rate sample', minimum=0.0, maximum=10.0),
    Spec('observed_force.wheel_speed_noise', 'float', 0.02, 'rad/s', 'Standard deviation of '
         'each wheel joint velocity sample', minimum=0.0, maximum=100.0),
    Spec('observed_force.effort_noise', 'float', 1.0, 'N m', 'Standard deviation of each '
         'effort (torque) sample', minimum=0.0, maximum=1.0e5),
    Spec('observed_force.mass_error', 'float', 0.02, '', 'Relative standard error of '
         'vehicle.mass', minimum=0.0, maximum=1.0),
    Spec('observed_force.yaw_inertia_error', 'float', 0.05, '', 'Relative standard error of '
         'vehicle.yaw_inertia', minimum=0.0, maximum=1.0),
    Spec('observed_force.wheel_inertia_error', 'float', 0.1, '', 'Relative standard error of '
         'each W.inertia', minimum=0.0, maximum=1.0),
)

#: The parameters that are not per wheel, ``wheels`` first.
GLOBAL_SPECS: Tuple[Spec, ...] = (
    Spec('wheels', 'string_list', list(DEFAULT_WHEELS), '',
         'Four wheel names W, in the roles front left, front right, rear left, rear right '
         '(read-only). Each wheel has the outputs W/slip, W/load, W/velocity and the '
         "parameters W.*; they must match the force node's wheels", read_only=True),
    _vehicle('mass', 1600.0, 'kg', 'Vehicle mass (sprung and unsprung) carried by the four '
             'wheels', minimum=0.0, minimum_open=True, maximum=100000.0),
    _vehicle('wheelbase', 2.7, 'm', 'Distance from the front to the rear axle',
             minimum=0.0, minimum_open=True, maximum=30.0),
    _vehicle('cg_to_front_axle', 1.2, 'm', 'Distance from the front axle back to the '
             'centre of gravity (at most the wheelbase)', minimum=0.0, maximum=30.0),
    _vehicle('cg_height', 0.55, 'm', 'Height of the centre of gravity above the ground',
             minimum=0.0, maximum=10.0),
    _vehicle('track_front', 1.6, 'm', "Front track: distance between the front wheels' "
             'contact centres', minimum=0.0, minimum_open=True, maximum=10.0),
    _vehicle('track_rear', 1.6, 'm', 'Rear track', minimum=0.0, minimum_open=True,
             maximum=10.0),
    _vehicle('front_roll_share', None, '', 'Share of the lateral load transfer taken by '
             'the front axle (its share of the roll stiffness); default the rear static '
             'share cg_to_front_axle / wheelbase', minimum=0.0, maximum=1.0),
    _vehicle('reference_to_cg', 0.0, 'm', 'How far the centre of gravity is ahead of the '
             "odometry child frame's origin along x (negative: behind it); the odometry "
             'twist is the velocity of that origin', minimum=-30.0, maximum=30.0),
    Spec('odom.yaw_offset', 'float', 0.0, 'rad', "Rotation about z of the odometry twist's "
         'frame against the vehicle frame: the vehicle-frame velocity is the twist (after '
         'odom.lateral_velocity_offset) rotated by this angle; a twist that shows vy = '
         '-tan(angle) vx on a straight needs this angle', minimum=-0.5, maximum=0.5),
    Spec('odom.lateral_velocity_offset', 'float', 0.0, 'm/s', "Offset of the odometry's "
         'lateral velocity: subtracted from twist.linear.y', minimum=-5.0, maximum=5.0),
    Spec('imu.gyro_bias_x', 'float', 0.0, 'rad/s', "Bias of the gyro's x axis: subtracted "
         'from angular_velocity.x (the estimator reads only z today; the bias is kept with '
         'the others for an IMU mounting rotation, which mixes x and y into the yaw rate)',
         minimum=-1.0, maximum=1.0),
    Spec('imu.gyro_bias_y', 'float', 0.0, 'rad/s', "Bias of the gyro's y axis: subtracted "
         'from angular_velocity.y (see imu.gyro_bias_x)', minimum=-1.0, maximum=1.0),
    Spec('imu.gyro_bias_z', 'float', 0.0, 'rad/s', "Bias of the gyro's z axis: subtracted "
         'from angular_velocity.z, the yaw rate', minimum=-1.0, maximum=1.0),
    Spec('min_speed', 'float', 1.0, 'm/s', 'Wheel-centre speed below which slip ratio and slip '
         'angle are brought smoothly to 0 (and the slip-ratio denominator never falls '
         'below)', minimum=0.0, minimum_open=True, maximum=50.0),
    Spec('imu_timeout', 'float', 0.1, 's', 'Longest distance between a joint_states stamp '
         'and the IMU samples used for it (by header stamps); farther ones are stale: no '
         'output',
         minimum=0.0, minimum_open=True, maximum=86400.0),
    Spec('odom_timeout', 'float', 0.1, 's', 'Longest distance between a joint_states stamp '
         'and the odometry samples used for it (by header stamps); farther ones are stale: '
         'no output', minimum=0.0, minimum_open=True, maximum=86400.0),
    Spec('odom_alignment', 'string', 'interpolate', '', 'How odometry is aligned to a '
         "joint_states stamp: 'interpolate' between the samples around it (live, a message "
         "waits up to max_wait for the sample after it), or 'latest': the latest sample at or "
         'before it (live, no wait: for odometry slower than joint_states where latency '
         'counts)', choices=('interpolate', 'latest')),
    Spec('yaw_rate_source', 'string', 'imu', '', "Where the yaw rate comes from: the IMU's "
         'body rates turned about the vertical (levelled by the attitude), or the '
         "odometry's twist.angular.z", choices=YAW_RATE_SOURCES),
    Spec('imu.x', 'float', 0.0, 'm', 'IMU position along x (forward) from the odometry child '
         "frame's origin; the CG is at (vehicle.reference_to_cg, 0, 0) in that frame",
         minimum=-30.0, maximum=30.0),
    Spec('imu.y', 'float', 0.0, 'm', 'IMU position along y (left) from the odometry child '
         "frame's origin", minimum=-10.0, maximum=10.0),
    Spec('imu.z', 'float', 0.0, 'm', 'IMU position along z (up) from the odometry child '
         "frame's origin, taken at the CG's height (positive: above the CG)",
         minimum=-10.0, maximum=10.0),
    Spec('imu.roll', 'float', 0.0, 'rad', "Mounting roll of the IMU's frame relative to the "
         'vehicle frame (about x, after yaw and pitch: R = Rz(yaw) Ry(pitch) Rx(roll))',
         minimum=-math.pi, maximum=math.pi),
    Spec('imu.pitch', 'float', 0.0, 'rad', "Mounting pitch of the IMU's frame (about y)",
         minimum=-math.pi / 2, maximum=math.pi / 2),
    Spec('imu.yaw', 'float', 0.0, 'rad', "Mounting yaw of the IMU's frame (about z)",
         minimum=-math.pi, maximum=math.pi),
    Spec('attitude_source', 'string', 'auto', '', "Where the body's roll and pitch come from: "
         "auto: the IMU's orientation where REP 145 says it is provided, else the "
         "odometry's pose; odom: the odometry's pose; filter: an attitude filter on the gyro "
         'and the accelerometer; none: level (the body frame as the road frame)',
         choices=ATTITUDE_SOURCES),
    Spec('attitude_filter.time_constant', 'float', 1.0, 's', 'Time constant of the attitude '
         "filter's pull towards the accelerometer's gravity direction (attitude_source "
         'filter): longer trusts the gyro longer', minimum=0.0, minimum_open=True,
         maximum=100.0),
    Spec('lateral_velocity_source', 'string', 'odom', '', 'Where the lateral velocity comes '
         "from: the odometry's twist.linear.y, or observer: estimated from lateral "
         'acceleration, yaw rate, speed, steering and the cornering stiffnesses (for an '
         'odometry without lateral velocity)', choices=LATERAL_VELOCITY_SOURCES),
    Spec('lateral_acceleration_source', 'string', 'imu', '', 'Where the lateral specific '
         "force comes from: the IMU's, or odom: r v_x (loads) and r v_x + v_y' (observed "
         'forces) of the odometry at the CG, for a log without lateral acceleration (a road '
         'bank is then not in it)', choices=LATERAL_ACCELERATION_SOURCES),
    Spec('observer.time_constant', 'float', 0.3, 's', "Time constant of the observer's pull "
         "towards the tyre model's lateral velocity (its integration of the lateral "
         'acceleration carries it in between)', minimum=0.0, minimum_open=True,
         maximum=60.0),
    Spec('observer.min_speed', 'float', 3.0, 'm/s', 'Speed below which the observer takes '
         "the lateral velocity of rolling without slip (the rear axle's centre moving "
         'straight)', minimum=0.0, minimum_open=True, maximum=50.0),
    Spec('observer.friction', 'float', 1.0, '', "Friction coefficient of the observer's "
         'axle model: each axle force saturates at friction times its load', minimum=0.05,
         maximum=3.0),
    _vehicle('front_cornering_stiffness', 0.0, 'N/rad', 'Cornering stiffness of the front '
             'axle (both wheels): lateral force per rad of slip angle at small angles; 0: '
             'unknown (the observer then refuses to run)', minimum=0.0, maximum=1e7),
    _vehicle('rear_cornering_stiffness', 0.0, 'N/rad', 'Cornering stiffness of the rear '
             'axle (both wheels); 0: unknown', minimum=0.0, maximum=1e7),
) + OBSERVED_FORCE_SPECS
GLOBALS: Mapping[str, Spec] = {spec.name: spec for spec in GLOBAL_SPECS}
#: Prefixes of the global parameters (vehicle, imu, ...): no wheel may be named so.
RESERVED = frozenset(name.split('.')[0] for name in GLOBALS if '.' in name)
#: Settings of the live node only (waiting for samples, force arrows); the offline tool
#: reads the same file and skips them.
NODE_ONLY_SPECS: Tuple[Spec, ...] = (
    Spec('max_wait', 'float', 0.05, 's', 'Longest wait of a joint_states message for an IMU '
         'and an odometry sample at or after its stamp (steady clock); then it is decided '
         'with the samples there are (the latest held, or stale)', minimum=0.0, maximum=1.0),
    Spec('publish_observed_forces', 'bool', True, '', 'Publish the forces observed from the '
         "car's motion live (vehicle/, front_axle/, rear_axle/, W/observed_force); false "
         'saves their cost per cycle (see docs/benchmarks.md)'),
    Spec('publish_markers', 'bool', False, '', 'Publish visualization_msgs/MarkerArray arrows '
         "of each wheel's Fx, Fy (from the force node's W/force) at its contact point on markers "
         '(read-only)', read_only=True),
    Spec('marker_frame', 'string', 'base_link', '', 'frame_id of the arrows: the vehicle '
         'frame, the odometry child frame whose origin the wheel positions are measured from'),
    Spec('marker_scale', 'float', 0.0002, 'm/N', 'Arrow length per newton of force',
         minimum=0.0, minimum_open=True, maximum=1.0),
    Spec('marker_rate', 'float', 10.0, 'Hz', 'How often the arrows are published (read-only)',
         minimum=0.0, minimum_open=True, maximum=100.0, read_only=True),
)
NODE_ONLY: Mapping[str, Spec] = {spec.name: spec for spec in NODE_ONLY_SPECS}
#: Leaf names of the per-wheel parameters ``W.<leaf>``.
WHEEL_LEAVES = ('joint', 'steering_joint', 'radius', 'joint_sign', 'camber', 'steering_scale',
                'steering_offset', 'inertia', 'effort_is_torque', 'effort_sign')


def wheel_specs(wheel: str, role: int) -> Tuple[Spec, ...]:
    """Return the specs of wheel ``wheel`` in role ``role`` (0..3, see ``ROLES``)."""
    front = role < 2
    return (
        Spec(f'{wheel}.joint', 'string', f'{wheel}_wheel_joint', '',
             f"JointState name of the {ROLES[role]} wheel's rotation joint (velocity in "
             'rad/s)'),
        Spec(f'{wheel}.steering_joint', 'string', f'{wheel}_steering_joint' if front else '',
             '', f"JointState name of the {ROLES[role]} wheel's steering joint (position "
             'in rad, positive steering left, about +z); empty: not steered'),
        Spec(f'{wheel}.radius', 'float', 0.3, 'm', f'Effective rolling radius of the '
             f'{ROLES[role]} wheel: omega * radius is its circumferential speed',
             minimum=0.0, minimum_open=True, maximum=5.0),
        Spec(f'{wheel}.joint_sign', 'int', 1, '', f"Sign of the {ROLES[role]} wheel's "
             'joint velocity when it rolls forward', choices=(1, -1)),
        Spec(f'{wheel}.camber', 'float', 0.0, 'rad', f'Static camber (inclination) of the '
             f'{ROLES[role]} wheel, ISO sign: positive tilts the wheel top to the right '
             '(-y)', minimum=-0.5, maximum=0.5),
        Spec(f'{wheel}.steering_scale', 'float', 1.0, '', 'Road-wheel angle of the '
             f"{ROLES[role]} wheel per unit of its steering joint's position (a negative "
             'value mirrors a steering sign opposite to the vehicle frame)',
             minimum=-10.0, maximum=10.0),
        Spec(f'{wheel}.steering_offset', 'float', 0.0, 'rad', f'Added to the {ROLES[role]} '
             "wheel's scaled steering position to give its road-wheel angle (the angle "
             'the joint reads when the wheel points straight ahead, negated)',
             minimum=-0.5, maximum=0.5),
    ) + observed_wheel_specs(wheel, role)


def observed_wheel_specs(wheel: str, role: int) -> Tuple[Spec, ...]:
    """Return the specs of wheel ``wheel`` that observing its Fx from its torque needs."""
    return (
        Spec(f'{wheel}.inertia', 'float', 0.0, 'kg m^2', f'Spin inertia of the {ROLES[role]} '
             'wheel (with what turns with it); 0 = unknown: its Fx is not observed',
             minimum=0.0, maximum=1000.0),
        Spec(f'{wheel}.effort_is_torque', 'bool', False, '', f'Whether the {ROLES[role]} wheel '
             "joint's JointState effort is its drive/brake torque at the wheel, N m (then "
             "its Fx is observed from I w' = T - R Fx); needs W.inertia"),
        Spec(f'{wheel}.effort_sign', 'int', 1, '', f"Sign of the {ROLES[role]} wheel's effort "
             'when it drives the car forward', choices=(1, -1)),
    )


def check_wheels(wheels: Any) -> Tuple[str, ...]:
    """Return four distinct valid wheel names as a tuple, or raise ``ValueError``."""
    wheels = GLOBALS['wheels'].check(wheels)
    if len(wheels) != len(ROLES):
        raise ValueError(f'wheels: need four names ({", ".join(ROLES)}), got {list(wheels)}')
    for wheel in wheels:
        if not WHEEL_NAME.match(wheel):
            raise ValueError(f'wheels: {wheel!r} is not a valid wheel name (a letter, then '
                             'letters, digits or _)')
        if wheel in RESERVED or wheel in GLOBALS or wheel in NODE_ONLY:
            raise ValueError(f'wheels: {wheel!r} is reserved (a parameter name)')
    if len(set(wheels)) != len(wheels):
        raise ValueError(f'wheels: duplicate names in {list(wheels)}')
    return wheels


def specs_for(wheels: Sequence[str] = DEFAULT_WHEELS) -> Dict[str, Spec]:
    """
    Return every spec of an estimator with ``wheels`` (checked), by ROS name, in order.

    The globals, each wheel's, then the node-only settings.
    """
    wheels = check_wheels(list(wheels))
    specs = dict(GLOBALS)
    for role, wheel in enumerate(wheels):
        specs.update({spec.name: spec for spec in wheel_specs(wheel, role)})
    specs.update({spec.name: spec for spec in NODE_ONLY_SPECS})
    return specs


def default_value(spec: Spec, values: Mapping[str, Any]) -> Any:
    """
    Return the default of ``spec`` given the other ``values`` (with defaults filled).

    Only ``vehicle.front_roll_share`` depends on others: the rear static share.
    """
    if spec.default is not None:
        return list(spec.default) if isinstance(spec.default, list) else spec.default
    return float(values['vehicle.cg_to_front_axle']) / float(values['vehicle.wheelbase'])


@dataclass(frozen=True)
class EstimatorConfig:
    """
    A validated parameter set, with the per-wheel arrays the estimation uses.

    ``values`` holds every parameter by ROS name; the arrays are in the order of
    ``wheels`` (read-only numpy arrays): wheel-centre positions ``x``, ``y`` (m, from the
    odometry child frame's origin, x forward, y left), rolling ``radius`` (m), ``joint_sign``,
    static ``camber`` (rad), ``steered`` (bool), ``steering_scale`` (-) and
    ``steering_offset`` (rad).
    """

    values: Mapping[str, Any]
    wheels: Tuple[str, ...]
    joints: Tuple[str, ...]
    steering_joints: Tuple[str, ...]
    x: np.ndarray
    y: np.ndarray
    radius: np.ndarray
    joint_sign: np.ndarray
    camber: np.ndarray
    steered: np.ndarray
    steering_scale: np.ndarray
    steering_offset: np.ndarray

    def __getitem__(self, name: str) -> Any:
        """Return the value of the parameter ``name``."""
        return self.values[name]

    @property
    def mass(self) -> float:
        """Return the vehicle mass, kg."""
        return self.values['vehicle.mass']

    @property
    def min_speed(self) -> float:
        """Return the speed below which slips fade to 0, m/s."""
        return self.values['min_speed']


def complete(values: Mapping[str, Any]) -> Dict[str, Any]:
    """
    Return ``values`` with every missing parameter at its default, in spec order.

    Raises ``ValueError`` for an unknown name or a bad ``wheels``; other values are not
    checked here (:func:`build_config` does).
    """
    wheels = check_wheels(values.get('wheels', GLOBALS['wheels'].default))
    specs = specs_for(wheels)
    unknown = sorted(set(values) - set(specs))
    if unknown:
        raise ValueError(f'unknown parameter(s): {", ".join(unknown)}')
    result: Dict[str, Any] = {}
    for name, spec in specs.items():
        if name in values:
            result[name] = values[name]
        elif spec.default is not None:
            result[name] = default_value(spec, result)
    if FRONT_ROLL_SHARE not in result:
        try:
            result[FRONT_ROLL_SHARE] = default_value(specs[FRONT_ROLL_SHARE], result)
        except (TypeError, ValueError, ZeroDivisionError):
            result[FRONT_ROLL_SHARE] = math.nan  # the geometry's own error is raised first
    return {name: result[name] for name in specs}


def check_geometry(checked: Mapping[str, Any]) -> None:
    """Raise ``ValueError`` when the CG is behind the rear axle (checked values by name)."""
    wheelbase, cg = checked['vehicle.wheelbase'], checked['vehicle.cg_to_front_axle']
    if cg > wheelbase:
        raise ValueError(f'vehicle.cg_to_front_axle: {cg:g} m is behind the rear axle '
                         f'(wheelbase {wheelbase:g} m)')


def check_imu_position(checked: Mapping[str, Any]) -> None:
    """
    Raise ``ValueError`` when the IMU position lies outside the car.

    The car: from half a wheelbase behind the rear axle to half a wheelbase ahead of the
    front one, the widest track's half plus IMU_SIDE_MARGIN to each side, from the ground to
    IMU_MAX_HEIGHT (imu.z is measured from the CG's height).
    """
    wheelbase = checked['vehicle.wheelbase']
    front = checked['vehicle.reference_to_cg'] + checked['vehicle.cg_to_front_axle']
    low, high = front - wheelbase * (1.0 + IMU_OVERHANG), front + wheelbase * IMU_OVERHANG
    side = max(checked['vehicle.track_front'], checked['vehicle.track_rear']) / 2.0 + \
        IMU_SIDE_MARGIN
    height = checked['vehicle.cg_height']
    limits = (('imu.x', low, high, 'half a wheelbase beyond either axle'),
              ('imu.y', -side, side, 'half the widest track plus '
               f'{IMU_SIDE_MARGIN:g} m to each side'),
              ('imu.z', -height, IMU_MAX_HEIGHT - height, 'from the ground to '
               f'{IMU_MAX_HEIGHT:g} m above it, measured from the CG height'))
    for name, lowest, highest, what in limits:
        if not lowest <= checked[name] <= highest:
            raise ValueError(f'{name}: {checked[name]:g} m is outside the car (from '
                             f'{lowest:g} to {highest:g} m: {what})')


def check_observer(checked: Mapping[str, Any]) -> None:
    """Raise ``ValueError`` when the observer is chosen without the stiffnesses it needs."""
    if checked['lateral_velocity_source'] != 'observer':
        return
    if checked['lateral_acceleration_source'] == 'odom':
        raise ValueError('lateral_velocity_source: observer integrates the lateral '
                         'acceleration, which lateral_acceleration_source odom makes of v_y')
    missing = [name for name in ('vehicle.front_cornering_stiffness',
                                 'vehicle.rear_cornering_stiffness') if checked[name] <= 0.0]
    if missing:
        raise ValueError(f'lateral_velocity_source: observer needs {" and ".join(missing)} '
                         '(N/rad per axle, > 0)')


def build_config(values: Mapping[str, Any]) -> EstimatorConfig:
    """Return the config of ``values`` over the defaults; raise ``ValueError`` if invalid."""
    full = complete(values)
    specs = specs_for(full['wheels'])
    checked: Dict[str, Any] = {}
    for name, value in full.items():
        if name == FRONT_ROLL_SHARE:  # its default needs a valid geometry: check that first
            check_geometry(checked)
        checked[name] = specs[name].check(value)
    wheelbase = checked['vehicle.wheelbase']
    wheels = checked['wheels']
    joints = tuple(checked[f'{w}.joint'] for w in wheels)
    steering = tuple(checked[f'{w}.steering_joint'] for w in wheels)
    for wheel, joint in zip(wheels, joints):
        if not joint:
            raise ValueError(f"{wheel}.joint: must name the wheel's joint, got an empty string")
    named = [j for j in joints + steering if j]
    repeated = sorted({j for j in named if named.count(j) > 1})
    if repeated:
        raise ValueError(f'joint name(s) {", ".join(repeated)} given to more than one '
                         'wheel or steering joint')
    for wheel in wheels:
        if checked[f'{wheel}.effort_is_torque'] and not checked[f'{wheel}.inertia'] > 0.0:
            raise ValueError(f'{wheel}.effort_is_torque: the effort is a torque but '
                             f'{wheel}.inertia is 0 (unknown); give the spin inertia of the wheel')
    check_imu_position(checked)
    check_observer(checked)
    if checked['observed_force.window'] % 2 == 0:
        raise ValueError('observed_force.window: must be odd, got '
                         f'{checked["observed_force.window"]}')
    front_x = checked['vehicle.reference_to_cg'] + checked['vehicle.cg_to_front_axle']
    half_tracks = (checked['vehicle.track_front'] / 2.0, checked['vehicle.track_rear'] / 2.0)

    def array(items: Sequence[Any], dtype: Any = float) -> np.ndarray:
        result = np.array(items, dtype=dtype)
        result.flags.writeable = False
        return result
    return EstimatorConfig(
        values=checked, wheels=wheels, joints=joints, steering_joints=steering,
        x=array([front_x, front_x, front_x - wheelbase, front_x - wheelbase]),
        y=array([half_tracks[0], -half_tracks[0], half_tracks[1], -half_tracks[1]]),
        radius=array([checked[f'{w}.radius'] for w in wheels]),
        joint_sign=array([checked[f'{w}.joint_sign'] for w in wheels]),
        camber=array([checked[f'{w}.camber'] for w in wheels]),
        steered=array([bool(s) for s in steering], bool),
        steering_scale=array([checked[f'{w}.steering_scale'] for w in wheels]),
        steering_offset=array([checked[f'{w}.steering_offset'] for w in wheels]))
