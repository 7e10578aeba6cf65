"""The estimation library against hand-worked cases: kinematics, loads, alignment, params."""

import math
import subprocess
import sys

import numpy as np
import pytest
from tire_force_node.common.param_file import ParamsFileError
from tire_force_node.estimation import build_config, estimate, Inputs
from tire_force_node.estimation.alignment import (align, EXACT, HELD, INTERPOLATED, LiveAligner,
                                                  SampleBuffer, sorted_stream, STALE)
from tire_force_node.estimation.joints import JointReader
from tire_force_node.estimation.kinematics import fade
from tire_force_node.estimation.params_file import config_from_params_file

G = 9.81
# The demo car: m 1600 kg, L 2.7 m, a 1.2 m (b 1.5 m), h 0.55 m, tracks 1.6 m, R 0.3 m.
STATIC_FRONT = 1600 * G * 1.5 / 2.7 / 2  # 4360 N per front wheel
STATIC_REAR = 1600 * G * 1.2 / 2.7 / 2  # 3488 N per rear wheel
MS = 1_000_000


@pytest.fixture
def car():
    return build_config({})


def one(vx=0.0, vy=0.0, yaw_rate=0.0, omega=(0.0,) * 4, steering=(0.0,) * 4,
        force=(0.0, 0.0, G)):
    """Return Inputs of one instant."""
    return Inputs(joint_velocity=np.array([omega], float), steering=np.array([steering], float),
                  vx=np.array([vx]), vy=np.array([vy]), yaw_rate=np.array([yaw_rate]),
                  specific_force=np.array([force], float))


# Kinematics and loads -----------------------------------------------------------------

def test_straight_line_slip_from_omega_r(car):
    kappa = np.array([0.05, 0.05, -0.02, 0.0])
    omega = 20.0 * (1.0 + kappa) / 0.3
    out = estimate(car, one(vx=20.0, omega=omega))
    np.testing.assert_allclose(out.slip_ratio[0], kappa, atol=1e-12)
    np.testing.assert_array_equal(out.slip_angle[0], 0.0)
    np.testing.assert_array_equal(out.speed[0], 20.0)
    np.testing.assert_allclose(out.normal_load[0],
                               [STATIC_FRONT, STATIC_FRONT, STATIC_REAR, STATIC_REAR], rtol=1e-12)
    assert out.normal_load.sum() == pytest.approx(1600 * G)
    assert not out.airborne.any()


def test_steady_left_turn(car):
    # 15 m/s on a 50 m radius to the left: yaw rate 0.3 rad/s, lateral specific force
    # 4.5 m/s^2 towards +y. Wheel centres (x, y): FL (1.2, 0.8) moves at (14.76, 0.36) m/s,
    # FR (1.2, -0.8) at (15.24, 0.36), RL (-1.5, 0.8) at (14.76, -0.45), RR at (15.24, -0.45).
    steering = (math.atan2(0.36, 14.76), math.atan2(0.36, 15.24), 0.0, 0.0)
    plane = np.array([math.hypot(14.76, 0.36), math.hypot(15.24, 0.36), 14.76, 15.24])
    out = estimate(car, one(vx=15.0, yaw_rate=0.3, omega=plane / 0.3, steering=steering,
                            force=(0.0, 4.5, G)))
    np.testing.assert_allclose(out.speed[0], plane, rtol=1e-12)
    assert out.speed[0, 0] < out.speed[0, 1] and out.speed[0, 2] < out.speed[0, 3]  # inner
    np.testing.assert_allclose(out.slip_ratio[0], 0.0, atol=1e-12)  # free rolling
    # Steered along their path the fronts have no slip angle; the rears drift outwards
    # (to the right of their plane): alpha < 0, which gives Fy > 0, towards the centre.
    np.testing.assert_allclose(out.slip_angle[0], [0.0, 0.0, math.atan2(-0.45, 14.76),
                                                   math.atan2(-0.45, 15.24)], atol=1e-12)
    # Roll moment m f_y h = 3960 N*m: front 4/9 of it over 1.6 m = 1100 N, rear 1375 N.
    np.testing.assert_allclose(out.normal_load[0], [
        STATIC_FRONT - 1100.0, STATIC_FRONT + 1100.0, STATIC_REAR - 1375.0,
        STATIC_REAR + 1375.0], rtol=1e-12)
    assert out.normal_load.sum() == pytest.approx(1600 * G, rel=1e-12)


def test_braking_moves_load_forwards_and_a_slope_is_gravity_too(car):
    # Braking at 5 m/s^2: f_x = -5, transfer m f_x h / L = 1629.6 N to the front axle.
    out = estimate(car, one(vx=10.0, force=(-5.0, 0.0, G)))
    transfer = 1600 * 5.0 * 0.55 / 2.7
    np.testing.assert_allclose(out.normal_load[0], [STATIC_FRONT + transfer / 2] * 2
                               + [STATIC_REAR - transfer / 2] * 2, rtol=1e-12)
    # Parked nose-up on a 10 % slope the accelerometer reads g (sin, 0, cos): more rear load.
    theta = math.atan(0.1)
    out = estimate(car, one(force=(G * math.sin(theta), 0.0, G * math.cos(theta))))
    sin, cos = math.sin(theta), math.cos(theta)
    np.testing.assert_allclose(out.normal_load[0, [0, 2]], [
        1600 * G * (cos * 1.5 - sin * 0.55) / 2.7 / 2,
        1600 * G * (cos * 1.2 + sin * 0.55) / 2.7 / 2], rtol=1e-12)
    assert out.normal_load[0, 2] > STATIC_REAR * cos and out.normal_load[0, 0] < \
        STATIC_FRONT * cos
    assert out.normal_load.sum() == pytest.approx(1600 * G * math.cos(theta))


def test_reverse_uses_the_speed_magnitude(car):
    free = estimate(car, one(vx=-5.0, omega=(-5.0 / 0.3,) * 4))
    np.testing.assert_allclose(free.slip_ratio, 0.0, atol=1e-12)
    np.testing.assert_array_equal(free.speed, -5.0)
    # Spinning backwards faster than the car moves: the tire pushes backwards (-Fx).
    driven = estimate(car, one(vx=-5.0, vy=0.5, omega=(-5.5 / 0.3,) * 4))
    np.testing.assert_allclose(driven.slip_ratio, -0.1, rtol=1e-12)
    # Sliding to the left while reversing is still alpha > 0 (Fy to the right).
    np.testing.assert_allclose(driven.slip_angle, math.atan2(0.5, 5.0), rtol=1e-12)
    locked = estimate(car, one(vx=-5.0))
    np.testing.assert_array_equal(locked.slip_ratio, 1.0)  # the force points forwards


def test_standstill_brings_slips_to_zero_smoothly(car):
    still = estimate(car, one(omega=(3.0,) * 4, steering=(0.3, 0.3, 0, 0)))
    np.testing.assert_array_equal(still.slip_ratio, 0.0)
    np.testing.assert_array_equal(still.slip_angle, 0.0)
    assert np.isfinite(still.normal_load).all()
    # At half of min_speed (1 m/s) the smoothstep is 0.5; the denominator is min_speed.
    half = estimate(car, one(vx=0.5, vy=0.0, omega=(0.55 / 0.3,) * 4))
    np.testing.assert_allclose(half.slip_ratio, 0.05 * 0.5, rtol=1e-12)
    assert fade(np.array([0.0, 0.25, 1.0, 7.0]), 1.0).tolist() == [0.0, 0.15625, 1.0, 1.0]
    # Continuous at min_speed: just below it nearly the full value.
    near = estimate(car, one(vx=0.999, omega=(1.0989 / 0.3,) * 4))
    np.testing.assert_allclose(near.slip_ratio, 0.0999 / 1.0 * fade(np.array(0.999), 1.0),
                               rtol=1e-9)
    assert near.slip_ratio[0, 0] == pytest.approx(0.0999, rel=1e-5)


def test_locked_wheel_at_speed_is_minus_one(car):
    out = estimate(car, one(vx=20.0, yaw_rate=0.1, omega=(0.0, 60.0, 0.0, 0.0),
                            steering=(0.05, 0.05, 0, 0)))
    assert out.slip_ratio[0, 0] == -1.0 and out.slip_ratio[0, 2] == -1.0
    assert out.slip_ratio[0, 3] == -1.0 and out.slip_ratio[0, 1] > -1.0


def test_lifted_wheels_are_airborne_with_zero_load(car):
    # 20 m/s^2 to the left: the left wheels' loads would be negative.
    out = estimate(car, one(vx=20.0, yaw_rate=1.0, force=(0.0, 20.0, G)))
    assert out.airborne[0].tolist() == [True, False, True, False]
    assert out.normal_load[0, 0] == 0.0 and out.normal_load[0, 2] == 0.0
    assert out.normal_load[0, 1] > 2 * STATIC_FRONT
    # An IMU mounted upside down (REP 145 sign wrong) lifts every wheel.
    assert estimate(car, one(force=(0, 0, -G))).airborne.all()


def test_joint_sign_radius_and_reference_point():
    config = build_config({'front_left.joint_sign': -1, 'rear_right.radius': 0.35,
                           'vehicle.reference_to_cg': 1.0, 'front_right.camber': 0.02})
    np.testing.assert_allclose(config.x, [2.2, 2.2, -0.5, -0.5])
    out = estimate(config, one(vx=10.0, omega=(-10 / 0.3, 10 / 0.3, 10 / 0.3, 10 / 0.35)))
    np.testing.assert_allclose(out.slip_ratio, 0.0, atol=1e-12)
    np.testing.assert_array_equal(out.camber[0], [0.0, 0.02, 0.0, 0.0])
    # Yawing about the odometry origin 1 m behind the CG: the rear axle (0.5 m behind the
    # origin) moves to the right, v_y = r * x = -0.25 m/s, the front to the left.
    turn = estimate(config, one(vx=10.0, yaw_rate=0.5, omega=(-10 / 0.3,) + (10 / 0.3,) * 3))
    assert turn.slip_angle[0, 2] == pytest.approx(math.atan2(-0.25, 10.0 - 0.5 * 0.8))
    assert turn.slip_angle[0, 0] == pytest.approx(math.atan2(1.1, 10.0 - 0.5 * 0.8))


def test_rows_give_the_same_numbers_alone_or_in_a_whole_bag(car):
    rng = np.random.default_rng(3)
    n = 500
    inputs = Inputs(joint_velocity=rng.normal(40, 20, (n, 4)),
                    steering=rng.normal(0, 0.2, (n, 4)), vx=rng.normal(8, 8, n),
                    vy=rng.normal(0, 1, n), yaw_rate=rng.normal(0, 0.5, n),
                    specific_force=rng.normal((0, 0, G), 3, (n, 3)))
    whole = estimate(car, inputs)
    for i in range(0, n, 37):
        row = estimate(car, Inputs(*(getattr(inputs, f)[i:i + 1] for f in (
            'joint_velocity', 'steering', 'vx', 'vy', 'yaw_rate', 'specific_force'))))
        for field in ('slip_ratio', 'slip_angle', 'normal_load', 'speed', 'camber'):
            assert np.array_equal(getattr(row, field)[0], getattr(whole, field)[i]), field


# Alignment ---------------------------------------------------------------------------

def test_align_exact_interpolated_held_stale():
    stamps = np.array([100, 120, 140, 300]) * MS
    values = np.array([[0.0, 10.0], [2.0, 20.0], [4.0, 40.0], [6.0, 60.0]])
    query = np.array([120, 125, 135, 150, 200, 90, 300, 400, 240, 220]) * MS
    out, how = align(query, stamps, values, 80 * MS)
    # 150, 200: 140 is within 80 ms but 300 is not: held. 240: 140 is 100 ms back, too old
    # (a later sample alone is not enough). 220: both exactly 80 ms away: interpolated.
    assert how.tolist() == [EXACT, INTERPOLATED, INTERPOLATED, HELD, HELD, STALE, EXACT,
                            STALE, STALE, INTERPOLATED]
    np.testing.assert_allclose(out[[0, 1, 2, 9]], [[2.0, 20.0], [2.5, 25.0], [3.5, 35.0],
                                                   [5.0, 50.0]], rtol=1e-15)
    np.testing.assert_array_equal(out[[3, 4, 6]], [[4.0, 40.0], [4.0, 40.0], [6.0, 60.0]])
    assert np.isnan(out[[5, 7, 8]]).all()
    out, how = align(np.array([5]), np.array([], dtype=np.int64), np.zeros((0, 2)), 10)
    assert how.tolist() == [STALE] and out.shape == (1, 2)


def test_sorted_stream_keeps_the_first_of_repeated_stamps():
    stamps, values, repeats = sorted_stream(np.array([30, 10, 30, 20]),
                                            np.array([[3.0], [1.0], [9.0], [2.0]]))
    assert stamps.tolist() == [10, 20, 30] and values[:, 0].tolist() == [1.0, 2.0, 3.0]
    assert repeats == 1
    buffer = SampleBuffer(100, 1)
    assert buffer.add(30, (3.0,)) and not buffer.add(30, (9.0,))


def test_live_alignment_equals_the_offline_rule_whatever_the_arrival_order():
    rng = np.random.default_rng(5)
    imu_stamps = np.arange(0, 2000, 5) * MS  # 200 Hz
    odom_stamps = np.arange(3, 2000, 20) * MS  # 50 Hz, offset
    joint_stamps = np.arange(0, 1990, 10) * MS  # 100 Hz
    imu_values = rng.normal(size=(len(imu_stamps), 4))
    odom_values = rng.normal(size=(len(odom_stamps), 3))
    offline_imu, imu_how = align(joint_stamps, imu_stamps, imu_values, 100 * MS)
    offline_odom, odom_how = align(joint_stamps, odom_stamps, odom_values, 100 * MS)
    aligner = LiveAligner(SampleBuffer(100 * MS, 4), SampleBuffer(100 * MS, 3), max_wait_s=1.0)
    events = [(s, 'imu', i) for i, s in enumerate(imu_stamps)] + \
        [(s, 'odom', i) for i, s in enumerate(odom_stamps)] + \
        [(s, 'joint', i) for i, s in enumerate(joint_stamps)]
    # Each message arrives up to 15 ms late: in order on its topic (as DDS delivers one
    # publisher's messages), in any order across topics.
    arrival, last = {}, {}
    for stamp, kind, i in events:
        last[kind] = arrival[(kind, i)] = max(last.get(kind, 0),
                                              stamp + rng.integers(0, 15 * MS))
    events.sort(key=lambda e: arrival[(e[1], e[2])])
    released = []
    for stamp, kind, i in events:
        if kind == 'imu':
            aligner.imu.add(int(stamp), tuple(imu_values[i]))
        elif kind == 'odom':
            aligner.odom.add(int(stamp), tuple(odom_values[i]))
        else:
            aligner.push(int(stamp), 0.0, i)
        released += aligner.release(0.5)
    released += aligner.release(2.0)  # the last ones wait out max_wait
    assert [r.payload for r in released] == list(range(len(joint_stamps)))
    for r in released[:-2]:
        assert not r.waited_out
        assert np.array_equal(r.imu, offline_imu[r.payload], equal_nan=True) and \
            r.imu_outcome == imu_how[r.payload]
        assert np.array_equal(r.odom, offline_odom[r.payload], equal_nan=True) and \
            r.odom_outcome == odom_how[r.payload]
    assert {r.odom_outcome for r in released} >= {INTERPOLATED}
    assert {r.imu_outcome for r in released[:-2]} == {EXACT}


def test_live_alignment_waits_then_holds():
    aligner = LiveAligner(SampleBuffer(100 * MS, 1), SampleBuffer(100 * MS, 1), max_wait_s=0.05)
    aligner.imu.add(0, (1.0,))
    aligner.odom.add(0, (2.0,))
    aligner.push(10 * MS, 1.00, 'a')
    assert aligner.release(1.01) == [] and aligner.pending == 1
    assert aligner.next_deadline() == pytest.approx(1.05)
    (late,) = aligner.release(1.06)
    assert late.waited_out and late.imu_outcome == HELD and late.imu.tolist() == [1.0]
    aligner.push(20 * MS, 2.0, 'b')
    aligner.imu.add(20 * MS, (3.0,))
    assert aligner.release(2.0) == []  # odometry does not cover 20 ms yet
    aligner.odom.add(30 * MS, (5.0,))
    (ready,) = aligner.release(2.0)
    assert ready.imu_outcome == EXACT and ready.imu.tolist() == [3.0]
    assert ready.odom_outcome == INTERPOLATED and ready.odom.tolist() == [2.0 + 3.0 * 2 / 3]


@pytest.mark.parametrize('causal', [False, True])
def test_one_stamp_alignment_gives_the_bits_of_the_array_rule(causal):
    # SampleBuffer.at writes align's rule out for one stamp: every outcome, same bits.
    rng = np.random.default_rng(11)
    # Within the second a live buffer keeps (KEEP_NS).
    stamps = np.unique(rng.integers(0, 900, 200)) * MS + rng.integers(0, MS, 1)
    values = rng.normal(scale=1e3, size=(len(stamps), 5))
    buffer = SampleBuffer(7 * MS, 5, causal=causal)
    for stamp, row in zip(stamps, values):
        buffer.add(int(stamp), tuple(float(v) for v in row))
    query = np.concatenate([stamps[::7], rng.integers(-20, 920, 400) * MS + 123])
    expected, outcomes = align(query, stamps, values, 7 * MS, causal=causal)
    assert set(outcomes.tolist()) == ({EXACT, HELD, STALE} if causal else
                                      {EXACT, INTERPOLATED, HELD, STALE})
    for stamp, want, outcome in zip(query, expected, outcomes):
        got, how = buffer.at(int(stamp))
        assert how == outcome and np.array_equal(got, want, equal_nan=True), stamp


def test_causal_alignment_uses_no_later_sample_and_is_not_waited_for():
    stamps = np.array([100, 120, 140, 300]) * MS
    values = np.array([[0.0], [2.0], [4.0], [6.0]])
    query = np.array([120, 125, 150, 90, 240]) * MS
    out, how = align(query, stamps, values, 80 * MS, causal=True)
    # 125: between 120 and 140, but only 120 (at or before) counts: held, not interpolated.
    assert how.tolist() == [EXACT, HELD, HELD, STALE, STALE]
    assert out[:3, 0].tolist() == [2.0, 2.0, 4.0]
    aligner = LiveAligner(SampleBuffer(100 * MS, 1), SampleBuffer(100 * MS, 1, causal=True),
                          max_wait_s=0.05)
    aligner.odom.add(0, (2.0,))
    aligner.odom.add(20 * MS, (9.0,))  # after the stamp: a causal stream ignores it
    aligner.imu.add(10 * MS, (1.0,))
    aligner.push(10 * MS, 1.0, 'a')
    (ready,) = aligner.release(1.0)  # covered by the IMU alone, no wait for the odometry
    assert not ready.waited_out
    assert (ready.odom_outcome, ready.odom.tolist()) == (HELD, [2.0])
    aligner.odom.causal = False  # 'interpolate': the same samples interpolate
    aligner.push(15 * MS, 1.0, 'b')
    aligner.imu.add(15 * MS, (1.0,))
    (ready,) = aligner.release(1.0)
    assert (ready.odom_outcome, ready.odom.tolist()) == (INTERPOLATED, [2.0 + 7.0 * 0.75])


# Joints ---------------------------------------------------------------------------------

def test_joint_reader_finds_names_in_any_order_and_reports_missing_ones(car):
    reader = JointReader(car)
    names = ['rear_right_wheel_joint', 'front_left_steering_joint', 'front_left_wheel_joint',
             'front_right_wheel_joint', 'rear_left_wheel_joint', 'front_right_steering_joint']
    got = reader.read(names, [4.0, 0.0, 1.0, 2.0, 3.0, 0.0], [0.0, 0.1, 0.0, 0.0, 0.0, 0.2])
    assert got.velocity.tolist() == [1.0, 2.0, 3.0, 4.0]
    assert got.steering.tolist() == [0.1, 0.2, 0.0, 0.0]
    assert got.usable.all() and got.missing == ()
    partial = reader.read(names[:5], [4.0, 0.0, 1.0, 2.0, float('nan')], [0.0, 0.1])
    assert partial.usable.tolist() == [True, False, False, True]
    assert partial.missing == ('front_right_steering_joint (position)',
                               'rear_left_wheel_joint (velocity)')


# Parameters and the params file ---------------------------------------------------------

def test_defaults_are_the_demo_car_and_the_roll_share_follows_the_cg():
    config = build_config({})
    assert config['vehicle.front_roll_share'] == pytest.approx(1.2 / 2.7)
    assert build_config({'vehicle.cg_to_front_axle': 1.35})['vehicle.front_roll_share'] == \
        pytest.approx(0.5)
    assert config.steering_joints == ('front_left_steering_joint',
                                      'front_right_steering_joint', '', '')
    assert config.steered.tolist() == [True, True, False, False]
    assert not config.x.flags.writeable


@pytest.mark.parametrize('values, message', [
    ({'vehicle.cg_to_front_axle': 3.0}, 'vehicle.cg_to_front_axle: 3 m is behind'),
    ({'vehicle.mass': 0.0}, 'vehicle.mass: must be a finite number in (0, 100000]'),
    ({'vehicle.mass': 1e300}, 'vehicle.mass: must be a finite number in (0, 100000]'),
    ({'front_left.joint_sign': 0}, 'front_left.joint_sign: must be a finite number in one '
     'of 1, -1'),
    ({'vehicle.front_roll_share': 1.5}, 'vehicle.front_roll_share'),
    ({'wheels': ['a', 'b', 'c']}, 'wheels: need four names'),
    ({'rear_left.joint': 'front_left_wheel_joint'}, 'front_left_wheel_joint given to more'),
    ({'front_left.joint': ''}, 'front_left.joint: must name'),
    ({'vehicle.wheel_base': 2.0}, 'unknown parameter(s): vehicle.wheel_base'),
    ({'yaw_rate_source': 'gps'}, 'yaw_rate_source: must be one of imu, odom'),
    ({'min_speed': math.nan}, 'min_speed: must be a finite number'),
])
def test_bad_values_name_the_parameter(values, message):
    # (issue 11's rule: every number has a finite range, 1e300 included)
    with pytest.raises(ValueError) as error:
        build_config(values)
    assert message in str(error.value)


def test_params_file_sections_nested_keys_and_ros_typing(tmp_path):
    path = tmp_path / 'pair.yaml'
    path.write_text("""
/**:
  ros__parameters:
    use_sim_time: true
    min_speed: 2.0
tire_force_node:
  ros__parameters:
    model: dugoff
tire_slip_estimator:
  ros__parameters:
    vehicle:
      mass: 1200.0
      cg_to_front_axle: 1.0
    rear_left:
      joint_sign: -1
    something_else: 3
""")
    config, ignored = config_from_params_file(path)
    assert config.mass == 1200.0 and config.min_speed == 2.0
    assert config['vehicle.front_roll_share'] == pytest.approx(1.0 / 2.7)
    assert config.joint_sign.tolist() == [1, 1, -1, 1]
    assert ignored == ['something_else']
    path.write_text('tire_slip_estimator:\n  ros__parameters:\n    vehicle:\n      mass: 1200\n')
    with pytest.raises(ParamsFileError, match=r'vehicle\.mass: must be a floating-point '
                       r'value \(write 1200\.0\)'):
        config_from_params_file(path)
    path.write_text('/car1/tire_slip_estimator:\n  ros__parameters:\n    vehicle:\n'
                    '      cg_to_front_axle: 9.0\n')
    with pytest.raises(ParamsFileError, match=r'pair\.yaml: key ros__parameters\.vehicle\.'
                       'cg_to_front_axle: 9 m is behind'):
        config_from_params_file(path)


def test_the_room_imports_no_ros():
    code = ('import sys, tire_force_node.estimation.params_file, '
            'tire_force_node.estimation.alignment, tire_force_node.estimation.joints; '
            'print(sorted(m for m in sys.modules if m.split(".")[0] in '
            '("rclpy", "rosbags") or m.startswith(("tire_force_node.node", '
            '"tire_force_node.bag"))))')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            check=True)
    assert result.stdout.strip() == '[]'


def test_every_numeric_parameter_has_a_finite_range():
    from tire_force_node.estimation.parameters import GLOBAL_SPECS, NODE_ONLY_SPECS, wheel_specs
    for spec in (*GLOBAL_SPECS, *NODE_ONLY_SPECS, *wheel_specs('front_left', 0)):
        if spec.kind == 'float':
            assert math.isfinite(spec.minimum) and math.isfinite(spec.maximum), spec.name


# Levelling, IMU mounting, attitude filter, lateral-velocity observer (issue 20) -------

def _rows(force, rates, up=None, odom_up=(0.0, 0.0, 1.0), vx=15.0, vy=0.0, odom_rate=0.0):
    """Return (imu, odom) rows of N instants (IMU orientation provided where ``up`` is)."""
    force, rates = np.atleast_2d(force), np.atleast_2d(rates)
    count = len(force)
    provided = np.zeros((count, 1)) if up is None else np.ones((count, 1))
    up = np.tile([0.0, 0.0, 1.0], (count, 1)) if up is None else np.atleast_2d(up)
    imu = np.hstack([force, rates, up, provided])
    odom = np.column_stack([np.full(count, vx), np.full(count, vy), np.full(count, odom_rate),
                            np.tile(odom_up, (count, 1))])
    return imu, odom


def _motion(config, imu, odom, steering=None, period_ns=10 * MS):
    from tire_force_node.estimation.body_motion import BodyMotion
    stamps = 10 ** 9 + period_ns * np.arange(len(imu), dtype=np.int64)
    steering = np.zeros((len(imu), 4)) if steering is None else steering
    return BodyMotion(config).rows(stamps, imu, odom, steering)


def _euler(roll, pitch, yaw=0.0):
    from tire_force_node.estimation.mounting import rotation
    return rotation(roll, pitch, yaw)


def test_defaults_keep_the_flat_body_estimate_to_the_bit(car):
    # The default parameters (IMU at the CG, aligned, attitude auto, lateral velocity from
    # odometry) on rows without IMU orientation and a planar odometry pose (yaw 0.7 rad)
    # give exactly the estimate of the raw specific force and gyro z, as before issue 20.
    from tire_force_node.estimation.estimator import aligned_inputs
    from tire_force_node.estimation.body_motion import BodyMotion
    rng = np.random.default_rng(3)
    n = 50
    force = rng.normal([1.0, 3.0, G], 1.0, (n, 3))
    rates = rng.normal(0.0, 0.2, (n, 3))
    yaw = 0.7
    planar_up = (2 * (0.0 - math.cos(yaw / 2) * 0.0), 0.0, 1.0)
    imu, odom = _rows(force, rates, odom_up=planar_up, vx=12.0, vy=0.4)
    omega = rng.normal(40.0, 1.0, (n, 4))
    steering = rng.normal(0.0, 0.05, (n, 4))
    stamps = 10 ** 9 + 10 * MS * np.arange(n, dtype=np.int64)
    new = estimate(car, aligned_inputs(BodyMotion(car), stamps, omega, steering, imu, odom))
    old = estimate(car, Inputs(joint_velocity=omega, steering=steering, vx=odom[:, 0],
                               vy=odom[:, 1], yaw_rate=rates[:, 2], specific_force=force))
    for name in ('slip_ratio', 'slip_angle', 'normal_load', 'speed'):
        np.testing.assert_array_equal(getattr(new, name), getattr(old, name), err_msg=name)


def test_mounting_rotation_is_undone_exactly():
    config = build_config({'imu.roll': 0.1, 'imu.pitch': -0.2, 'imu.yaw': 0.3,
                           'attitude_source': 'none'})
    turn = _euler(0.1, -0.2, 0.3)   # sensor -> vehicle
    force = np.array([[1.0, 2.0, G], [-3.0, 0.5, 9.0]])
    rates = np.array([[0.01, -0.02, 0.3], [0.0, 0.1, -0.2]])
    imu, odom = _rows(force @ turn, rates @ turn)   # row @ R = R^T v: vehicle -> sensor
    out = _motion(config, imu, odom)
    np.testing.assert_allclose(out.specific_force, force, atol=1e-12)
    np.testing.assert_allclose(out.yaw_rate, rates[:, 2], atol=1e-12)


def test_lever_arm_is_removed_exactly_under_steady_angular_acceleration():
    # An IMU 0.8 m ahead, 0.3 m left, 0.35 m above the CG (the CG 0.2 m ahead of the
    # reference), the body rates rising linearly: after the w' filter settles the CG's
    # specific force comes back to 1e-9.
    config = build_config({'imu.x': 1.0, 'imu.y': 0.3, 'imu.z': 0.35,
                           'vehicle.reference_to_cg': 0.2, 'attitude_source': 'none'})
    arm = np.array([0.8, 0.3, 0.35])
    n, dt = 300, 0.01
    time = np.arange(n) * dt
    accel = np.array([0.5, -0.3, 0.8])
    rates = np.array([0.05, 0.02, -0.1]) + time[:, None] * accel
    cg = np.tile([2.0, -1.0, G], (n, 1))
    at_imu = cg + np.cross(accel, arm) + np.cross(rates, np.cross(rates, arm))
    imu, odom = _rows(at_imu, rates)
    out = _motion(config, imu, odom)
    np.testing.assert_allclose(out.specific_force[200:], cg[200:], atol=1e-9)
    assert np.abs(out.specific_force[:1] - cg[:1]).max() > 0.1  # w' starts at 0: not yet


def test_attitude_from_the_imu_orientation_levels_force_and_yaw_rate():
    # A body rolled 0.08 rad (left side up) and pitched -0.05 (nose up), turning at 0.4
    # rad/s about the vertical with 5 m/s^2 of lateral acceleration: the IMU (aligned, at
    # the CG) reads R^T (0, 5, g) and the body rates; levelling gives (0, 5, g) and 0.4.
    from tire_force_node.messages.vehicle import up_direction
    from types import SimpleNamespace
    roll, pitch = 0.08, -0.05
    tilt = _euler(roll, pitch)
    force = tilt.T @ np.array([0.0, 5.0, G])
    rates = np.array([-0.4 * math.sin(pitch), 0.4 * math.cos(pitch) * math.sin(roll),
                      0.4 * math.cos(pitch) * math.cos(roll)])
    # The orientation's quaternion (yaw 1.0 rad, which must not matter).
    from tire_force_node.simulation.sprung_body import quaternion
    q = quaternion(_euler(roll, pitch, 1.0))
    up = up_direction(SimpleNamespace(**dict(zip('xyzw', q))), 'orientation')
    imu, odom = _rows(force, rates, up=up)
    out = _motion(build_config({}), imu, odom)
    np.testing.assert_allclose(out.roll, roll, atol=1e-12)
    np.testing.assert_allclose(out.pitch, pitch, atol=1e-12)
    np.testing.assert_allclose(out.specific_force[0], [0.0, 5.0, G], atol=1e-12)
    np.testing.assert_allclose(out.yaw_rate, 0.4, atol=1e-12)
    assert rates[2] < 0.4 * 0.996  # the raw gyro reads low by cos(roll) cos(pitch)
    # Without the orientation, auto takes the odometry pose's (here level): the raw values.
    level_out = _motion(build_config({}), *_rows(force, rates))
    np.testing.assert_allclose(level_out.specific_force[0], force, atol=1e-12)


def test_loads_of_a_rolled_body_by_hand(car):
    # Left turn, f = (0, 5, g) levelled, body rolled 0.05 rad (left side up): the CG moves
    # right by h sin(roll) = 0.027489 m; the roll moment m (f_y h cos(roll) + g h sin(roll))
    # = 1600 (5 * 0.549313 + 9.81 * 0.027489) = 4825.97 N m, front share 1.2/2.7 over 1.6 m
    # = 1340.54 N, rear 1675.68 N.
    inputs = one(vx=15.0, force=(0.0, 5.0, G))
    rolled = Inputs(**{**inputs.__dict__, 'roll': np.array([0.05]), 'pitch': np.array([0.0])})
    loads = estimate(car, rolled).normal_load[0]
    moment = 1600 * (5.0 * 0.55 * math.cos(0.05) + G * 0.55 * math.sin(0.05))
    front, rear = moment * 1.2 / 2.7 / 1.6, moment * 1.5 / 2.7 / 1.6
    np.testing.assert_allclose(loads, [STATIC_FRONT - front, STATIC_FRONT + front,
                                       STATIC_REAR - rear, STATIC_REAR + rear], rtol=1e-12)
    assert (front, rear) == pytest.approx((1340.54, 1675.68), abs=0.01)
    # Pitched 0.03 rad nose down at rest: the CG 0.55 sin(0.03) forward: the front axle gains
    # m g h sin(0.03) / L = 525.7 N (h cos(0.03) times f_x = 0 adds nothing).
    pitched = Inputs(**{**one().__dict__, 'roll': np.array([0.0]), 'pitch': np.array([0.03])})
    loads = estimate(car, pitched).normal_load[0]
    gain = 1600 * G * 0.55 * math.sin(0.03) / 2.7
    np.testing.assert_allclose(loads[:2].sum() - 2 * STATIC_FRONT, gain, rtol=1e-9)
    assert loads.sum() == pytest.approx(1600 * G)


def _tilted_drive(n=3000, dt=0.01, bias=(0.0, 0.0, 0.0)):
    """Return (time, roll, pitch, body rates, specific force) of a rocking, turning body."""
    time = np.arange(n) * dt
    roll = 0.05 * np.sin(2 * np.pi * 0.3 * time)
    pitch = 0.03 * np.sin(2 * np.pi * 0.2 * time + 1.0)
    roll_rate = 0.05 * 2 * np.pi * 0.3 * np.cos(2 * np.pi * 0.3 * time)
    pitch_rate = 0.03 * 2 * np.pi * 0.2 * np.cos(2 * np.pi * 0.2 * time + 1.0)
    yaw_rate = 0.2 * np.ones(n)
    from tire_force_node.simulation.sprung_body import body_rates
    rates = np.array([body_rates(*args) for args in zip(roll, pitch, roll_rate, pitch_rate,
                                                        yaw_rate)]) + np.array(bias)
    force = np.array([_euler(r, p).T @ np.array([0.0, 0.2 * 15.0, G])
                      for r, p in zip(roll, pitch)])
    return time, roll, pitch, rates, force


def test_attitude_filter_follows_known_roll_and_pitch():
    # 15 m/s, turning at 0.2 rad/s (3 m/s^2), the body rocking +-0.05 rad in roll and
    # +-0.03 in pitch; no orientation: the filter's roll and pitch within 2 mrad after 5 s.
    time, roll, pitch, rates, force = _tilted_drive()
    config = build_config({'attitude_source': 'filter'})
    out = _motion(config, *_rows(force, rates, vx=15.0))
    settled = time >= 5.0
    assert np.abs(out.roll - roll)[settled].max() < 2e-3
    assert np.abs(out.pitch - pitch)[settled].max() < 2e-3
    np.testing.assert_allclose(out.specific_force[settled, 1], 3.0, atol=0.03)
    # A gyro bias of 0.01 rad/s on x and y keeps the angles bounded: about bias * T (0.01).
    _, _, _, biased, _ = _tilted_drive(bias=(0.01, 0.01, 0.0))
    out = _motion(config, *_rows(force, biased, vx=15.0))
    assert np.abs(out.roll - roll)[settled].max() < 0.015
    assert np.abs(out.pitch - pitch)[settled].max() < 0.015


OBSERVED = {'lateral_velocity_source': 'observer', 'vehicle.front_cornering_stiffness': 88700.0,
            'vehicle.rear_cornering_stiffness': 79150.0, 'observer.friction': 0.85}


def _bisect(function, low, high):
    for _ in range(200):
        middle = (low + high) / 2
        low, high = (middle, high) if function(low) * function(middle) > 0 else (low, middle)
    return (low + high) / 2


def test_observer_finds_the_lateral_velocity_of_a_steady_turn():
    # The observer's own axle model solved by hand for a steady turn at 20 m/s with r = 0.25
    # rad/s (a_y = 5 m/s^2): the wheel loads of the lateral transfer (rho = 1.2/2.7: 1222 N
    # at the front, 1528 N at the rear), each wheel -mu F_z tanh(C/2 alpha / (mu F_z)); the
    # rear slip angle balances F_r = m a / L a_y, v_y = b r + alpha_r v_x; the front one
    # F_f cos(delta) = m b / L a_y gives the steering. Starting at 0 it gets there.
    from tire_force_node.estimation.sideslip import LateralVelocityObserver
    config = build_config(OBSERVED)
    observer = LateralVelocityObserver(config.values)
    vx, r = 20.0, 0.25
    ay = r * vx
    front_shift = 1.2 / 2.7 * 1600 * ay * 0.55 / 1.6
    rear_shift = 1.5 / 2.7 * 1600 * ay * 0.55 / 1.6
    assert (front_shift, rear_shift) == pytest.approx((1222.22, 1527.78), abs=0.01)

    def axle(stiffness, static, shift, alpha):
        return sum(-0.85 * load * math.tanh(stiffness / 2 * alpha / (0.85 * load))
                   for load in (static - shift, static + shift))
    alpha_r = _bisect(lambda a: axle(79150.0, STATIC_REAR, rear_shift, a)
                      - 1600 * 1.2 / 2.7 * ay, -0.3, 0.0)
    vy = 1.5 * r + alpha_r * vx
    steer = 0.0
    for _ in range(20):
        target = 1600 * 1.5 / 2.7 * ay / math.cos(steer)
        alpha_f = _bisect(lambda a: axle(88700.0, STATIC_FRONT, front_shift, a) - target,
                          -0.3, 0.0)
        steer = (vy + 1.2 * r - alpha_f * vx) / vx   # alpha_f = (vy + a r - delta vx) / vx
    for _ in range(2000):
        found = observer.step(0.01, 0.0, ay, r, vx, steer)
    assert found == pytest.approx(vy, abs=1e-6)
    assert vy < 0  # the rear slides out: the CG moves to the right of its heading


def test_observer_stays_bounded_on_a_long_straight_with_a_biased_accelerometer():
    # 10 minutes straight at 25 m/s, a_y biased by 0.05 m/s^2 (a bank of 0.3 deg): pure
    # integration would reach 30 m/s; the observer stays within bias * T.
    from tire_force_node.estimation.sideslip import LateralVelocityObserver
    observer = LateralVelocityObserver(build_config(OBSERVED).values)
    values = [observer.step(0.01, 0.0, 0.05, 0.0, 25.0, 0.0) for _ in range(60000)]
    assert max(abs(v) for v in values) <= 0.05 * 0.3 + 1e-9
    assert abs(values[-1] - values[30000]) < 1e-9  # settled: no drift
    # Below observer.min_speed: rolling without slip, v_y = b r.
    assert observer.step(0.01, 0.0, 1.0, 0.2, 2.0, 0.1) == pytest.approx(1.5 * 0.2)


def test_observer_replaces_the_odometry_lateral_velocity_at_the_reference():
    # With reference_to_cg 1.0 the reference point's v_y is the CG's minus r * 1.0.
    config = build_config({**OBSERVED, 'vehicle.reference_to_cg': 1.0, 'imu.x': 1.0})
    imu, odom = _rows(np.tile([0.0, 0.0, G], (3, 1)), np.tile([0.0, 0.0, 0.1], (3, 1)),
                      vx=2.0, vy=5.0)
    out = _motion(config, imu, odom)
    np.testing.assert_allclose(out.vy, 1.5 * 0.1 - 0.1 * 1.0, atol=1e-12)


@pytest.mark.parametrize('values, needle', [
    ({'imu.x': 3.0}, 'imu.x: 3 m is outside the car'),
    ({'imu.y': -1.2}, 'imu.y: -1.2 m is outside the car'),
    ({'imu.z': -0.6}, 'imu.z: -0.6 m is outside the car (from -0.55'),
    ({'imu.pitch': 2.0}, 'imu.pitch: must be a finite number in [-1.5708, 1.5708]'),
    ({'lateral_velocity_source': 'observer'}, 'lateral_velocity_source: observer needs '
     'vehicle.front_cornering_stiffness and vehicle.rear_cornering_stiffness'),
    ({'lateral_velocity_source': 'observer', 'vehicle.front_cornering_stiffness': 1e5},
     'observer needs vehicle.rear_cornering_stiffness (N/rad'),
    ({'attitude_source': 'gyro'}, 'attitude_source: must be one of auto, odom, filter, none'),
    ({'wheels': ['imu', 'b', 'c', 'd']}, "wheels: 'imu' is reserved"),
])
def test_bad_mounting_and_observer_parameters_are_refused_in_one_line(values, needle):
    with pytest.raises(ValueError) as error:
        build_config(values)
    assert needle in str(error.value) and '\n' not in str(error.value)


@pytest.mark.parametrize('quaternion, provided, needle', [
    ((0.0, 0.0, 0.0, 0.5), True, 'orientation is not a unit quaternion (norm 0.5)'),
    ((0.0, 0.0, 0.0, 2.0), True, 'orientation is not a unit quaternion (norm 2)'),
    ((0.0, 0.0, 0.0, math.nan), True, 'orientation is not finite'),
])
def test_an_imu_orientation_that_is_no_unit_quaternion_is_refused(quaternion, provided, needle):
    from types import SimpleNamespace
    from tire_force_node.messages import conversion, vehicle

    def vec(x=0.0, y=0.0, z=0.0):
        return SimpleNamespace(x=x, y=y, z=z)
    msg = SimpleNamespace(header=SimpleNamespace(stamp=SimpleNamespace(sec=1, nanosec=0),
                                                 frame_id='imu'),
                          linear_acceleration=vec(z=G), angular_velocity=vec(),
                          orientation=SimpleNamespace(**dict(zip('xyzw', quaternion))),
                          orientation_covariance=[0.0 if provided else -1.0] + [0.0] * 8)
    with pytest.raises(conversion.InputError, match=needle.replace('(', r'\(').replace(
            ')', r'\)')):
        vehicle.imu_from_msg(msg)
    msg.orientation_covariance[0] = -1.0   # REP 145: not provided, so not read
    assert vehicle.imu_from_msg(msg)[1][6:] == (0.0, 0.0, 1.0, 0.0)
    # A driver that leaves the quaternion all zero (and the covariance 0): not provided.
    msg.orientation_covariance[0] = 0.0
    msg.orientation = SimpleNamespace(x=0.0, y=0.0, z=0.0, w=0.0)
    assert vehicle.imu_from_msg(msg)[1][6:] == (0.0, 0.0, 1.0, 0.0)
