"""
Promises of the lateral-velocity observer that a plausible slip would break (issue 25).

tire_force_node/estimation/sideslip.py: each step v_y += dt (a_y - r v_x) + k (v_model - v_y)
with k = dt w / (T + dt), w the axles' slope over their linear slope (1 in the linear
range, towards 0 at the limit of adhesion, where the kinematics carry on alone); below
``observer.min_speed`` of |v_x| (forward or reversing) v_y = b r. Expected values are
computed here by hand from those equations.
"""

import math

import pytest
from tire_force_node.estimation import build_config
from tire_force_node.estimation.sideslip import LateralVelocityObserver

VALUES = build_config({'lateral_velocity_source': 'observer',
                       'vehicle.front_cornering_stiffness': 88700.0,
                       'vehicle.rear_cornering_stiffness': 79150.0,
                       'observer.friction': 0.85}).values
T = VALUES['observer.time_constant']
B = VALUES['vehicle.wheelbase'] - VALUES['vehicle.cg_to_front_axle']  # 1.5 m


def stepped(state, dt, ax, ay, r, vx, steer):
    """Return (observer after one step from v_y = ``state``, the model's (v_y, w) there)."""
    observer = LateralVelocityObserver(VALUES)
    observer.vy = state
    model = observer.model_velocity(ax, ay, r, vx, steer, state)
    observer.step(dt, ax, ay, r, vx, steer)
    return observer, model


def test_in_the_linear_range_the_model_pulls_with_the_full_gain():
    dt, vx, r, ay = 0.01, 20.0, 0.01, 0.2
    observer, (model, weight) = stepped(0.05, dt, 0.0, ay, r, vx, 0.005)
    assert weight == pytest.approx(1.0, abs=1e-3)
    assert observer.vy == pytest.approx(
        0.05 + dt * (ay - r * vx) + dt * weight / (T + dt) * (model - 0.05), rel=1e-12)


def test_at_the_limit_of_adhesion_the_kinematics_carry_on_alone():
    # a_y at 98 % of mu g with the axles' slip angles far out on the tanh: the model's
    # slope is a fraction of its linear one, and so is its pull on the step.
    dt, vx, r = 0.01, 20.0, 0.4
    ay = 0.98 * 0.85 * 9.81
    state = B * r + 0.12 * vx  # a rear slip angle of 0.12 rad
    observer, (model, weight) = stepped(state, dt, 0.0, ay, r, vx, 0.2)
    assert 0.0 <= weight < 0.3
    kinematic = state + dt * (ay - r * vx)
    assert observer.vy == pytest.approx(
        kinematic + dt * weight / (T + dt) * (model - state), rel=1e-12)
    # The full gain would have pulled it by this much more: the weight is what stops it.
    assert abs(dt / (T + dt) * (model - state)) > 3 * abs(observer.vy - kinematic)


@pytest.mark.parametrize('vx', [5.0, -5.0, 20.0, -20.0])
def test_above_min_speed_forward_or_reversing_the_observer_integrates(vx):
    dt, r, ay = 0.01, 0.05, 0.3
    observer, (model, weight) = stepped(0.2, dt, 0.0, ay, r, vx, 0.0)
    assert observer.vy == pytest.approx(
        0.2 + dt * (ay - r * vx) + dt * weight / (T + dt) * (model - 0.2), rel=1e-12)
    assert observer.vy != pytest.approx(B * r)


@pytest.mark.parametrize('vx', [2.9, -2.9, 0.0])
def test_below_min_speed_forward_or_reversing_the_rear_axle_rolls_straight(vx):
    observer, _ = stepped(0.7, 0.01, 0.0, 0.3, 0.2, vx if vx else 1e-9, 0.1)
    assert observer.vy == pytest.approx(B * 0.2, rel=1e-12)
    assert VALUES['observer.min_speed'] == 3.0 and math.isclose(B, 1.5)


@pytest.mark.parametrize('ax, ay', [(0.0, 4.0), (0.0, -4.0), (2.0, 3.0), (-6.0, -1.0)])
def test_the_observers_wheel_limits_are_mu_times_the_estimators_own_loads(ax, ay):
    # "the wheel's quasi-static load F_z (the static split and the transfer of a_x and a_y,
    # as in loads, on a level body)": the outer wheel of a turn (the right one in a left
    # turn, a_y > 0) carries more and saturates last.
    import numpy as np
    from tire_force_node.estimation.loads import normal_loads
    observer = LateralVelocityObserver(VALUES)
    loads, _ = normal_loads(VALUES, np.array([[ax, ay, 9.81]]))
    limits = observer._limits(ax, ay)
    assert limits == pytest.approx((0.85 * loads[0]).tolist(), rel=1e-12)
    if ay > 0:
        assert limits[1] > limits[0] and limits[3] > limits[2]
    else:
        assert limits[0] > limits[1] and limits[2] > limits[3]


def test_a_wheel_of_no_load_at_all_is_airborne():
    # "A wheel whose estimate is <= 0 is airborne": in free fall every raw load is 0 exactly.
    import numpy as np
    from tire_force_node.estimation.loads import normal_loads
    loads, airborne = normal_loads(VALUES, np.zeros((1, 3)))
    assert loads.tolist() == [[0.0] * 4] and airborne.tolist() == [[True] * 4]
    loads, airborne = normal_loads(VALUES, np.array([[0.0, 0.0, 9.81]]))
    assert not airborne.any() and loads.sum() == pytest.approx(VALUES['vehicle.mass'] * 9.81)


def test_a_repeated_stamp_leaves_the_lever_arms_angular_acceleration_as_it_is():
    # mounting.LeverArm: w' is the low-passed difference of successive rates over their
    # stamps' distance; a repeated stamp (dt 0) changes nothing, so the next difference is
    # from the sample before it. Time constant 0.04 s: gain dt / (0.04 + dt) = 0.2 at 10 ms.
    from tire_force_node.estimation.mounting import LeverArm
    lever = LeverArm((1.0, 0.0, 0.0))
    lever.step(0.0, (0.0, 0.0, 0.10), (0.0, 0.0, 9.81))
    lever.step(0.0, (0.0, 0.0, 0.50), (0.0, 0.0, 9.81))  # the same stamp again
    assert lever.acceleration == (0.0, 0.0, 0.0)
    force = lever.step(0.01, (0.0, 0.0, 0.12), (0.0, 0.0, 9.81))
    w_dot = 0.2 * (0.12 - 0.10) / 0.01
    assert lever.acceleration == pytest.approx((0.0, 0.0, w_dot), rel=1e-12)
    # f_cg = f_imu - w' x r - w x (w x r), r = (1, 0, 0): (w^2, -w', 0) off x and y.
    assert force == pytest.approx((0.12 ** 2, -w_dot, 9.81), rel=1e-12)
