"""
tire_force_compare --reference observed: models ranked against the forces of the car's motion.

The simulated car's drive, estimated with the shipped car file, is compared against its
observed forces; the report's numbers are recomputed here from the bag's messages (read
with rosbags' own deserializer) and the balance written out by hand. The bad inputs of
issue 22 (no yaw inertia, torques without inertias, a drive without lateral excitation, a
bag estimated without yaw inertia) are checked for the compare and the fit alike: one
line, exit 1, nothing written.
"""

import json
import math
from pathlib import Path

import numpy as np
from observed_test_utils import car_file, estimated_drive
import pytest
from rosbags.rosbag2 import Reader
from tire_force_node.bag.store import TYPESTORE
from tire_force_node.car_logs import estimate
from tire_force_node.common.param_file import write_params_file
from tire_force_node.comparison import compare
from tire_force_node.fitting import cli
from tire_force_node.models import make_model
from tire_force_node.simulation import vehicle_sim

ROOT = Path(__file__).resolve().parents[1]
PARAMS = ROOT / 'config' / 'vehicle_pair.yaml'
WHEELS = ('front_left', 'front_right', 'rear_left', 'rear_right')
# The demo car (config/vehicle_pair.yaml): wheel centres from the CG, mass, yaw inertia.
X = np.array([1.2, 1.2, -1.5, -1.5])
Y = np.array([0.8, -0.8, 0.8, -0.8])
A, B, L = 1.2, 1.5, 2.7
MASS, YAW_INERTIA = 1600.0, 2700.0
SPLIT = 15.0


@pytest.fixture(scope='module')
def drive(tmp_path_factory):
    """Return (the simulated bag, its estimate) of the demo's 25 s drive."""
    return estimated_drive(tmp_path_factory.mktemp('observed_compare'))


def _stamp(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def _messages(bag):
    """Return {topic: {stamp: message}} of every message, by rosbags' own reader."""
    out = {}
    with Reader(bag) as reader:
        for connection, _, raw in reader.messages():
            msg = TYPESTORE.deserialize_cdr(raw, connection.msgtype)
            out.setdefault(connection.topic, {})[_stamp(msg)] = msg
    return out


def _by_hand(bag, models):
    """Return {label: {quantity: errors}} of ``models`` and the measured forces, from 15 s."""
    topics = _messages(bag)
    first = min(min(topics[f'/{w}/slip']) for w in WHEELS)
    stamps = sorted(s for s in topics['/front_axle/observed_force']
                    if s in topics['/rear_axle/observed_force']
                    and s >= first + SPLIT * 1e9)

    def column(topic, get):
        return np.array([get(topics[topic][s]) for s in stamps])

    def wheels(kind, get):
        return np.column_stack([column(f'/{w}/{kind}', get) for w in WHEELS])
    kappa, alpha = wheels('slip', lambda m: m.vector.x), wheels('slip', lambda m: m.vector.y)
    load, speed = wheels('load', lambda m: m.wrench.force.z), \
        wheels('velocity', lambda m: m.twist.linear.x)
    joints = [topics['/joint_states'][s] for s in stamps]
    steer = np.zeros((len(stamps), 4))
    for w in range(2):
        name = f'{WHEELS[w]}_steering_joint'
        steer[:, w] = [m.position[list(m.name).index(name)] for m in joints]
    front, rear = (column(f'/{a}_axle/observed_force', lambda m: m.wrench.force.y)
                   for a in ('front', 'rear'))
    total = [column('/vehicle/observed_force', get) for get in (
        lambda m: m.wrench.force.x, lambda m: m.wrench.force.y, lambda m: m.wrench.torque.z)]
    wheel_fx = np.column_stack([
        [topics[f'/{w}/observed_force'][s].wrench.force.x
         if s in topics.get(f'/{w}/observed_force', {}) else np.nan for s in stamps]
        for w in WHEELS])
    candidates = {}
    for label, model in models.items():
        forces = [np.empty((len(stamps), 4)) for _ in range(3)]
        for w in range(4):
            mounted = model.with_parameters(tyre_side='left' if Y[w] > 0 else 'right') \
                if 'tyre_side' in model.parameters else model
            result = mounted.forces(kappa[:, w], alpha[:, w], load[:, w], speed=speed[:, w])
            for whole, part in zip(forces, result):
                whole[:, w] = part
        candidates[label] = forces
    candidates['measured (W/measured_force)'] = [wheels('measured_force', get) for get in (
        lambda m: m.wrench.force.x, lambda m: m.wrench.force.y, lambda m: m.wrench.torque.z)]
    out = {}
    for label, (fx, fy, mz) in candidates.items():
        body_x = np.cos(steer) * fx - np.sin(steer) * fy
        body_y = np.sin(steer) * fx + np.cos(steer) * fy
        moment = (X * body_y - Y * body_x).sum(axis=1) + mz.sum(axis=1)
        lateral = body_y.sum(axis=1)
        out[label] = {
            'front': (B * lateral + moment) / L - front,
            'rear': (A * lateral - moment) / L - rear,
            'a_y': (lateral - total[1]) / MASS,
            'yaw_acceleration': (moment - total[2]) / YAW_INERTIA,
            # The drag the observation added to the total cancels in the error.
            'a_x': (body_x.sum(axis=1) - total[0]) / MASS,
            'wheel_fx': (fx - wheel_fx)[np.isfinite(wheel_fx)]}
    return out


def _true_tyre_file(path):
    write_params_file(path, 'mf61', make_model('mf61', **vehicle_sim.TRUE_TYRE_SCALING)
                      .parameters)
    return path


def test_the_report_holds_the_errors_computed_by_hand(drive, tmp_path, capsys):
    _, estimated = drive
    out = tmp_path / 'report'
    assert compare.main([str(estimated), '--reference', 'observed', '--params-file',
                         str(PARAMS), '--from', str(SPLIT), '--models', 'dugoff,mf61',
                         '--variant', f'true_tyre={_true_tyre_file(tmp_path / "t.yaml")}',
                         '--with-measured', '--out', str(out)]) == 0
    document = json.loads((out / 'metrics.json').read_text())
    rows = {(r['model'], r['quantity']): r for r in document['rows']}
    expected = _by_hand(estimated, {'dugoff': make_model('dugoff'), 'mf61': make_model('mf61'),
                                    'true_tyre': make_model(
                                        'mf61', **vehicle_sim.TRUE_TYRE_SCALING)})
    for label, quantities in expected.items():
        for quantity, error in quantities.items():
            row = rows[label, quantity]
            assert row['count'] == error.size > 900, (label, quantity)
            assert row['rmse'] == pytest.approx(math.sqrt(np.mean(error ** 2)), rel=1e-9)
            assert row['max_error'] == pytest.approx(np.max(np.abs(error)), rel=1e-9)
    # The true tyre is ranked first among the models, near the measured forces' own
    # distance from the observed ones (the observation's noise and the 50 N on each
    # measured force); the shipped mf61 misses the 20 % of cornering stiffness.
    ranked = [label for label in document['ranked'] if not label.startswith('measured')]
    assert ranked[0] == 'true_tyre'
    floor = rows['measured (W/measured_force)', 'front']['rmse']
    assert rows['true_tyre', 'front']['rmse'] < 1.3 * floor
    assert rows['mf61', 'front']['rmse'] > 3 * rows['true_tyre', 'front']['rmse']
    report = (out / 'report.md').read_text()
    assert 'Reference: **observed**' in report and '## Accelerations' in report
    assert 'stamped from 15 s' in report
    assert (out / 'axle_force_vs_slip.png').stat().st_size > 20000
    assert not out.with_name('report.partial').exists()


def test_many_bags_merge_into_the_totals_of_one(drive, tmp_path):
    _, estimated = drive
    one, two = tmp_path / 'one', tmp_path / 'two'
    argv = ['--reference', 'observed', '--params-file', str(PARAMS), '--models', 'dugoff']
    assert compare.main([str(estimated), *argv, '--out', str(one)]) == 0
    assert compare.main([str(estimated), str(estimated), *argv, '--workers', '2',
                         '--out', str(two)]) == 0
    single = {(r['model'], r['quantity']): r for r in
              json.loads((one / 'metrics.json').read_text())['rows']}
    double = json.loads((two / 'metrics.json').read_text())
    for row in double['rows']:
        alone = single[row['model'], row['quantity']]
        assert row['count'] == 2 * alone['count']
        assert row['rmse'] == pytest.approx(alone['rmse'], rel=1e-12)
    assert len(double['fleet']) == 2 * len(double['rows'])
    assert '## Fleet: per bag' in (two / 'report.md').read_text()


def test_the_simulated_log_has_the_effort_of_driven_and_braked_wheels(drive):
    vehicle, _ = drive
    joints = _messages(vehicle)['/joint_states']
    time = (np.array(sorted(joints)) - min(joints)) / 1e9

    def joint(field):
        return np.array([[getattr(joints[s], field)[
            list(joints[s].name).index(f'{w}_wheel_joint')] for w in WHEELS]
            for s in sorted(joints)])
    effort, spin = joint('effort'), joint('velocity')
    driving = (time > 2.0) & (time < 8.0)   # full throttle, rear-wheel drive
    braking = (time > 11.5) & (time < 12.5)  # braked in the turn, 65 % on the front
    assert np.all(effort[driving, 2:] > 100.0)
    assert np.all(np.abs(effort[driving, :2]) < 10.0)
    # Every braked wheel that turns has its brake torque (the inner rear locks: a stopped
    # wheel's brake holds it with what it takes, which the observation does not use).
    turning = braking[:, None] & (np.abs(spin) > 1.0)
    assert np.all(effort[turning] < -50.0)
    assert np.count_nonzero(turning[:, :2]) == 2 * np.count_nonzero(braking)
    # 65 % of the braking on the front: per wheel 0.325 against the rear right's 0.175.
    assert effort[braking, :2].mean() / effort[braking, 3].mean() == \
        pytest.approx(0.65 / 0.35, rel=0.02)


def _run(tool, bag, car, tmp_path, *extra):
    """Run the compare or the fit with --reference observed; return (code, its output)."""
    if tool == 'compare':
        out = tmp_path / 'report'
        return compare.main([str(bag), '--reference', 'observed', '--params-file', str(car),
                             '--out', str(out), *extra]), out
    out = tmp_path / 'fit.yaml'
    return cli.main(['--model', 'mf61', '--bag', str(bag), '--reference', 'observed',
                     '--params-file', str(car), '-o', str(out), '--report',
                     str(tmp_path / 'fit.md'), *extra]), out


BAD_CARS = [
    ({'vehicle.yaw_inertia': 0.0}, 'vehicle.yaw_inertia is 0'),
    ({'front_left.inertia': 0.0, 'front_left.effort_is_torque': True},
     'front_left.effort_is_torque: the effort is a torque but front_left.inertia is 0'),
]


@pytest.mark.parametrize('tool', ['compare', 'fit'])
@pytest.mark.parametrize('changes, message', BAD_CARS)
def test_a_bad_car_file_gives_one_line_and_writes_nothing(drive, tmp_path, capsys, tool,
                                                          changes, message):
    _, estimated = drive
    car = car_file(tmp_path, **changes)
    before = set(tmp_path.iterdir())
    code, _ = _run(tool, estimated, car, tmp_path)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1
    assert len(err) == 1 and err[0].startswith(f'tire_force_{tool}: error: ') and \
        message in err[0], err
    assert set(tmp_path.iterdir()) == before


@pytest.mark.parametrize('tool', ['compare', 'fit'])
def test_a_drive_without_lateral_excitation_is_refused_and_nothing_is_written(
        drive, tmp_path, capsys, tool):
    _, estimated = drive
    before = set(tmp_path.iterdir())
    # Straight ahead, accelerating from rest: the fit's default --min-speed would leave
    # nothing to check the excitation of.
    slow = ('--min-speed', '1') if tool == 'fit' else ()
    code, _ = _run(tool, estimated, PARAMS, tmp_path, '--until', '4', *slow)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1
    assert len(err) == 1 and 'no lateral excitation' in err[0] and \
        'observed lateral force RMS' in err[0], err
    # No report, no fit, and no resumable partial results of a refused input.
    assert set(tmp_path.iterdir()) == before


@pytest.mark.parametrize('tool', ['compare', 'fit'])
def test_a_bag_estimated_without_yaw_inertia_names_the_missing_topics(drive, tmp_path,
                                                                      capsys, tool):
    vehicle, _ = drive
    blind = car_file(tmp_path, **{'vehicle.yaw_inertia': 0.0})
    assert estimate.main([str(vehicle), str(tmp_path / 'est'), '--params-file',
                          str(blind)]) == 0
    capsys.readouterr()
    before = set(tmp_path.iterdir())
    code, _ = _run(tool, tmp_path / 'est', PARAMS, tmp_path)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1
    assert len(err) == 1 and '/front_axle/observed_force' in err[0] and \
        'vehicle.yaw_inertia > 0' in err[0], err
    assert set(tmp_path.iterdir()) == before


@pytest.mark.parametrize('argv, message', [
    (['--reference', 'observed'], '--reference observed needs --params-file CAR.yaml'),
    (['--params-file', 'car.yaml'], '--params-file is for --reference observed'),
    (['--reference', 'observed', '--params-file', 'car.yaml', '--wheels', 'front_left'],
     '--wheels does not apply'),
])
def test_compare_option_combinations_are_checked(tmp_path, capsys, argv, message):
    assert compare.main(['bag', '--out', str(tmp_path / 'r'), *argv]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
