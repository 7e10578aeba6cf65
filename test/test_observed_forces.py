"""
Forces observed from the car's motion (estimation.observed_forces), against the simulator.

The simulator integrates I_z r' = sum(x Fy - y Fx) + sum Mz and m f = sum F - drag, so
the single-track axle forces of a noise-free drive equal the balance of its true wheel
forces up to the differentiator's smoothing; each wheel's Fx follows from its torque.
"""

import math

import numpy as np
import pytest

from tire_force_node.estimation import build_config
from tire_force_node.estimation.observed_forces import local_line, Motion, observe, settings_from
from tire_force_node.node.pair_config import DEMO_CAR, DEMO_WHEEL
from tire_force_node.simulation import vehicle_sim

RATE = 100.0


def test_line_is_exact_on_a_parabola_and_states_its_noise_gain():
    t = np.arange(50) / RATE
    x = 3.0 + 2.0 * t - 5.0 * t ** 2
    centred = local_line(t, x, 11, causal=False)
    # The centred line's slope is the derivative at the centre (exact for a parabola).
    np.testing.assert_allclose(centred.slope[5:-5], (2.0 - 10.0 * t)[5:-5], atol=1e-9)
    assert not centred.valid[:5].any() and not centred.valid[-5:].any()
    causal = local_line(t, x, 11, causal=True)
    # The causal one is that of 5 samples before: a lag of (n - 1) / 2 periods.
    np.testing.assert_allclose(causal.slope[10:], (2.0 - 10.0 * t)[5:-5], atol=1e-9)
    assert not causal.valid[:10].any()
    # sigma of the slope per sigma of the input: sqrt(12 / (n (n^2 - 1))) / dt.
    assert centred.slope_gain[20] == pytest.approx(math.sqrt(12 / (11 * 120)) * RATE)
    with pytest.raises(ValueError, match='odd'):
        local_line(t, x, 10, causal=False)


@pytest.fixture(scope='module')
def drive():
    car = vehicle_sim.Car()
    # 100 Hz records of 1 ms steps: accelerate, brake in the left turn (10.5-13 s), slalom.
    return car, vehicle_sim.simulate(car, vehicle_sim.Manoeuvre(car), 1601, step=1e-3,
                                     record_every=10)


def _truth(car, drive):
    w = drive.wheels
    steer, fx, fy = w['steer'], w['fx'], w['fy']
    body_y = np.sin(steer) * fx + np.cos(steer) * fy
    body_x = np.cos(steer) * fx - np.sin(steer) * fy
    x, y = car.positions
    moment = (x * body_y - y * body_x).sum(axis=1) + w['mz'].sum(axis=1)
    a = car.cg_to_front_axle
    b = car.wheelbase - a
    lateral = body_y.sum(axis=1)
    return (b * lateral + moment) / car.wheelbase, (a * lateral - moment) / car.wheelbase, \
        body_x.sum(axis=1), fx


def _observed(car, drive):
    values = dict(DEMO_CAR, **{f'{wh}.{leaf}': v for wh in
                               ('front_left', 'front_right', 'rear_left', 'rear_right')
                               for leaf, v in DEMO_WHEEL.items()})
    config = build_config(values)
    motion = Motion(time=drive.time, specific_force=drive.body['specific_force'],
                    yaw_rate=drive.body['yaw_rate'], speed=drive.body['vx'],
                    wheel_speed=drive.wheels['omega'], effort=drive.wheels['torque'],
                    normal_load=drive.wheels['load'])
    return observe(settings_from(config.values, config.wheels, config.radius), motion, False)


def test_axle_forces_equal_the_true_balance_in_steady_and_transient_windows(drive):
    car, run = drive
    front, rear, total, _ = _truth(car, run)
    seen = _observed(car, run)
    t = run.time
    # Bounds: the 0.1 s window's smoothing of the true force (steady: cruise and the
    # accelerating turn-in, 2-10 s; transient: braking in the turn, 10-13 s, and the slalom),
    # and in the braking turn the pitching, rolling body: its CG moves by h sin(pitch) along
    # the car while the balance takes the moments about the static CG.
    for window, bound in (((2.0, 10.0), 30.0), ((10.0, 13.2), 500.0), ((13.2, 16.0), 150.0)):
        rows = (t >= window[0]) & (t < window[1])
        for name, observed, true in (('front', seen.front, front), ('rear', seen.rear, rear)):
            error = np.abs(observed[rows] - true[rows])
            assert np.nanmax(error) < bound, (name, window, np.nanmax(error))
            assert np.sqrt(np.nanmean(error ** 2)) < bound / 3, (name, window)
    # The two axles sum to m f_y; the total Fx adds the drag to m f_x.
    np.testing.assert_allclose(seen.front + seen.rear, seen.lateral, rtol=1e-12, atol=1e-9)
    steady = (t >= 2.0) & (t < 8.5)  # the drive torque stops at 9 s
    assert np.nanmax(np.abs(seen.longitudinal - total)[steady]) < 30.0


def test_wheel_fx_from_the_torque_matches_the_tyre(drive):
    car, run = drive
    _, _, _, fx = _truth(car, run)
    seen = _observed(car, run)
    steady = (run.time >= 4.0) & (run.time < 8.5)  # above 7 m/s
    error = np.abs(seen.wheel_fx - fx)[steady]
    # Rolling resistance taken at 20 m/s (its speed terms) and the window's smoothing.
    assert np.nanmax(error) < 40.0
    # Rear wheels drive with 700 N m: Fx near 2 kN is observed there, not 0.
    assert np.nanmax(seen.wheel_fx[steady, 2]) > 1500.0


def test_without_a_yaw_inertia_no_axle_force_and_uncertainties_are_stated(drive):
    car, run = drive
    seen = _observed(car, run)
    rows = np.isfinite(seen.front)
    # Stated noise: with 0.002 rad/s gyro noise and a 11-sample line, I_z sigma_r' / L
    # = 2700 * 0.002 * sqrt(12 / 1320) * 100 / 2.7 = 19 N at least, in quadrature with
    # the acceleration's b m 0.05 / sqrt(11) / L = 13 N.
    floor = math.hypot(2700 * 0.002 * math.sqrt(12 / 1320) * 100 / 2.7,
                       1.5 * 1600 * 0.05 / math.sqrt(11) / 2.7)
    assert np.nanmin(seen.front_sigma[rows]) == pytest.approx(floor, rel=1e-6)
    values = dict(DEMO_CAR, **{'vehicle.yaw_inertia': 0.0})
    config = build_config(values)
    motion = Motion(time=run.time, specific_force=run.body['specific_force'],
                    yaw_rate=run.body['yaw_rate'], speed=run.body['vx'],
                    wheel_speed=run.wheels['omega'], effort=run.wheels['torque'],
                    normal_load=run.wheels['load'])
    blind = observe(settings_from(config.values, config.wheels, config.radius), motion, False)
    assert np.isnan(blind.front).all() and np.isnan(blind.wheel_fx).all()
    assert np.isfinite(blind.longitudinal[10:-10]).all()


def _fit_data(car, run, seen):
    from tire_force_node.fitting.observed import ObservedFitData
    x, y = car.positions
    keep = np.isfinite(seen.front) & (run.time > 4.0)  # above 7 m/s
    w = run.wheels
    return ObservedFitData(
        source='simulated drive', slip_ratio=w['kappa'][keep], slip_angle=w['alpha'][keep],
        wheel_load=w['load'][keep], wheel_speed=w['speed'][keep], steering=w['steer'][keep],
        x=x, y=y, cg_to_front_axle=car.cg_to_front_axle, wheelbase=car.wheelbase,
        front=seen.front[keep], rear=seen.rear[keep], wheel_fx=seen.wheel_fx[keep])


def test_the_true_tyre_matches_its_observed_forces_and_a_fit_recovers_its_scaling(drive):
    from tire_force_node.fitting.observed import check_excitation
    from tire_force_node.fitting.problem import fit, resolve_bounds
    from tire_force_node.models import make_model
    car, run = drive
    data = _fit_data(car, run, _observed(car, run))
    check_excitation(data, car.mass)
    # The simulator's tyre is the car file with TRUE_TYRE_SCALING written into it: the same
    # tyre as the shipped file with those scaling parameters.
    true = make_model('mf61', **vehicle_sim.TRUE_TYRE_SCALING)
    np.testing.assert_allclose(true.forces(0.05, 0.05, 4000.0),
                               vehicle_sim.true_tyre().forces(0.05, 0.05, 4000.0), rtol=1e-12)
    fx, fy = data.predict(true)
    rms_true = np.sqrt(np.nanmean((fy - data.fy) ** 2))
    start = make_model('mf61')
    rms_start = np.sqrt(np.nanmean((data.predict(start)[1] - data.fy) ** 2))
    assert rms_true < 0.25 * rms_start, (rms_true, rms_start)
    free = ('LMUX', 'LMUY', 'LKX', 'LKY')
    result = fit(start, data, free, resolve_bounds(start, free, {}))
    fitted = {name: result.fitted.parameters[name] for name in free}
    for name, value in vehicle_sim.TRUE_TYRE_SCALING.items():
        assert fitted[name] == pytest.approx(value, rel=0.05), (name, fitted)
    assert np.all(np.isfinite(result.sigma))


def test_a_drive_without_cornering_is_refused_in_one_line(drive):
    from tire_force_node.fitting.data import FitDataError
    from tire_force_node.fitting.observed import check_excitation
    car, run = drive
    data = _fit_data(car, run, _observed(car, run))
    straight = type(data)(**{**data.__dict__, 'front': data.front * 0.01,
                             'rear': data.rear * 0.01})
    with pytest.raises(FitDataError, match='no lateral excitation'):
        check_excitation(straight, car.mass)


def test_lateral_acceleration_from_the_odometry_matches_the_imu(drive):
    # A log without a lateral accelerometer (lateral_acceleration_source odom): f_y is
    # r v_x (as the body motion gives it) plus v_y' here. On the simulator's flat road it
    # is the chassis' lateral acceleration, so the axle forces match the IMU's but for the
    # rolling sprung body's own lateral motion (0.09 m/s^2 RMS, 2.5 % of f_y).
    car, run = drive
    seen = _observed(car, run)
    body = run.body
    force = body['specific_force'].copy()
    force[:, 1] = body['yaw_rate'] * body['vx']
    config = build_config(dict(DEMO_CAR, lateral_acceleration_source='odom'))
    motion = Motion(time=run.time, specific_force=force, yaw_rate=body['yaw_rate'],
                    speed=body['vx'], wheel_speed=run.wheels['omega'],
                    effort=run.wheels['torque'], normal_load=run.wheels['load'],
                    lateral_velocity=body['vy'])
    odometry = observe(settings_from(config.values, config.wheels, config.radius), motion,
                       False)
    centripetal = observe(settings_from(config.values, config.wheels, config.radius),
                          Motion(**{**motion.__dict__, 'lateral_velocity': None}), False)
    rows = np.isfinite(seen.front) & (run.time > 2.0)

    def rms(values):
        return np.sqrt(np.mean(values[rows] ** 2))
    for imu, odom, alone in ((seen.front, odometry.front, centripetal.front),
                             (seen.rear, odometry.rear, centripetal.rear)):
        assert rms(imu - odom) < 0.05 * rms(imu)
        # Without v_y' (the centripetal part alone) the transients are off by much more.
        assert rms(imu - alone) > 2.0 * rms(imu - odom)


def test_lateral_acceleration_from_the_odometry_excludes_the_observer():
    with pytest.raises(ValueError, match='lateral_acceleration_source odom'):
        build_config(dict(DEMO_CAR, lateral_acceleration_source='odom',
                          lateral_velocity_source='observer',
                          **{'vehicle.front_cornering_stiffness': 1e5,
                             'vehicle.rear_cornering_stiffness': 1e5}))
