"""
Promises of the calibration's parts that a plausible slip would break unnoticed (issue 25).

The robust fit drops outliers (4 scaled MADs); standstill needs the odometry still too
(locked wheels sliding are not a standstill); a_x is the vx derivative only where the
IMU's x axis is not measured; straight driving needs both the curvature and the lateral
acceleration below their thresholds; the pose's body velocity is the pose derivative
turned by -yaw (docs of tire_force_node/calibration/segments.py, robust.py, drive.py).
Expected values are computed here by hand.
"""

from dataclasses import replace
import math

from calibration_test_utils import synthetic
import numpy as np
import pytest
from tire_force_node.calibration import segments
from tire_force_node.calibration.drive import body_velocity_of_pose
from tire_force_node.calibration.robust import robust_lstsq
from tire_force_node.estimation import build_config

CAR = build_config({})


def test_the_robust_fit_drops_the_outliers_and_is_exact_on_the_rest():
    x = np.linspace(0.0, 10.0, 101)
    y = 2.0 + 3.0 * x + 0.01 * np.sin(7.0 * x)  # a little spread: the MAD is not 0
    y[[5, 40, 77]] += [50.0, -80.0, 120.0]
    design = np.column_stack([np.ones(x.size), x])
    clean = np.delete(np.arange(x.size), [5, 40, 77])
    expected = np.linalg.lstsq(design[clean], y[clean], rcond=None)[0]
    assert robust_lstsq(design, y) == pytest.approx(expected, abs=1e-12)
    assert robust_lstsq(design, y) == pytest.approx([2.0, 3.0], abs=0.01)


def test_a_car_sliding_on_locked_wheels_is_no_standstill():
    drive = synthetic(seconds=10.0)
    still = segments.standstill(drive, CAR.radius)
    assert still[drive.time < 3.9].all() and not still[drive.time > 5.0].any()
    # Every wheel locked (0 rad/s) while the odometry says 2 m/s: sliding, not standing.
    sliding = replace(drive, joint_velocity=np.zeros_like(drive.joint_velocity))
    assert not segments.standstill(sliding, CAR.radius)[drive.time > 5.0].any()
    # And wheels turning at 0.1 m/s on a still odometry are not still either.
    creeping = replace(drive, joint_velocity=np.full_like(drive.joint_velocity, 0.1 / 0.3))
    assert not segments.standstill(creeping, CAR.radius).any()


def test_a_x_is_the_imus_where_measured_and_the_derivative_of_vx_where_not():
    drive = synthetic(seconds=10.0)
    # An IMU x reading 0.7 m/s^2 off the derivative of vx.
    accel = drive.accel.copy()
    accel[:, 0] += 0.7
    with_imu = replace(drive, accel=accel)
    assert segments.longitudinal_acceleration(with_imu) == pytest.approx(accel[:, 0])
    without = replace(with_imu, measured={**drive.measured, 'accel_x': False})
    expected = np.gradient(drive.twist[:, 0], drive.time)
    assert segments.longitudinal_acceleration(without) == pytest.approx(expected, abs=1e-12)
    assert expected[(drive.time > 4.1) & (drive.time < 9.9)] == pytest.approx(2.5)


@pytest.mark.parametrize('vx, yaw_rate, straight', [
    (20.0, 0.009, True),    # curvature 4.5e-4 1/m, a_y 0.18 m/s^2
    (20.0, 0.011, False),   # curvature 5.5e-4: above STRAIGHT_CURVATURE
    (30.0, 0.012, False),   # curvature 4e-4 but a_y 0.36 m/s^2: above STRAIGHT_LATERAL
    (30.0, -0.012, False),  # the same to the right
    (30.0, 0.0095, True),   # a_y 0.285
    (2.9, 0.0, False),      # below MOVING_SPEED
])
def test_straight_driving_needs_curvature_and_lateral_acceleration_both_small(vx, yaw_rate,
                                                                              straight):
    drive = synthetic(seconds=1.0)
    count = len(drive)
    found = segments.straight(drive, np.full(count, vx), np.full(count, yaw_rate))
    assert found.tolist() == [straight] * count


def test_the_pose_velocity_is_the_pose_derivative_in_the_body_frame():
    # A circle of radius 50 m at 10 m/s anticlockwise, heading along the path: in the body
    # frame (10, 0); the same path driven crabwise, heading 0.1 rad inside it: the velocity
    # comes from the left of the nose, (10 cos 0.1, -10 sin 0.1).
    time = np.linspace(0.0, 5.0, 5001)
    angle = 0.2 * time
    x, y = 50.0 * np.sin(angle), 50.0 * (1.0 - np.cos(angle))
    vx, vy = body_velocity_of_pose(time, x, y, angle)
    assert vx[1:-1] == pytest.approx(10.0, abs=1e-4) and vy[1:-1] == pytest.approx(0.0, abs=1e-4)
    vx, vy = body_velocity_of_pose(time, x, y, angle + 0.1)
    assert vx[1:-1] == pytest.approx(10.0 * math.cos(0.1), abs=1e-4)
    assert vy[1:-1] == pytest.approx(-10.0 * math.sin(0.1), abs=1e-4)


def test_a_joint_backwards_but_for_a_few_noisy_samples_is_still_found():
    # Backwards in 95 % of the moving samples (a sign error, the rest noise about 0): wrong,
    # with its fix; backwards in half of them (noise about 0 alone): no finding.
    from tire_force_node.calibration import conventions
    from tire_force_node.calibration.results import OK, WRONG
    drive = synthetic()
    moving = np.flatnonzero(drive.twist[:, 0] > segments.MOVING_SPEED)
    for share, state in ((0.95, WRONG), (0.5, OK)):
        velocity = drive.joint_velocity.copy()
        flipped = moving[:int(round(share * moving.size))]
        velocity[flipped, 2] *= -1.0
        (found,) = [f for f in conventions.wheels_backwards(
            replace(drive, joint_velocity=velocity), CAR)
            if f.check == 'rear_left joint direction']
        assert found.state == state, (share, found.evidence)
        assert found.evidence.startswith(f'{share:.0%} of {moving.size} samples moving')


def test_an_effort_that_does_not_follow_a_x_leaves_its_sign_with_the_reason():
    # The docstring: decided where |correlation| > 0.2. An effort of noise alone (|corr|
    # about 0.0x over 2000 samples) says nothing of its sign; one that follows a_x does.
    from tire_force_node.calibration import estimators
    drive = synthetic(seconds=60.0, swing=2.0)
    rng = np.random.default_rng(5)
    noise = rng.normal(0.0, 100.0, len(drive))
    accel = segments.longitudinal_acceleration(drive)
    effort = np.column_stack([noise, noise, -300.0 * accel + noise, noise + 0.0])
    values = {v.name: v for v in estimators.effort_sign(
        replace(drive, effort=effort, measured={**drive.measured, 'effort': True}), CAR, {})}
    for wheel in ('front_left', 'front_right', 'rear_right'):
        found = values[f'{wheel}.effort_sign']
        assert not found.determined and found.after == 1, wheel
        assert found.reason.startswith('the effort does not follow a_x (correlation'), wheel
    found = values['rear_left.effort_sign']
    assert found.determined and (found.before, found.after) == (1, -1)


def test_the_steering_offset_is_found_with_the_scale_found_in_the_turns():
    # The joints read half the road-wheel angle, 4 mrad short: road = 2 (position + 0.004).
    # The scale comes from the turns (2.0); the offset on the straights must use it: 2 *
    # 0.004 = 8 mrad (with the file's scale 1 it would read 4 mrad).
    from tire_force_node.calibration import estimators
    drive = synthetic(swing=4.0)
    values = {v.name: v for v in estimators.steering(
        replace(drive, steering=0.5 * drive.steering - 0.004), CAR)}
    for wheel in ('front_left', 'front_right'):
        scale, offset = values[f'{wheel}.steering_scale'], values[f'{wheel}.steering_offset']
        assert scale.determined and abs(scale.after - 2.0) <= max(scale.uncertainty, 2e-3)
        assert offset.determined and offset.after == pytest.approx(0.008, abs=2e-4), wheel
        assert offset.residual_after == pytest.approx(0.0, abs=2e-4)


def test_the_robust_median_is_a_median_of_the_finite_values():
    from tire_force_node.calibration.robust import median
    assert median(np.array([1.0, 2.0, 3.0, 100.0, np.nan, np.inf])) == 2.5
    assert median(np.array([-0.01, 0.0, 0.02, 5.0, -7.0])) == 0.0
    assert math.isnan(median(np.array([np.nan])))
