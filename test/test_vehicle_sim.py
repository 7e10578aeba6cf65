"""
The vehicle simulator's physics: rest, coasting, driving, a steady turn, locked wheels.

Checked against properties of the equations, not against tyre values (the mf61 model may
change its moment forms): Newton in the body frame, the sign convention of a left turn,
the quasi-static loads, symmetry, and the limits of the slip ratio.
"""

import math

import numpy as np
import pytest
from tire_force_node.models import make_model
from tire_force_node.simulation.vehicle_sim import (BASE_TIR_FILE, Car, Controls, GRAVITY,
                                                    Manoeuvre, scaled_tir_text, simulate,
                                                    SLIP_SPEED_FLOOR, true_tyre, TRUE_TYRE_SCALING)

CAR = Car()
NO_TORQUE = np.zeros(4)
REAR = np.array([0.0, 0.0, 1.0, 1.0])
#: 200 Hz records of a 1 ms integration, as the bag maker runs it.
EVERY = 5
DT = 0.005
#: The loads lag the specific force by one 1 ms step: their error from a jerk j is about
#: m j dt h / L per wheel, a few N in these drives.
LOAD_LAG_N = 10.0


def coasting(steer=0.0):
    """Return a driver that steers ``steer`` rad and applies no torque."""
    return lambda time, vx: Controls(steer, NO_TORQUE, NO_TORQUE)


def holding(speed, steer):
    """Return a driver holding ``speed`` m/s with the rear wheels, steering ``steer`` rad."""
    return lambda time, vx: Controls(steer, REAR * min(max(400.0 * (speed - vx), 0.0), 800.0),
                                     NO_TORQUE)


def finite(drive):
    return all(np.all(np.isfinite(v)) for v in (*drive.body.values(), *drive.wheels.values()))


def cg_acceleration(drive):
    """Return the CG's forward acceleration: O's (vx is O's) plus its swing with the pitch."""
    swing = np.gradient(np.gradient(CAR.cg_height * np.sin(drive.body['pitch']), DT), DT)
    return np.gradient(drive.body['vx'], DT) + swing


def expected_loads(drive):
    """
    Return the quasi-static loads of the recorded specific force and attitude, by hand.

    The body rolled by phi and pitched by theta moves the CG by h sin(theta) forward and
    h sin(phi) to the right: the moments m (a h + g h sin) the suspension carries in a
    steady state (in transients it carries the body's swing too).
    """
    ax, ay = drive.body['specific_force'][:, 0], drive.body['specific_force'][:, 1]
    roll, pitch_angle = drive.body['roll'], drive.body['pitch']
    m, h, length, track = CAR.mass, CAR.cg_height, CAR.wheelbase, CAR.track_front
    front_static = m * GRAVITY * 1.5 / 2.7 / 2
    rear_static = m * GRAVITY * 1.2 / 2.7 / 2
    pitch = m * (ax * h * np.cos(pitch_angle) - GRAVITY * h * np.sin(pitch_angle)) / length / 2
    moment = m * (ay * h * np.cos(roll) + GRAVITY * h * np.sin(roll))
    front_roll = CAR.front_roll_share * moment / track
    rear_roll = (1 - CAR.front_roll_share) * moment / track
    return np.column_stack([front_static - pitch - front_roll, front_static - pitch + front_roll,
                            rear_static + pitch - rear_roll, rear_static + pitch + rear_roll])


def test_static_loads_and_load_transfer_by_hand():
    static = CAR.static_loads()
    assert static == pytest.approx([4360.0, 4360.0, 3488.0, 3488.0])
    assert static.sum() == pytest.approx(CAR.mass * GRAVITY)
    # 2 m/s^2 of braking: 1600 * 2 * 0.55 / 2.7 / 2 = 325.9 N from each rear to each front.
    braking = CAR.loads(-2.0, 0.0)
    assert braking - static == pytest.approx([325.926, 325.926, -325.926, -325.926], abs=1e-3)
    # 3 m/s^2 to the left: 1600 * 3 * 0.55 / 1.6 = 1650 N, 4/9 of it on the front axle.
    left = CAR.loads(0.0, 3.0) - static
    assert left == pytest.approx([-1650 * 4 / 9, 1650 * 4 / 9, -1650 * 5 / 9, 1650 * 5 / 9])
    assert CAR.loads(0.0, 30.0)[[0, 2]].tolist() == [0.0, 0.0]  # airborne: 0, not negative


def test_ackermann_steering():
    left = CAR.steering(0.05)
    assert left[0] > 0.05 > left[1] > 0 and left[2:].tolist() == [0.0, 0.0]
    # Both front wheels turn about one point on the rear axle's line.
    radius_left = CAR.wheelbase / math.tan(left[0]) + CAR.track_front / 2
    radius_right = CAR.wheelbase / math.tan(left[1]) - CAR.track_front / 2
    assert radius_left == pytest.approx(radius_right)
    assert CAR.steering(-0.05) == pytest.approx(-left[[1, 0, 2, 3]])


def test_standstill_stays_at_rest_without_nan():
    drive = simulate(CAR, coasting(), 201)
    assert finite(drive)
    for name in ('vx', 'vy', 'yaw_rate', 'x', 'y'):
        assert np.max(np.abs(drive.body[name])) < 1e-3, name
    assert drive.wheels['load'] == pytest.approx(np.tile(CAR.static_loads(), (201, 1)), abs=1.0)
    assert np.all(drive.body['specific_force'][:, 2] == GRAVITY)  # REP 145: +g up at rest


def test_straight_coast_slows_down_by_drag_and_rolling_resistance():
    drive = simulate(CAR, coasting(), 401, initial_speed=20.0)
    vx = drive.body['vx']
    assert np.all(np.diff(vx) < 0) and vx[-1] > 19.0
    assert np.max(np.abs(drive.body['vy'])) < 1e-9
    assert np.max(np.abs(drive.body['yaw_rate'])) < 1e-9
    # Newton along x: the CG's specific force is its acceleration: O's (vx is O's, the
    # ground point below the static CG) plus the CG's swing forward with the pitch.
    accel = cg_acceleration(drive)
    assert accel[5:-5] == pytest.approx(drive.body['specific_force'][5:-5, 0], abs=2e-3)
    # Drag 0.5 rho CdA v^2 at least, plus some rolling resistance (under 2 % of the weight).
    drag = 0.5 * CAR.air_density * CAR.drag_area * vx ** 2
    inertia = CAR.mass + 4 * CAR.wheel_inertia / CAR.wheel_radius ** 2
    assert np.all(-accel[5:-5] > drag[5:-5] / inertia)
    assert np.all(-accel[5:-5] < (drag[5:-5] + 0.02 * CAR.mass * GRAVITY) / CAR.mass)
    # Braking by drag moves load onto the front; every wheel rolls nearly freely.
    assert np.all(drive.wheels['load'][20:, 0] > CAR.static_loads()[0])
    assert np.max(np.abs(drive.wheels['kappa'])) < 0.01


def test_accelerating_straight_by_the_rear_wheels():
    torque = 600.0
    drive = simulate(CAR, lambda time, vx: Controls(0.0, REAR * torque, NO_TORQUE), 401,
                     initial_speed=10.0)
    accel = cg_acceleration(drive)[100:-5]
    # 2 T / R pushes the car and spins up four wheels (J / R^2 each), less drag and rolling.
    drag = 0.5 * CAR.air_density * CAR.drag_area * drive.body['vx'][100:-5] ** 2
    inertia = CAR.mass + 4 * CAR.wheel_inertia / CAR.wheel_radius ** 2
    push = 2 * torque / CAR.wheel_radius
    assert np.all(accel < (push - drag) / inertia)
    assert np.all(accel > (push - drag - 0.02 * CAR.mass * GRAVITY) / inertia)
    kappa = drive.wheels['kappa'][100:]
    assert np.all(kappa[:, 2:] > 0.01) and np.max(np.abs(kappa[:, :2])) < 0.005
    # Load onto the rear, as the specific force says.
    assert np.all(drive.wheels['load'][100:, 2:] > CAR.static_loads()[2] + 200.0)
    # Once the body's pitch has settled (1.5 s): the quasi-static loads; before, it swings.
    assert drive.wheels['load'][300:] == pytest.approx(expected_loads(drive)[300:],
                                                       abs=LOAD_LAG_N)
    assert np.abs(drive.wheels['load'][20:100] - expected_loads(drive)[20:100]).max() > 50.0


@pytest.fixture(scope='module')
def left_turn():
    return simulate(CAR, holding(15.0, 0.03), 801, initial_speed=15.0)


def test_steady_left_turn_signs_and_loads(left_turn):
    steady = slice(600, None)
    body, wheels = left_turn.body, left_turn.wheels
    r, vx = body['yaw_rate'][steady], body['vx'][steady]
    ay = body['specific_force'][steady, 1]
    assert np.all(r > 0.05) and np.all(ay > 2.0)
    # Steady state: the lateral specific force is the centripetal v r.
    assert ay == pytest.approx(vx * r, rel=0.02)
    load = wheels['load'][steady]
    assert np.all(load[:, 1] > load[:, 0] + 500) and np.all(load[:, 3] > load[:, 2] + 500)
    assert load.sum(axis=1) == pytest.approx(CAR.mass * GRAVITY, rel=1e-9)
    assert load == pytest.approx(expected_loads(left_turn)[steady], abs=LOAD_LAG_N)
    # Inner (left) wheels roll slower; every tyre pushes left with a negative slip angle.
    omega = wheels['omega'][steady]
    assert np.all(omega[:, 0] < omega[:, 1]) and np.all(omega[:, 2] < omega[:, 3])
    assert np.all(wheels['alpha'][steady] < 0) and np.all(wheels['fy'][steady] > 0)
    assert np.sum(wheels['fy'][steady], axis=1) == pytest.approx(CAR.mass * ay, rel=0.05)


def test_a_right_turn_mirrors_the_left_turn(left_turn):
    right = simulate(CAR, holding(15.0, -0.03), 801, initial_speed=15.0)
    swap = [1, 0, 3, 2]
    for name, sign in (('vx', 1), ('vy', -1), ('yaw_rate', -1), ('y', -1)):
        assert right.body[name] == pytest.approx(sign * left_turn.body[name], abs=1e-6), name
    for name, sign in (('load', 1), ('kappa', 1), ('omega', 1), ('alpha', -1), ('fy', -1),
                       ('fx', 1), ('steer', -1)):
        assert right.wheels[name] == pytest.approx(sign * left_turn.wheels[name][:, swap],
                                                   abs=1e-6), name


def test_locked_wheels_slide_at_minus_one_never_below():
    brake = np.full(4, 3000.0)
    drive = simulate(CAR, lambda time, vx: Controls(0.0, NO_TORQUE, brake), 401,
                     initial_speed=20.0)
    assert finite(drive)
    kappa, omega = drive.wheels['kappa'], drive.wheels['omega']
    assert np.all(omega >= 0.0) and np.all(kappa >= -1.0)
    locked = omega[:, 0] == 0.0
    assert locked[40:].all()  # locked within 0.2 s
    assert np.all(kappa[locked][:, 0] == -1.0)
    # A sliding car decelerates by friction: between 0.5 g and 1.3 g on a dry road.
    decel = -np.gradient(drive.body['vx'], DT)[60:-5]
    assert np.all((decel > 0.5 * GRAVITY) & (decel < 1.3 * GRAVITY))


def test_slips_follow_the_definitions_in_the_wheel_frame(left_turn):
    body, wheels = left_turn.body, left_turn.wheels
    x, y = CAR.positions
    hub_x = body['vx'][:, None] - body['yaw_rate'][:, None] * y
    hub_y = body['vy'][:, None] + body['yaw_rate'][:, None] * x
    delta = wheels['steer']
    vx_w = np.cos(delta) * hub_x + np.sin(delta) * hub_y
    vy_w = -np.sin(delta) * hub_x + np.cos(delta) * hub_y
    assert np.all(np.abs(vx_w) > SLIP_SPEED_FLOOR)
    assert wheels['speed'] == pytest.approx(vx_w, abs=1e-12)
    assert wheels['kappa'] == pytest.approx(
        (wheels['omega'] * CAR.wheel_radius - vx_w) / np.abs(vx_w), abs=1e-12)
    assert wheels['alpha'] == pytest.approx(np.arctan2(vy_w, np.abs(vx_w)), abs=1e-12)


def test_the_same_inputs_give_the_same_drive():
    one = simulate(CAR, Manoeuvre(), 41, initial_speed=5.0)
    two = simulate(CAR, Manoeuvre(), 41, initial_speed=5.0)
    for name in one.body:
        assert np.array_equal(one.body[name], two.body[name])
    for name in one.wheels:
        assert np.array_equal(one.wheels[name], two.wheels[name])


def test_the_manoeuvre_accelerates_brakes_in_a_left_turn_and_slaloms():
    m = Manoeuvre()
    assert m(0.5, 0.0).drive.tolist() == [0, 0, 0, 0] and m(0.5, 0.0).steer == 0.0
    assert m(5.0, 10.0).drive[2] == m.drive_torque and m(5.0, 10.0).drive[0] == 0.0
    turn = m(12.0, 15.0)
    assert turn.steer == pytest.approx(m.turn_steer) and np.all(turn.brake > 0)
    assert turn.brake[0] / turn.brake.sum() == pytest.approx(m.brake_front_share / 2)
    steers = [m(t, 14.0).steer for t in np.arange(16.0, 20.0, 0.01)]
    assert max(steers) == pytest.approx(m.slalom_steer, rel=1e-3)
    assert min(steers) == pytest.approx(-m.slalom_steer, rel=1e-3)


def test_the_default_true_tyre_is_the_car_file_scaled():
    shipped = make_model('mf61', tir_file=BASE_TIR_FILE)
    tyre = true_tyre()
    for key, factor in TRUE_TYRE_SCALING.items():
        assert tyre.coefficients[key] == pytest.approx(shipped.coefficients[key] * factor), key
    assert tyre.coefficients['PDX1'] == shipped.coefficients['PDX1']
    # Less grip than the shipped tyre: its peak Fx at 4 kN is 15 % lower (LMUX 0.85).
    kappa = np.linspace(0.0, 0.5, 501)
    peak = np.max(tyre.forces(kappa, 0.0, 4000.0, 20.0).fx)
    assert peak == pytest.approx(0.85 * np.max(shipped.forces(kappa, 0.0, 4000.0, 20.0).fx),
                                 rel=2e-3)
    assert true_tyre(BASE_TIR_FILE).coefficients['LMUX'] == shipped.coefficients['LMUX']
    with pytest.raises(ValueError, match='NOPE: expected once'):
        scaled_tir_text('LMUX = 1\n', {'NOPE': 2.0})


def test_the_body_rolls_out_of_a_left_turn_by_its_stiffness(left_turn):
    # Steady state of I roll'' = m h (a_y cos(roll) + g sin(roll)) - K roll: roll > 0 (the
    # left side up, the body leaning out to the right), m h a_y / (K - m g h) at small roll.
    steady = slice(600, None)
    body = left_turn.body
    ay, roll = body['specific_force'][steady, 1], body['roll'][steady]
    m, h = CAR.mass, CAR.cg_height
    expected = m * h * ay / (CAR.suspension.roll_stiffness - m * GRAVITY * h)
    assert np.all(roll > 0.02) and roll == pytest.approx(expected, rel=0.01)
    assert np.abs(body['pitch'][steady]).max() < 2e-3
    # The gyro rolls with the body: its z (in the vehicle frame) reads psi' cos(roll) cos(pitch).
    mount = CAR.imu.rotation
    rates = body['imu_rates'][steady] @ mount.T
    r = body['yaw_rate'][steady]
    assert rates[:, 2] == pytest.approx(r * np.cos(roll) * np.cos(body['pitch'][steady]),
                                        rel=1e-4)
    assert np.all(rates[:, 2] < r * 0.9998)


def test_the_imu_reads_the_tilted_offset_and_turned_specific_force(left_turn):
    # In the steady turn (no angular acceleration, rates w): R_m f_imu = R^T (a, g) +
    # w x (w x p), and the orientation's up direction is R_m^T R^T z.
    from tire_force_node.simulation.sprung_body import body_rates
    from tire_force_node.estimation.mounting import rotation
    body = left_turn.body
    mount, arm = CAR.imu.rotation, CAR.imu.position
    for i in (650, 700, 799):
        tilt = rotation(body['roll'][i], body['pitch'][i], 0.0)
        w = body_rates(body['roll'][i], body['pitch'][i], 0.0, 0.0, body['yaw_rate'][i])
        expected = tilt.T @ body['specific_force'][i] + np.cross(w, np.cross(w, arm))
        assert mount @ body['imu_force'][i] == pytest.approx(expected, abs=2e-3)
        x, y, z, q = body['imu_orientation'][i]
        assert x * x + y * y + z * z + q * q == pytest.approx(1.0, abs=1e-12)
        up = np.array([2 * (x * z - q * y), 2 * (y * z + q * x), 1 - 2 * (x * x + y * y)])
        assert up == pytest.approx(mount.T @ tilt.T @ [0.0, 0.0, 1.0], abs=1e-9)


def test_the_demo_config_is_the_simulated_car():
    # config/vehicle_pair.yaml's IMU mounting and cornering stiffnesses are the simulator's.
    from tire_force_node.node.pair_config import DEMO_CAR
    for name in ('x', 'y', 'z', 'roll', 'pitch', 'yaw'):
        assert DEMO_CAR[f'imu.{name}'] == getattr(CAR.imu, name)
    tyre = true_tyre()
    for axle, load in (('front', CAR.static_loads()[0]), ('rear', CAR.static_loads()[2])):
        out = tyre.outputs(np.zeros(2), np.array([0.0, 1e-4]), np.full(2, load),
                           np.full(2, 15.0))
        per_axle = -2 * (out.fy[1] - out.fy[0]) / 1e-4
        stiffness = DEMO_CAR[f'vehicle.{axle}_cornering_stiffness']
        assert stiffness == pytest.approx(per_axle, rel=2e-3)


def test_the_rear_axle_may_run_another_tyre(tmp_path):
    # Each axle's forces are its own tyre's at the wheels' slips and loads, exactly; the
    # rear's differ from what the front tyre would give there.
    from tire_force_node.models.tir_model import resolve_tir_path
    text = resolve_tir_path(BASE_TIR_FILE).read_text()
    files = {}
    for name, scale in (('front', 0.8), ('rear', 1.15)):
        files[name] = tmp_path / f'{name}.tir'
        files[name].write_text(scaled_tir_text(text, {'LKY': scale}))
    car = Car(tir_file=str(files['front']), rear_tir_file=str(files['rear']))
    drive = simulate(car, Manoeuvre(car), 400, record_every=EVERY)
    w = drive.wheels
    speed = np.maximum(np.abs(w['speed']), SLIP_SPEED_FLOOR)
    for i, tyre in ((0, 'front'), (2, 'rear'), (3, 'rear')):
        side = -1.0 if i % 2 else 1.0  # right wheels mount the tyre mirrored
        model = make_model('mf61', tir_file=str(files[tyre]))
        fy = side * model.forces(w['kappa'][:, i], side * w['alpha'][:, i], w['load'][:, i],
                                 speed[:, i]).fy
        assert np.array_equal(fy, w['fy'][:, i]), tyre
    front = make_model('mf61', tir_file=str(files['front']))
    other = front.forces(w['kappa'][:, 2], w['alpha'][:, 2], w['load'][:, 2], speed[:, 2]).fy
    assert np.max(np.abs(other - w['fy'][:, 2])) > 20.0  # 39 N before the turn begins
