"""tire_force_compare: metrics against values computed here, references, bad input."""

import json
import math

from bag_test_utils import (load, make_drive_bag, NS, slip, speed, T0, wheel_messages,
                            write_messages)
import numpy as np
import pytest
from tire_force_node.bag import topics
from tire_force_node.bag.decode import TopicData
from tire_force_node.bag.samples import pair_inputs
from tire_force_node.bag.store import MESSAGES, STRING_CLASS
from tire_force_node.common.param_file import write_params_file
from tire_force_node.comparison import compare
from tire_force_node.messages.conversion import build_wrench_stamped
from tire_force_node.messages.pairing import WheelInputs
from tire_force_node.models import make_model

# (kappa, alpha rad, Fz N, u m/s or None): small slips (linear), past the peak, cornering.
SAMPLES = [(0.0, 0.0, 4000.0, 20.0), (-0.005, 0.0, 4000.0, None), (-0.3, 0.0, 6000.0, 10.0),
           (0.0, 0.25, 3000.0, None), (-0.02, 0.01, 5000.0, 30.0)]
DT = NS // 100


def hand_bag(path, samples=SAMPLES, wheel='front_left', storage='sqlite3', extra=()):
    """Write ``samples`` (one per 10 ms) for ``wheel``; return the bag path."""
    rows = [(T0 + k * DT, kappa, alpha, fz, u) for k, (kappa, alpha, fz, u) in
            enumerate(samples)]
    return write_messages(path, storage, wheel_messages(wheel, rows) + list(extra))


def speeds(samples=SAMPLES, default=15.0):
    """
    Return the speed the node would use per sample: the last velocity sent, else 15.

    (The samples are 10 ms apart, far within velocity_timeout 0.5 s.)
    """
    out, last = [], default
    for *_, u in samples:
        last = u if u is not None else last
        out.append(last)
    return out


def forces(name, samples=SAMPLES, **params):
    """Return (Fx, Fy, Mz) lists of model ``name``, sample by sample (scalar calls)."""
    model = make_model(name, **params)
    result = [model.forces(k, a, fz, u) for (k, a, fz, _), u in zip(samples, speeds(samples))]
    return [[float(r[i]) for r in result] for i in range(3)]


def run(tmp_path, capsys, *args):
    """Run the tool in this process; return (exit code, stdout, stderr, metrics or None)."""
    out = tmp_path / 'report'
    code = compare.main([*map(str, args), '--out', str(out)])
    captured = capsys.readouterr()
    metrics = json.loads((out / 'metrics.json').read_text()) if code == 0 else None
    return code, captured.out, captured.err, metrics


def row(metrics, scope, model, name):
    """Return the metrics row of (scope, model, component)."""
    return next(r for r in metrics['rows'] if (r['scope'], r['model'], r['component'])
                == (scope, model, name))


def test_metrics_against_hand_computation(tmp_path, capsys):
    bag = hand_bag(tmp_path / 'bag')
    code, out, err, metrics = run(tmp_path, capsys, bag, '--models', 'dugoff')
    assert code == 0, err
    ref = forces('magic_formula')
    got = forces('dugoff')
    for index, name in enumerate(('fx', 'fy', 'mz')):
        errors = [g - r for g, r in zip(got[index], ref[index])]
        peak = max(range(len(errors)), key=lambda i: abs(ref[index][i]))
        for scope in ('front_left', 'all'):
            entry = row(metrics, scope, 'dugoff', name)
            assert entry['count'] == 5
            assert entry['rmse'] == pytest.approx(math.sqrt(sum(e * e for e in errors) / 5),
                                                  rel=1e-12)
            assert entry['max_error'] == pytest.approx(max(abs(e) for e in errors), rel=1e-12)
            assert entry['error_at_peak'] == pytest.approx(errors[peak], rel=1e-12, abs=1e-9)
            assert entry['reference_peak'] == pytest.approx(ref[index][peak], rel=1e-12)
    # Linear region, found here with a fine grid: Dugoff's |F| <= 50 % of its pure-slip
    # peak in both directions. Samples 0, 1 and 4 are small slips, 2 and 3 saturated.
    model = make_model('dugoff')
    linear = []
    for (kappa, alpha, fz, _), u, fx, fy in zip(SAMPLES, speeds(), got[0], got[1]):
        peak_x = np.max(np.abs(model.forces(np.linspace(-1, 1, 4001), 0.0, fz, u).fx))
        peak_y = np.max(np.abs(model.forces(0.0, np.linspace(-0.6, 0.6, 4001), fz, u).fy))
        linear.append(abs(fx) <= 0.5 * peak_x and abs(fy) <= 0.5 * peak_y)
    assert linear == [True, True, False, False, True]
    assert row(metrics, 'all', 'dugoff', 'fx')['linear_share'] == pytest.approx(3 / 5)
    assert 'report:' in out and (tmp_path / 'report' / 'report.md').exists()
    for name in ('metrics.csv', 'force_vs_slip.png', 'timeseries_bag.png',
                 'error_distribution.png'):
        assert (tmp_path / 'report' / name).stat().st_size > 0


def test_measured_reference_errors_by_hand(tmp_path, capsys):
    fx, fy, mz = forces('dugoff')
    offsets = [30.0, -40.0, 0.0, 10.0, -20.0]
    measured = [('/front_left/measured_force', topics.WRENCH_STAMPED, T0 + k * DT,
                 build_wrench_stamped(MESSAGES, T0 + k * DT, 'front_left', fx[k] + offsets[k],
                                      fy[k], SAMPLES[k][2], mz[k])) for k in range(5)]
    bag = hand_bag(tmp_path / 'bag', extra=measured)
    code, _, err, metrics = run(tmp_path, capsys, bag, '--reference', 'measured')
    assert code == 0, err
    entry = row(metrics, 'all', 'dugoff', 'fx')
    # Errors are -offsets: RMSE = sqrt((900 + 1600 + 0 + 100 + 400) / 5) = sqrt(600).
    assert entry['rmse'] == pytest.approx(math.sqrt(600.0), rel=1e-9)
    assert entry['max_error'] == pytest.approx(40.0, rel=1e-9)
    assert row(metrics, 'all', 'dugoff', 'fy')['rmse'] == pytest.approx(0.0, abs=1e-9)
    assert metrics['models'] == list(compare.MODEL_NAMES)  # every model against measured


def test_two_bags_give_one_combined_report(tmp_path, capsys):
    first = hand_bag(tmp_path / 'one', SAMPLES[:2])
    second = hand_bag(tmp_path / 'two', SAMPLES[2:], storage='mcap')
    results = []
    for bags in ([first], [second], [first, second]):
        code, _, err, metrics = run(tmp_path, capsys, *bags, '--models', 'dugoff')
        assert code == 0, err
        results.append(row(metrics, 'all', 'dugoff', 'fy'))
    one, two, both = results
    # The combined RMSE is the root of the count-weighted mean square: 2 and 3 samples.
    assert both['count'] == 5
    assert both['rmse'] == pytest.approx(math.sqrt(
        (2 * one['rmse'] ** 2 + 3 * two['rmse'] ** 2) / 5), rel=1e-12)
    assert both['max_error'] == max(one['max_error'], two['max_error'])


def test_fast_and_fallback_reports_are_identical(tmp_path, capsys):
    bag = make_drive_bag(tmp_path / 'drive', 'mcap', rate=20.0, duration=1.0)
    code, _, _, fast = run(tmp_path, capsys, bag, '--models', 'dugoff,modified_dugoff')
    code_slow, _, _, slow = run(tmp_path, capsys, bag, '--models', 'dugoff,modified_dugoff',
                                '--no-fast')
    assert code == code_slow == 0
    assert fast == slow


def test_variant_from_a_params_file(tmp_path, capsys):
    params = tmp_path / 'fitted.yaml'
    write_params_file(params, 'dugoff', {'mu0': 0.6})
    bag = hand_bag(tmp_path / 'bag')
    code, _, err, metrics = run(tmp_path, capsys, bag, '--models', 'dugoff',
                                '--variant', f'low_mu={params}', '--reference', 'low_mu')
    assert code == 0, err
    assert metrics['reference'] == 'low_mu' and metrics['models'] == ['dugoff']
    low, default = forces('dugoff', mu0=0.6), forces('dugoff')
    errors = [d - lo for d, lo in zip(default[1], low[1])]
    assert row(metrics, 'all', 'dugoff', 'fy')['rmse'] == pytest.approx(
        math.sqrt(sum(e * e for e in errors) / 5), rel=1e-12)


def test_recorded_outputs_without_a_model_record(tmp_path, capsys):
    fx, fy, mz = forces('modified_dugoff')
    outputs = [('/front_left/force', topics.WRENCH_STAMPED, T0 + k * DT,
                build_wrench_stamped(MESSAGES, T0 + k * DT, 'front_left', fx[k], fy[k],
                                     SAMPLES[k][2], mz[k])) for k in range(5)]
    bag = hand_bag(tmp_path / 'bag', extra=outputs)
    code, out, err, metrics = run(tmp_path, capsys, bag, '--reference', 'recorded')
    assert code == 0, err
    check, = metrics['recorded_checks']
    # Scalar calls here, one vectorized call there: equal up to float rounding.
    assert check['models'] == ['modified_dugoff'] and check['max_difference'] < 1e-9
    assert check['compared'] == 5 and check['unanswered'] == 0
    assert row(metrics, 'all', 'modified_dugoff', 'fx')['rmse'] < 1e-9
    assert 'front_left: 5 node outputs against modified_dugoff: largest difference' in out


def test_non_finite_messages_are_excluded_and_reported(tmp_path, capsys):
    extra = [('/front_left/slip', topics.VECTOR3_STAMPED, T0 + 7 * DT,
              slip(T0 + 7 * DT, math.nan, 0.0)),
             ('/front_left/load', topics.WRENCH_STAMPED, T0 + 8 * DT,
              load(T0 + 8 * DT, math.inf)),
             ('/front_left/velocity', topics.TWIST_STAMPED, T0 + 9 * DT,
              speed(T0 + 9 * DT, -math.inf))]
    bag = hand_bag(tmp_path / 'bag', extra=extra)
    code, _, err, metrics = run(tmp_path, capsys, bag, '--models', 'dugoff')
    assert code == 0
    lines = err.strip().splitlines()
    assert any(line.startswith(f'tire_force_compare: warning: {bag}: topic /front_left/slip: '
                               'excluded 1 of 6 messages (slip ratio') for line in lines)
    assert any('topic /front_left/load: excluded 1 of 6' in line for line in lines)
    assert any('topic /front_left/velocity: excluded 1 of 4' in line for line in lines)
    assert row(metrics, 'all', 'dugoff', 'fx')['count'] == 5
    assert any('excluded 1 of 6' in note for note in metrics['notes'])
    assert 'excluded 1 of 6' in (tmp_path / 'report' / 'report.md').read_text()


def _damaged(tmp_path, storage):
    bag = make_drive_bag(tmp_path / f'damaged_{storage}', storage, rate=100.0, duration=2.0)
    file = next(p for p in bag.iterdir() if p.suffix in ('.db3', '.mcap'))
    file.write_bytes(file.read_bytes()[:file.stat().st_size // 2])
    return bag


BAD_INPUTS = {
    'missing path': (lambda tmp: tmp / 'nope', [], ['nope: no such file or directory']),
    'not a bag': (lambda tmp: (tmp / 'x.txt', (tmp / 'x.txt').write_text('x'))[0], [],
                  ['x.txt: not a rosbag2 bag']),
    'truncated db3': (lambda tmp: _damaged(tmp, 'sqlite3'), [], ['truncated or corrupted']),
    'truncated mcap': (lambda tmp: _damaged(tmp, 'mcap'), [], ['truncated or corrupted']),
    'missing topics': (lambda tmp: hand_bag(tmp / 'b'), ['--wheels', 'front_left,rear_left'],
                       ['missing the expected topics: /rear_left/slip '
                        '(geometry_msgs/msg/Vector3Stamped), /rear_left/load '
                        '(geometry_msgs/msg/WrenchStamped)',
                        'the bag has: /front_left/load (geometry_msgs/msg/WrenchStamped)']),
    'no measured topic': (lambda tmp: hand_bag(tmp / 'b'), ['--reference', 'measured'],
                          ['/front_left/measured_force']),
    'wrong type': (lambda tmp: write_messages(tmp / 'b', 'sqlite3', [
        ('/front_left/slip', topics.WRENCH_STAMPED, T0, load(T0, 1.0)),
        ('/front_left/load', topics.WRENCH_STAMPED, T0, load(T0, 1.0))]), [],
        ['topic /front_left/slip: has message type geometry_msgs/msg/WrenchStamped, '
         'expected geometry_msgs/msg/Vector3Stamped']),
    'no fresh load': (lambda tmp: write_messages(tmp / 'b', 'sqlite3', [  # load 5 ms early
        ('/front_left/load', topics.WRENCH_STAMPED, T0, load(T0, 3000.0)),
        ('/front_left/slip', topics.VECTOR3_STAMPED, T0 + DT // 2, slip(T0 + DT // 2, 0.1,
                                                                        0.0))]),
        ['--load-timeout', '0.001'], ['b: no usable samples']),
    'unknown reference': (lambda tmp: hand_bag(tmp / 'b'), ['--reference', 'pacejka'],
                          ["--reference 'pacejka'"]),
    'bad variant file': (lambda tmp: hand_bag(tmp / 'b'), ['--variant', 'v=/no/such.yaml'],
                         ['/no/such.yaml']),
}


@pytest.mark.parametrize('case', list(BAD_INPUTS))
def test_bad_input_one_line_error_and_previous_report_kept(tmp_path, capsys, case):
    make, extra, needles = BAD_INPUTS[case]
    report = tmp_path / 'report'
    report.mkdir()
    (report / 'report.md').write_text('previous report')
    bag = make(tmp_path)
    code = compare.main([str(bag), *extra, '--out', str(report)])
    err = capsys.readouterr().err
    assert code == 1
    assert err.startswith('tire_force_compare: error: ') and err.count('\n') == 1, err
    for needle in needles:
        assert needle in err
    assert (report / 'report.md').read_text() == 'previous report'
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith('.')) == []


def test_unrelated_folder_is_never_replaced(tmp_path, capsys):
    (tmp_path / 'mine').mkdir()
    (tmp_path / 'mine' / 'thesis.tex').write_text('keep me')
    code = compare.main([str(hand_bag(tmp_path / 'b')), '--out', str(tmp_path / 'mine')])
    assert code == 1 and 'not a comparison report' in capsys.readouterr().err
    assert (tmp_path / 'mine' / 'thesis.tex').read_text() == 'keep me'


def _topic(stamps, **columns):
    return TopicData('t', np.array(stamps, dtype=np.int64),
                     {k: np.array(v, dtype=float) for k, v in columns.items()}, len(stamps))


def test_pairing_follows_the_nodes_rule():
    rng = np.random.default_rng(5)
    slip_stamps = np.sort(rng.integers(0, 3 * NS, 300))
    load_stamps = np.sort(rng.integers(0, 3 * NS, 40))
    velocity_stamps = np.sort(rng.integers(NS, 3 * NS, 20))
    slips = _topic(slip_stamps, slip_ratio=rng.normal(size=300), slip_angle=np.zeros(300),
                   camber=np.zeros(300))
    loads = _topic(load_stamps, normal_load=rng.uniform(1000, 5000, 40))
    velocities = _topic(velocity_stamps, speed=rng.uniform(5, 30, 20))
    samples = pair_inputs('w', slips, loads, velocities, load_timeout_s=0.1,
                          default_speed=15.0, velocity_timeout_s=0.1)
    # The node's own state machine, fed in stamp order (loads and speeds before slips): a
    # slip whose own load or speed is due is held until a newer one comes, then dropped if
    # that one was lost (unpaired), else paired.
    events = sorted([(s, 0, 'load', i) for i, s in enumerate(load_stamps)]
                    + [(s, 1, 'velocity', i) for i, s in enumerate(velocity_stamps)]
                    + [(s, 2, 'slip', i) for i, s in enumerate(slip_stamps)])
    state, expected, held, unpaired, previous = WheelInputs(), [], [], 0, 0
    timeouts = (NS // 10, NS // 10)

    def release(stamp, before):
        nonlocal unpaired
        if state.lost(stamp, before, *timeouts):
            unpaired += 1
            return
        fz = state.fresh_load(stamp, 0, NS // 10)
        if fz is not None:
            u = state.fresh_speed(stamp, 0, NS // 10)
            expected.append((stamp, fz, 15.0 if u is None else u))

    for stamp, _, kind, i in events:
        stamp = int(stamp)
        if kind == 'load':
            state.set_load(stamp, 0, loads.values['normal_load'][i])
        elif kind == 'velocity':
            state.set_speed(stamp, 0, velocities.values['speed'][i])
        else:
            held.append((stamp, previous))
            previous = stamp
        while held and not state.due(*held[0], *timeouts):
            release(*held.pop(0))
    for stamp, before in held:
        release(stamp, before)
    assert len(samples) == len(expected) and samples.stale + samples.unpaired == \
        300 - len(expected) and samples.stale > 0
    assert samples.unpaired == unpaired
    assert np.array_equal(samples.stamp, [e[0] for e in expected])
    assert np.array_equal(samples.normal_load, [e[1] for e in expected])
    assert np.array_equal(samples.speed, [e[2] for e in expected])
    # Both cases occur: velocity gaps longer than 0.1 s, and fresh velocities.
    assert 0 < np.count_nonzero(samples.speed == 15.0) < len(samples)


# Slips (with loads) at 0, 0.3, 0.5, 0.6 and 0.7 s; W/velocity only at 0 (20 m/s) and at
# 0.7 s (30 m/s): a 0.7 s gap.
GAP_ROWS = [(0, -0.1, 0.05, 4000.0, 20.0), (3, -0.2, 0.1, 5000.0, None),
            (5, -0.05, 0.02, 4000.0, None), (6, -0.3, 0.0, 6000.0, None),
            (7, -0.02, 0.01, 5000.0, 30.0)]
# The speed the node uses per slip: the last velocity when at most the timeout older,
# else its speed parameter 15 m/s. 0.5 s: the slip at 0.5 s is exactly 0.5 s after the
# velocity at 0 (fresh), the one at 0.6 s is not. 0.25 s: only the slips at 0 and 0.7 s.
GAP_SPEEDS = {0.5: [20.0, 20.0, 20.0, 15.0, 30.0], 0.25: [20.0, 15.0, 15.0, 15.0, 30.0]}


def gap_bag(path, record=None):
    """Write GAP_ROWS for front_left, with a model record ``record`` (dict) if given."""
    rows = [(T0 + tenths * NS // 10, kappa, alpha, fz, u)
            for tenths, kappa, alpha, fz, u in GAP_ROWS]
    extra = [] if record is None else [
        (topics.MODEL_RECORD_TOPIC, topics.STRING, T0, STRING_CLASS(data=json.dumps(
            {'from_stamp_ns': T0, 'model': 'dugoff', 'parameters': {}, **record})))]
    return write_messages(path, 'sqlite3', wheel_messages('front_left', rows) + extra)


def gap_rmse(speeds):
    """Return the RMSE of Dugoff's Fy against the Magic Formula's at ``speeds``, N."""
    errors = [float(make_model('dugoff').forces(kappa, alpha, fz, u).fy
                    - make_model('magic_formula').forces(kappa, alpha, fz, u).fy)
              for (_, kappa, alpha, fz, _), u in zip(GAP_ROWS, speeds)]
    return math.sqrt(sum(e * e for e in errors) / len(errors))


def test_a_velocity_gap_longer_than_velocity_timeout_gives_the_speed_parameter(tmp_path,
                                                                               capsys):
    assert abs(gap_rmse(GAP_SPEEDS[0.5]) - gap_rmse(GAP_SPEEDS[0.25])) > 1.0
    old_record = {'speed': 15.0, 'load_timeout': 0.1}  # made before velocity_timeout
    plain, old = gap_bag(tmp_path / 'plain'), gap_bag(tmp_path / 'old', old_record)
    new = gap_bag(tmp_path / 'new', {**old_record, 'velocity_timeout': 0.25})
    cases = [(plain, [], 0.5),  # the node's default 0.5 s
             (plain, ['--velocity-timeout', '0.25'], 0.25),
             (old, [], 0.5), (old, ['--velocity-timeout', '0.25'], 0.25), (new, [], 0.25)]
    for bag, options, timeout in cases:
        code, _, err, metrics = run(tmp_path, capsys, bag, '--models', 'dugoff', *options)
        assert code == 0 and err == '', err
        assert row(metrics, 'all', 'dugoff', 'fy')['rmse'] == pytest.approx(
            gap_rmse(GAP_SPEEDS[timeout]), rel=1e-12)
    # The bag's record wins over the option, with a note.
    code, _, err, metrics = run(tmp_path, capsys, new, '--models', 'dugoff',
                                '--velocity-timeout', '0.5')
    assert code == 0 and err.splitlines() == [
        f'tire_force_compare: warning: {new}: --velocity-timeout 0.5 s not used: '
        "the bag records the node's own velocity_timeout 0.25 s "
        '(/tire_force_replay/active_model)']
    assert row(metrics, 'all', 'dugoff', 'fy')['rmse'] == pytest.approx(
        gap_rmse(GAP_SPEEDS[0.25]), rel=1e-12)


def test_velocity_timeout_is_rounded_to_ns_as_the_node_rounds_it():
    # 0.2999999999 s is 299_999_999.9 ns, 300 ms once rounded: the slip 0.3 s after the
    # velocity keeps it (a float comparison would not); 0.2999999994 s rounds to 1 ns less.
    stamps = [T0, T0 + 3 * NS // 10]
    slips = _topic(stamps, slip_ratio=[0.0, 0.0], slip_angle=[0.0, 0.0], camber=[0.0, 0.0])
    loads = _topic(stamps, normal_load=[4000.0, 4000.0])
    velocities = _topic([T0], speed=[20.0])
    for timeout, expected in ((0.2999999999, [20.0, 20.0]), (0.2999999994, [20.0, 15.0])):
        samples = pair_inputs('w', slips, loads, velocities, 0.1, 15.0, timeout)
        assert samples.speed.tolist() == expected


def record_bag(path, speed_value, load_timeout=0.05):
    """Write slips without W/velocity and the replay's model record; return (path, samples)."""
    record = json.dumps({'from_stamp_ns': T0, 'model': 'dugoff', 'parameters': {},
                         'speed': speed_value, 'load_timeout': load_timeout})
    samples = [(-0.05, 0.02, 4000.0, None), (-0.2, 0.1, 5000.0, None)]
    extra = [(topics.MODEL_RECORD_TOPIC, topics.STRING, T0, STRING_CLASS(data=record))]
    return hand_bag(path, samples, extra=extra), samples


def test_a_replayed_bags_record_overrides_speed_and_load_timeout(tmp_path, capsys):
    bag, samples = record_bag(tmp_path / 'bag', 20.0)
    code, _, err, metrics = run(tmp_path, capsys, bag, '--models', 'dugoff', '--speed', '10',
                                '--load-timeout', '0.1')
    assert code == 0, err
    notes = [f'tire_force_compare: warning: {bag}: --speed 10 m/s not used: the bag records '
             "the node's own speed 20 m/s (/tire_force_replay/active_model)",
             f'tire_force_compare: warning: {bag}: --load-timeout 0.1 s not used: the bag '
             "records the node's own load_timeout 0.05 s (/tire_force_replay/active_model)"]
    assert err.splitlines() == notes
    assert [f'{bag}: ' + n.split(f'{bag}: ', 1)[1] for n in notes] == metrics['notes']
    # The errors are those at the recorded 20 m/s, which differ from those at 10 m/s.
    rmse = {}
    for u in (20.0, 10.0):
        errors = [float(make_model('dugoff').forces(k, a, fz, u).fy
                        - make_model('magic_formula').forces(k, a, fz, u).fy)
                  for k, a, fz, _ in samples]
        rmse[u] = math.sqrt(sum(e * e for e in errors) / len(errors))
    assert row(metrics, 'all', 'dugoff', 'fy')['rmse'] == pytest.approx(rmse[20.0], rel=1e-12)
    assert abs(rmse[20.0] - rmse[10.0]) > 1.0
    # The same values given, or none: nothing to say.
    for options in (['--speed', '20', '--load-timeout', '0.05'], []):
        code, _, err, metrics = run(tmp_path, capsys, bag, '--models', 'dugoff', *options)
        assert code == 0 and err == '' and metrics['notes'] == []


def test_a_bad_speed_in_the_model_record_is_a_one_line_error(tmp_path, capsys):
    bag, _ = record_bag(tmp_path / 'bag', math.nan)
    code, _, err, _ = run(tmp_path, capsys, bag, '--models', 'dugoff')
    assert code == 1 and err.count('\n') == 1
    assert err.startswith(f'tire_force_compare: error: {bag}: topic '
                          '/tire_force_replay/active_model: bad model record') \
        and 'speed nan is not a finite number >= 0' in err
