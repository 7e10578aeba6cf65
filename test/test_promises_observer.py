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
