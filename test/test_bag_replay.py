"""tire_force_replay through a real tire_force_node over localhost DDS."""

import json
import math
import os
from pathlib import Path
import signal
import subprocess
import time

from bag_test_utils import make_drive_bag, NS, run_tool, slip, T0, wheel_messages, \
    write_messages
from node_test_utils import stop_process
import numpy as np
import pytest
from tire_force_node.bag import decode, topics
from tire_force_node.bag.store import BagReader, deserialize
from tire_force_node.common.share import executable
from tire_force_node.models import make_model
from tire_force_node.simulation import scenarios

pytestmark = pytest.mark.ros


def outputs_and_records(path, namespace=''):
    """Return ({wheel: force TopicData}, [record dicts]) of a replay's OUT bag."""
    with BagReader(path) as bag:
        wheels = topics.wheels_in(list(bag.topics), namespace)
        wanted = {topics.wheel_topic(namespace, w, 'force'): decode.KINDS['force']
                  for w in wheels}
        data = decode.read_topics(bag, wanted)
        records = [json.loads(deserialize(raw, topics.STRING).data)
                   for _, _, raw in bag.messages([topics.MODEL_RECORD_TOPIC])]
    return {w: data[topics.wheel_topic(namespace, w, 'force')] for w in wheels}, records


def test_replay_with_a_model_switch_matches_the_library(tmp_path):
    bag = make_drive_bag(tmp_path / 'drive', 'sqlite3', rate=50.0, duration=2.0,
                         measured='mf61', noise=20.0)
    out = tmp_path / 'replayed'
    done = run_tool('tire_force_replay', bag, out, '--switch', '1.0:dugoff',
                    '--storage', 'mcap')
    assert done.returncode == 0, done.stderr
    assert 'sent 400 load, 400 velocity, 400 slip; slips answered 400 of 400 expected' \
        in done.stdout and 'lost 0; 400 messages of other topics copied' in done.stdout
    outputs, records = outputs_and_records(out)
    assert [(r['model'], r['from_stamp_ns']) for r in records] == [
        ('magic_formula', T0), ('dugoff', T0 + NS)]
    assert records[1]['parameters'] == make_model('dugoff').parameters
    assert records[0]['speed'] == 15.0 and records[0]['load_timeout'] == 0.1
    assert records[0]['velocity_timeout'] == 0.5
    # The library, sample by sample: Magic Formula before bag time 1 s, Dugoff from it on.
    for series in scenarios.drive(topics.DEFAULT_WHEELS, 50.0, 2.0, seed=3):
        got = outputs[series.wheel]
        assert np.array_equal(got.stamp, series.stamp)
        for k, stamp in enumerate(series.stamp):
            model = make_model('magic_formula' if stamp < T0 + NS else 'dugoff')
            fx, fy, mz = model.forces(series.slip_ratio[k], series.slip_angle[k],
                                      series.normal_load[k], series.speed[k])
            assert got.values['fz'][k] == max(series.normal_load[k], 0.0), \
                _pairing_race(series, k, got.values['fz'][k])
            assert got.values['fx'][k] == pytest.approx(float(fx), rel=1e-12, abs=1e-9)
            assert got.values['fy'][k] == pytest.approx(float(fy), rel=1e-12, abs=1e-9)
            assert got.values['mz'][k] == pytest.approx(float(mz), rel=1e-12, abs=1e-9)
    with BagReader(out) as replayed, BagReader(bag) as original:  # copied as it was
        topic = '/rear_left/measured_force'
        assert list(replayed.messages([topic])) == list(original.messages([topic]))
    # The compare tool follows the switch and finds the node's outputs exact.
    report = tmp_path / 'report'
    done = run_tool('tire_force_compare', out, '--reference', 'measured', '--out', report)
    assert done.returncode == 0, done.stderr
    metrics = json.loads((report / 'metrics.json').read_text())
    assert len(metrics['recorded_checks']) == 4
    for check in metrics['recorded_checks']:
        assert check['models'] == ['magic_formula', 'dugoff']
        assert check['compared'] == 100 and check['max_difference'] < 1e-9


def _pairing_race(series, k, fz):
    """Say which load a slip was answered with when it was not its own (the Fz published)."""
    loads = {j: max(series.normal_load[j], 0.0) for j in (k - 1, k + 1)
             if 0 <= j < len(series.normal_load)}
    neighbour = [j for j, load in loads.items() if load == fz]
    text = (f'{series.wheel} slip {k} (stamp {series.stamp[k]}) answered with Fz {fz} N, '
            f'not its own {series.normal_load[k]} N')
    if neighbour:
        text += (f': the load of slip {neighbour[0]}, its neighbour. The node paired the slip '
                 'with a load of another stamp: the pairing race (issue 11), not a model error')
    return text


@pytest.fixture
def attached_node(tmp_path):
    """Run a one-wheel node (Dugoff, mu0 0.9, velocity_timeout 0.2 s) in /car; stop it after."""
    params = tmp_path / 'node.yaml'
    params.write_text('/**:\n  ros__parameters:\n    wheels: [front_left]\n'
                      '    velocity_timeout: 0.2\n'
                      '    model: dugoff\n    dugoff:\n      mu0: 0.9\n')
    process = subprocess.Popen([str(executable('tire_force_node')), '--ros-args', '-r',
                                '__ns:=/car', '--params-file', str(params)],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    yield process
    stop_process(process)


def test_attached_node_with_rejected_and_stale_slips(tmp_path, attached_node):
    # Ten slips 50 ms apart; loads at 0-4 and 8-9 only. Slip 3 is NaN (rejected); the
    # loads of slips 5, 6 and 7 were due (a 50 ms stream) and never came: lost, so those
    # slips get no answer, never the load of stamp 4 (and 7 is stale besides).
    # One W/velocity, 25 m/s at slip 0: slips 0-4 (up to 0.2 s later, inclusive) are
    # answered at 25 m/s, later ones at the node's speed 15 m/s (velocity_timeout 0.2 s).
    step = NS // 20
    loads = [k for k in range(10) if k not in (5, 6, 7)]
    messages = []
    for k in range(10):
        stamp = T0 + k * step
        rows = wheel_messages('front_left', [(stamp, -0.05 * k, 0.01 * k, 3000.0 + 100 * k,
                                              25.0 if k == 0 else None)], namespace='car')
        load_row, slip_row = rows[0], rows[-1]
        if k == 0:
            messages.append(rows[1])
        if k in loads:
            messages.append(load_row)
        if k == 3:
            slip_row = (slip_row[0], slip_row[1], stamp, slip(stamp, math.nan, 0.0))
        messages.append(slip_row)
    bag = write_messages(tmp_path / 'car', 'sqlite3', messages)
    out = tmp_path / 'replayed'
    done = run_tool('tire_force_replay', bag, out, '--attach', '--namespace', 'car',
                    '--switch', '0.2:modified_dugoff')
    assert done.returncode == 0, done.stderr
    assert 'slips answered 6 of 6 expected (4 not answerable: invalid, stale or unpaired), ' \
        'lost 0' in done.stdout
    outputs, records = outputs_and_records(out, '/car')
    assert [r['model'] for r in records] == ['dugoff', 'modified_dugoff']
    assert records[0]['parameters']['mu0'] == 0.9 and records[0]['velocity_timeout'] == 0.2
    answered = [k for k in range(10) if k not in (3, 5, 6, 7)]
    assert np.array_equal(outputs['front_left'].stamp, [T0 + k * step for k in answered])
    for row, k in enumerate(answered):
        fz = 3000.0 + 100 * k  # each its own stamp's load
        model = make_model('dugoff', mu0=0.9) if k < 4 else make_model('modified_dugoff')
        fx, fy, _ = model.forces(-0.05 * k, 0.01 * k, fz, 25.0 if k <= 4 else 15.0)
        assert outputs['front_left'].values['fx'][row] == pytest.approx(float(fx), rel=1e-12)
        assert outputs['front_left'].values['fy'][row] == pytest.approx(float(fy), rel=1e-12)
    report = tmp_path / 'report'
    done = run_tool('tire_force_compare', out, '--namespace', 'car', '--reference',
                    'recorded', '--out', report)
    assert done.returncode == 0, done.stderr
    check, = json.loads((report / 'metrics.json').read_text())['recorded_checks']
    assert check['max_difference'] < 1e-9 and check['compared'] == 6  # the node's answers
    assert 'excluded 1 of 10' in done.stderr and '1 slip messages without a fresh load' \
        in done.stderr

    # A bag without the node's wheel: the error lists what the bag has.
    other = write_messages(tmp_path / 'other', 'sqlite3', wheel_messages(
        'rear_left', [(T0, 0.0, 0.0, 3000.0, None)], namespace='car'))
    done = run_tool('tire_force_replay', other, tmp_path / 'never', '--attach',
                    '--namespace', 'car')
    assert done.returncode == 1
    assert ("missing the node's input topics: /car/front_left/slip "
            '(geometry_msgs/msg/Vector3Stamped), /car/front_left/load '
            '(geometry_msgs/msg/WrenchStamped)') in done.stderr \
        and '/car/rear_left/slip' in done.stderr
    assert not (tmp_path / 'never').exists()


@pytest.mark.parametrize('args, needle', [
    (['{tmp}/missing', '{tmp}/out'], 'missing: no such file or directory'),
    (['{bag}', '{bag}'], 'exists already; pass --overwrite'),
    (['{bag}', '{tmp}/out', '--params-file', '{tmp}/none.yaml'], 'no such parameter file'),
    (['{tmp}/empty', '{tmp}/out'], "missing the node's input topics"),
    (['{tmp}/truncated', '{tmp}/out'], 'truncated or corrupted'),
])
def test_bad_arguments_fail_before_starting(tmp_path, args, needle):
    bag = make_drive_bag(tmp_path / 'drive', rate=10.0, duration=0.5)
    damaged = make_drive_bag(tmp_path / 'truncated', 'mcap', rate=10.0, duration=0.5)
    file = damaged / 'truncated.mcap'
    file.write_bytes(file.read_bytes()[:file.stat().st_size // 2])
    write_messages(tmp_path / 'empty', 'sqlite3', [
        ('/other', topics.WRENCH_STAMPED, T0, wheel_messages('w', [(T0, 0, 0, 1, None)])[0][3])])
    done = run_tool('tire_force_replay', *[a.format(tmp=tmp_path, bag=bag) for a in args])
    assert done.returncode == 1
    assert done.stderr.startswith('tire_force_replay: error: ') and needle in done.stderr
    assert done.stderr.count('\n') == 1
    assert not (tmp_path / 'out').exists()


def test_a_switch_after_the_last_input_is_refused(tmp_path):
    # 5 samples at 10 Hz: the last stamp is 0.4 s after the first.
    bag = make_drive_bag(tmp_path / 'drive', rate=10.0, duration=0.5)
    done = run_tool('tire_force_replay', bag, tmp_path / 'out', '--switch', '0.4:dugoff',
                    '--switch', '0.45:mf61')
    assert done.returncode == 1
    assert done.stderr == ('tire_force_replay: error: --switch 0.45:mf61: T is after the '
                           'last input of the bag (0.400 s from the first stamp)\n')
    assert sorted(p.name for p in tmp_path.iterdir()) == ['drive']


def _children(pid):
    """Return the ids of the processes whose parent is ``pid``."""
    children = []
    for stat in Path('/proc').glob('[0-9]*/stat'):
        try:
            fields = stat.read_text().rsplit(')', 1)[1].split()
        except OSError:
            continue  # exited meanwhile
        if int(fields[1]) == pid:
            children.append(int(stat.parent.name))
    return children


def _running(pid):
    """Say whether process ``pid`` exists and is not a zombie."""
    try:
        return Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0] != 'Z'
    except OSError:
        return False


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_ctrl_c_or_sigterm_stops_the_node_and_writes_no_bag(tmp_path, sig):
    # 4 s of recorded time paced at --rate 1: the replay is surely still sending when the
    # signal comes, once its staging folder for OUT exists.
    bag = make_drive_bag(tmp_path / 'drive', rate=50.0, duration=4.0)
    out = tmp_path / 'out'
    replay = subprocess.Popen([str(executable('tire_force_replay')), str(bag), str(out),
                               '--rate', '1'], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True)
    node = None
    try:
        deadline = time.monotonic() + 60.0
        while not list(tmp_path.glob('.out.*.tmp')):
            assert replay.poll() is None and time.monotonic() < deadline, \
                replay.communicate()
            time.sleep(0.05)
        node, = _children(replay.pid)
        # To the replay alone, not its process group: the tool itself must stop the node.
        replay.send_signal(sig)
        stdout, stderr = replay.communicate(timeout=30)
    finally:
        if replay.poll() is None:
            replay.kill()
            replay.wait()
        if node is not None and _running(node):
            os.kill(node, signal.SIGKILL)  # the failure below says so; leave no node behind
    assert replay.returncode == 130
    assert stderr == 'tire_force_replay: interrupted\n' and stdout == ''
    assert not _running(node)
    assert sorted(p.name for p in tmp_path.iterdir()) == ['drive']
