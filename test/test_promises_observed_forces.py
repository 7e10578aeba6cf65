"""
Promises of the observed forces that a plausible slip would break (issue 25).

tire_force_node/estimation/observed_forces.py and docs/estimation.md: total Fx
``m f_x + 1/2 rho CdA v |v|``; axles ``(b m f_y + I_z r')/L``, ``(a m f_y - I_z r')/L``;
a wheel's ``(T - I_w w')/R - f Fz`` with T = ``W.effort_sign`` effort, where it rolls at
>= 1 m/s forward or reversing; their standard deviations in quadrature (axle
``sqrt((b s_L)^2 + s_M^2)/L``, ``s_L = sqrt((m s_a/sqrt n)^2 + (m f_y e_m)^2)``,
``s_M = sqrt((I_z s_r g_s)^2 + (I_z r' e_I)^2)``; total Fx ``sqrt((m s_a/sqrt n)^2 +
(m f_x e_m)^2)``; wheel ``sqrt((s_T/sqrt n)^2 + (I_w s_w g_s)^2 + (I_w w' e_Iw)^2)/R``).
The lines (levels and slopes) are given here, so every term is checked on its own
against a value computed by hand; the motion's inputs (W.joint_sign, the CG's v_y from
the reference point's, W.effort_sign) and the live window's restart on a repeated stamp
likewise.
"""

import math

import numpy as np
import pytest
from tire_force_node.estimation import build_config, Inputs
from tire_force_node.estimation.live_observer import LiveObserver
from tire_force_node.estimation.observed_forces import (forces_of, Line, Motion, motion_of,
                                                        ObserverSettings, wheel_values)

N = 11  # samples of the line
GAIN = 9.5  # the slope's noise gain of the window, 1/s
M, A, L, IZ = 1500.0, 1.2, 2.7, 2500.0
B = L - A  # 1.5 m: a != b, so the axles' formulas cannot be swapped unnoticed
RADIUS = np.array([0.3, 0.3, 0.31, 0.31])
IW = np.array([1.0, 1.0, 1.5, 1.5])
SETTINGS = ObserverSettings(
    mass=M, cg_to_front_axle=A, wheelbase=L, yaw_inertia=IZ, drag_area=0.7, air_density=1.2,
    rolling_resistance=0.012, radius=RADIUS, wheel_inertia=IW,
    torque_known=np.ones(4, bool), effort_sign=np.array([1.0, 1.0, 1.0, -1.0]), window=N,
    acceleration_noise=0.05, yaw_rate_noise=0.002, wheel_speed_noise=0.01, effort_noise=2.0,
    mass_error=0.03, yaw_inertia_error=0.1, wheel_inertia_error=0.05)
FX, FY, YAW_ACCELERATION = 2.0, 3.0, 0.4
SPEEDS = (20.0, -5.0)  # forward, reversing


def _line(level, slope):
    level, slope = np.asarray(level, float), np.asarray(slope, float)
    return Line(level, slope, np.full(len(level), GAIN), np.ones(len(level), bool))


def _body():
    """Two instants: f_x, f_y, speed, yaw rate (levels); r' the yaw rate's slope."""
    level = [[FX, FY, v, 0.1] for v in SPEEDS]
    slope = [[0.0, 0.0, 0.0, YAW_ACCELERATION]] * 2
    return _line(level, slope)


#: One instant of the wheels: w (rad/s), T (signed as the balance takes it), Fz, w'.
OMEGA = [60.0, 60.0, -40.0, 2.0]  # the third reversing at 12.4 m/s, the fourth at 0.62
TORQUE = [100.0, -200.0, 300.0, 50.0]
LOAD = [4000.0, 4000.0, 3500.0, 3500.0]
SPIN_RATE = [5.0, -5.0, 2.0, 0.0]


def _wheels(rows=2):
    return _line([OMEGA + TORQUE + LOAD] * rows, [SPIN_RATE + [0.0] * 8] * rows)


def test_total_fx_adds_the_drag_with_the_sign_of_the_speed_and_states_its_sigma():
    seen = forces_of(SETTINGS, _body(), None)
    drag = [0.5 * 1.2 * 0.7 * 20.0 * 20.0, -0.5 * 1.2 * 0.7 * 5.0 * 5.0]  # 168, -10.5 N
    np.testing.assert_allclose(seen.longitudinal, [M * FX + drag[0], M * FX + drag[1]],
                               rtol=1e-12)
    sigma = math.hypot(M * 0.05 / math.sqrt(N), M * FX * 0.03)  # 22.6 and 90 N
    np.testing.assert_allclose(seen.longitudinal_sigma, sigma, rtol=1e-12)


def test_axle_forces_and_their_sigmas_take_each_axles_own_lever_and_every_term():
    seen = forces_of(SETTINGS, _body(), None)
    lateral, moment = M * FY, IZ * YAW_ACCELERATION  # 4500 N, 1000 N m
    np.testing.assert_allclose(seen.lateral, lateral, rtol=1e-12)
    np.testing.assert_allclose(seen.yaw_moment, moment, rtol=1e-12)
    np.testing.assert_allclose(seen.front, (B * lateral + moment) / L, rtol=1e-12)
    np.testing.assert_allclose(seen.rear, (A * lateral - moment) / L, rtol=1e-12)
    sigma_lateral = math.hypot(M * 0.05 / math.sqrt(N), lateral * 0.03)  # 22.6, 135 N
    sigma_moment = math.hypot(IZ * 0.002 * GAIN, moment * 0.1)  # 47.5, 100 N m
    front = math.hypot(B * sigma_lateral, sigma_moment) / L
    rear = math.hypot(A * sigma_lateral, sigma_moment) / L
    np.testing.assert_allclose(seen.front_sigma, front, rtol=1e-12)
    np.testing.assert_allclose(seen.rear_sigma, rear, rtol=1e-12)
    assert abs(front - rear) > 5.0  # b != a: the two differ by more than rounding


def test_wheel_fx_forward_and_reversing_and_its_sigma_of_three_terms():
    seen = forces_of(SETTINGS, _body(), _wheels())
    fx, sigma = seen.wheel_fx[0], seen.wheel_fx_sigma[0]
    for w in range(3):  # rolling at 18, 18 and (reversing) 12.4 m/s
        expected = (TORQUE[w] - IW[w] * SPIN_RATE[w]) / RADIUS[w] - 0.012 * LOAD[w]
        assert fx[w] == pytest.approx(expected, rel=1e-12), w
        spread = math.sqrt((2.0 / math.sqrt(N)) ** 2 + (IW[w] * 0.01 * GAIN) ** 2
                           + (IW[w] * SPIN_RATE[w] * 0.05) ** 2) / RADIUS[w]
        assert sigma[w] == pytest.approx(spread, rel=1e-12), w
    # (100 - 5)/0.3 - 48 N: the rolling resistance takes from a driving wheel's force.
    assert fx[0] == pytest.approx(268.6666666667, abs=1e-6)
    # Below 1 m/s at the rim (2 rad/s on 0.31 m) no Fx, no sigma.
    assert math.isnan(fx[3]) and math.isnan(sigma[3])


def test_the_balance_takes_each_wheels_effort_sign_and_joint_sign():
    config = build_config({'rear_right.effort_sign': -1, 'front_right.joint_sign': -1,
                           'rear_left.inertia': 1.5, 'rear_left.effort_is_torque': True,
                           'rear_right.inertia': 1.5, 'rear_right.effort_is_torque': True})
    inputs = Inputs(joint_velocity=np.array([[50.0, -50.0, 50.0, 50.0]]),
                    steering=np.zeros((1, 4)), vx=np.array([15.0]), vy=np.array([0.0]),
                    yaw_rate=np.array([0.0]), specific_force=np.array([[0.0, 0.0, 9.81]]))
    motion = motion_of(config, np.array([0.0]), inputs, np.array([[0.0, 0.0, 80.0, 80.0]]),
                       np.full((1, 4), 3500.0))
    # W.joint_sign -1: the right front joint's -50 rad/s is rolling forward.
    np.testing.assert_array_equal(motion.wheel_speed, [[50.0, 50.0, 50.0, 50.0]])
    settings = LiveObserver(config).settings
    values = wheel_values(settings, motion)
    # W.effort_sign -1: the right rear's effort 80 is a braking torque of -80 N m.
    np.testing.assert_array_equal(values[0, 4:8], [0.0, 0.0, 80.0, -80.0])


def test_the_cgs_lateral_velocity_adds_the_yaw_rate_times_the_reference_to_cg():
    # docs/estimation.md: the reference point's v_y = v_y,CG - r reference_to_cg.
    config = build_config({'lateral_acceleration_source': 'odom',
                           'vehicle.reference_to_cg': 0.5})
    inputs = Inputs(joint_velocity=np.full((1, 4), 50.0), steering=np.zeros((1, 4)),
                    vx=np.array([15.0]), vy=np.array([0.3]), yaw_rate=np.array([0.2]),
                    specific_force=np.array([[0.0, 3.0, 9.81]]))
    motion = motion_of(config, np.array([0.0]), inputs, np.full((1, 4), np.nan),
                       np.full((1, 4), 3500.0))
    assert motion.lateral_velocity[0] == pytest.approx(0.3 + 0.2 * 0.5, rel=1e-12)


def test_a_repeated_stamp_restarts_the_live_window():
    """docs: no value after "a stamp that is not later than the one before" (equal too)."""
    config = build_config({'observed_force.window': 5})
    inputs = Inputs(joint_velocity=np.full((1, 4), 50.0), steering=np.zeros((1, 4)),
                    vx=np.array([15.0]), vy=np.array([0.0]), yaw_rate=np.array([0.1]),
                    specific_force=np.array([[0.5, 1.0, 9.81]]))
    observer = LiveObserver(config)

    def step(stamp):
        return observer.step(stamp, inputs, np.full(4, np.nan), np.full(4, 3500.0),
                             np.ones(4, bool))
    stamps = [10 ** 9 + i * 10 ** 7 for i in range(5)]
    got = [step(stamp) for stamp in stamps]
    assert got[-1] is not None and all(row is None for row in got[:-1])
    # The same stamp again (a duplicated message): the window starts afresh.
    assert step(stamps[-1]) is None
    again = [step(stamps[-1] + i * 10 ** 7) for i in range(1, 5)]
    assert all(row is None for row in again[:-1]) and again[-1] is not None
    assert again[-1].lateral[0] == pytest.approx(config['vehicle.mass'] * 1.0, rel=1e-12)


def test_motion_fields_reach_the_balance_unchanged():
    """Motion's specific force, yaw rate and speed are the body line's inputs, in order."""
    from tire_force_node.estimation.observed_forces import body_values
    motion = Motion(time=np.array([0.0]), specific_force=np.array([[1.0, 2.0, 9.81]]),
                    yaw_rate=np.array([0.3]), speed=np.array([12.0]),
                    wheel_speed=np.zeros((1, 4)), effort=np.zeros((1, 4)),
                    normal_load=np.zeros((1, 4)))
    np.testing.assert_array_equal(body_values(motion), [[1.0, 2.0, 12.0, 0.3]])


def test_the_live_wheel_fx_takes_each_wheels_own_estimated_load():
    """The node hands the estimate's loads: f Fz of each wheel's own load, steady spin."""
    config = build_config({'vehicle.rolling_resistance': 0.015, 'observed_force.window': 3,
                           **{f'{w}.{leaf}': value for w in ('front_left', 'front_right',
                                                             'rear_left', 'rear_right')
                              for leaf, value in (('inertia', 1.2),
                                                  ('effort_is_torque', True))}})
    inputs = Inputs(joint_velocity=np.full((1, 4), 50.0), steering=np.zeros((1, 4)),
                    vx=np.array([15.0]), vy=np.array([0.0]), yaw_rate=np.array([0.0]),
                    specific_force=np.array([[0.0, 0.0, 9.81]]))
    loads = np.array([4000.0, 3000.0, 3500.0, 2500.0])
    torque = np.array([90.0, 60.0, 120.0, 30.0])
    observer = LiveObserver(config)
    for i in range(3):
        row = observer.step(10 ** 9 + i * 10 ** 7, inputs, torque, loads[None], np.ones(4, bool))
    expected = torque / config.radius - 0.015 * loads  # w' = 0
    np.testing.assert_allclose(row.wheel_fx[0], expected, rtol=1e-12)
