"""
The live (causal) observed forces: the offline equations stepped one instant at a time.

The live observer's value at an instant is the batch causal row there, which is the
offline centred row of the same samples (n - 1)/2 instants earlier; its lag against a
known ramp and sine is (n - 1)/2 sample periods, and its noise the stated slope gain.
"""

import math

import numpy as np
import pytest

from tire_force_node.estimation import build_config, Inputs
from tire_force_node.estimation.live_observer import LiveObserver, unobserved
from tire_force_node.estimation.observed_forces import observe_motion
from tire_force_node.messages.observed import observed_wrenches

RATE = 100.0
WINDOW = 11
LAG = (WINDOW - 1) / 2 / RATE  # 50 ms: the stated live lag
PARAMS = {'vehicle.yaw_inertia': 2700.0, 'observed_force.window': WINDOW,
          'rear_left.inertia': 1.2, 'rear_left.effort_is_torque': True,
          'rear_right.inertia': 1.2, 'rear_right.effort_is_torque': True}


def _signals(t, yaw_rate, lateral):
    """Return (inputs, effort, load, usable) of N instants, wheels rolling at 15 m/s."""
    count = len(t)
    wheel = np.tile(15.0 / 0.3, (count, 4)) + 5.0 * np.sin(2.0 * t)[:, None]
    effort = np.column_stack([np.full(count, np.nan)] * 2 + [100.0 * np.cos(3.0 * t)] * 2)
    inputs = Inputs(joint_velocity=wheel, steering=np.zeros((count, 4)), vx=np.full(count, 15.0),
                    vy=np.zeros(count), yaw_rate=yaw_rate,
                    specific_force=np.column_stack([0.5 * np.sin(t), lateral,
                                                    np.full(count, 9.81)]))
    return inputs, effort, np.full((count, 4), 3500.0), np.ones((count, 4), bool)


def _row(inputs, i):
    return Inputs(**{k: v[i:i + 1] for k, v in vars(inputs).items() if v is not None})


def _live(config, stamps, inputs, effort, load, usable):
    """Step a LiveObserver through every instant; return its rows (NaN before it is full)."""
    observer = LiveObserver(config)
    rows = []
    for i, stamp in enumerate(stamps):
        forces = observer.step(int(stamp), _row(inputs, i), effort[i], load[i:i + 1], usable[i])
        rows.append(None if forces is None else forces)
    return rows


@pytest.fixture(scope='module')
def run():
    config = build_config(PARAMS)
    stamps = 5 * 10 ** 9 + np.arange(400) * 10_000_000
    t = (stamps - stamps[0]) / 1e9
    inputs, effort, load, usable = _signals(t, 0.2 * np.sin(2.0 * math.pi * 0.5 * t),
                                            2.0 + 0.8 * t)
    live = _live(config, stamps, inputs, effort, load, usable)
    args = (config, t, inputs, effort, load)
    return config, t, live, observe_motion(*args, causal=False, usable=usable), \
        observe_motion(*args, causal=True, usable=usable)


FIELDS = ('front', 'rear', 'longitudinal', 'lateral', 'yaw_moment', 'front_sigma',
          'rear_sigma', 'longitudinal_sigma')


def test_the_live_step_is_the_batch_causal_row_and_the_offline_row_half_a_window_back(run):
    config, t, live, offline, causal = run
    half = (WINDOW - 1) // 2
    assert all(row is None for row in live[:WINDOW - 1])
    assert all(row is not None for row in live[WINDOW - 1:])
    for i in range(WINDOW - 1, len(t)):
        for name in FIELDS:
            value = getattr(live[i], name)[0]
            assert value == getattr(causal, name)[i], (name, i)
            assert value == getattr(offline, name)[i - half], (name, i)
        np.testing.assert_array_equal(live[i].wheel_fx[0], offline.wheel_fx[i - half])
    # Front wheels have no torque: their Fx is NaN (never published), the rear's observed.
    assert np.isnan(live[-1].wheel_fx[0, :2]).all() and np.isfinite(live[-1].wheel_fx[0, 2:]).all()


def test_the_causal_lag_against_a_ramp_and_a_sine_is_half_the_window(run):
    config, t, live, offline, _ = run
    mass = config['vehicle.mass']
    rows = range(WINDOW - 1, len(t))
    # Ramp f_y = 2 + 0.8 t: the live m f_y is the ramp's value LAG earlier, to rounding.
    lateral = np.array([live[i].lateral[0] for i in rows]) / mass
    lag = (2.0 + 0.8 * t[WINDOW - 1:] - lateral) / 0.8
    np.testing.assert_allclose(lag, LAG, atol=1e-9)
    # Sine r = 0.2 sin(pi t): the live I_z r' lags the true I_z r' by LAG (fitted delay).
    moment = np.array([live[i].yaw_moment[0] for i in rows])
    true = 2700.0 * 0.2 * math.pi * np.cos(math.pi * t)
    delays = np.arange(0.0, 0.1, 0.001)
    errors = [np.max(np.abs(moment - np.interp(t[WINDOW - 1:] - d, t, true))) for d in delays]
    assert delays[int(np.argmin(errors))] == pytest.approx(LAG, abs=0.0015)
    # Against the same instant the lag costs up to LAG * max|M'|: 2700 * 0.2 pi^2 * 0.05 N m.
    bound = 2700.0 * 0.2 * math.pi ** 2 * LAG
    worst = np.max(np.abs(moment - true[WINDOW - 1:]))
    assert 0.9 * bound < worst <= bound * 1.01
    # The centred (offline) line has none: its error is the sine's curvature only (tiny).
    centred = offline.yaw_moment[5:-5]
    assert np.max(np.abs(centred - true[5:-5])) < 0.02 * bound


def test_the_live_slope_noise_is_the_stated_gain():
    """White noise sigma on r gives I_z r' a spread I_z sigma sqrt(12/(n(n^2-1)))/dt."""
    config = build_config(PARAMS)
    count = 4000
    stamps = np.arange(count) * 10_000_000 + 10 ** 9
    t = (stamps - stamps[0]) / 1e9
    sigma = 0.002
    noise = np.random.default_rng(7).normal(0.0, sigma, count)
    inputs, effort, load, usable = _signals(t, noise, np.zeros(count))
    live = _live(config, stamps, inputs, effort, load, usable)
    moment = np.array([row.yaw_moment[0] for row in live[WINDOW - 1:]])
    stated = 2700.0 * sigma * math.sqrt(12.0 / (WINDOW * (WINDOW ** 2 - 1))) * RATE
    assert np.std(moment) == pytest.approx(stated, rel=0.08)
    assert live[-1].front_sigma[0] > stated / config['vehicle.wheelbase'] * 0.5


def test_a_stamp_not_after_the_last_restarts_the_window_and_missing_parameters_are_named(run):
    config = build_config(PARAMS)
    stamps = 10 ** 9 + np.arange(30) * 10_000_000
    t = (stamps - stamps[0]) / 1e9
    inputs, effort, load, usable = _signals(t, 0.1 * t, np.ones(30))
    observer = LiveObserver(config)
    got = [observer.step(int(s), _row(inputs, i), effort[i], load[i:i + 1], usable[i])
           for i, s in enumerate(stamps[:20])]
    assert got[-1] is not None
    # Time jumped back (a looped bag): no value until a new window is full.
    again = [observer.step(int(s), _row(inputs, i), effort[i], load[i:i + 1], usable[i])
             for i, s in enumerate(stamps[:WINDOW])]
    assert all(row is None for row in again[:-1]) and again[-1] is not None
    # A missing wheel joint (NaN speed) in the window: no Fx of that wheel, the others kept.
    usable_row = np.array([True, True, False, True])
    for i in range(WINDOW):
        row = observer.step(int(stamps[i]) + 10 ** 10, _row(inputs, i), effort[i],
                            load[i:i + 1], usable_row if i == 5 else usable[i])
    assert math.isnan(row.wheel_fx[0, 2]) and math.isfinite(row.wheel_fx[0, 3])
    assert unobserved(observer.settings, config.wheels) == (
        'no W/observed_force of front_left, front_right: W.effort_is_torque is false '
        '(needs W.inertia)')
    bare = LiveObserver(build_config({}))
    assert unobserved(bare.settings, config.wheels).startswith(
        'no front_axle/rear_axle observed_force: vehicle.yaw_inertia is 0 (unknown); ')


def test_the_shared_wrench_layout_publishes_no_nan():
    nan = math.nan
    wheels = ('front_left', 'front_right', 'rear_left', 'rear_right')
    got = observed_wrenches('base_link', wheels, 100.0, 2000.0, nan, nan, 900.0,
                            (nan, 10.0, nan, -20.0))
    # No yaw inertia: the vehicle's torque.z is 0, no front axle (NaN), the rear's kept.
    assert got == [('vehicle', 'base_link', (100.0, 2000.0, 0.0, 0.0)),
                   ('rear_axle', 'base_link', (0.0, 900.0, 0.0, 0.0)),
                   ('front_right', 'front_right', (10.0, 0.0, 0.0, 0.0)),
                   ('rear_right', 'rear_right', (-20.0, 0.0, 0.0, 0.0))]
    assert observed_wrenches('base_link', wheels, nan, 1.0, 5.0, nan, nan, (nan,) * 4) == []
