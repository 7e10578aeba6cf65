"""tire_force_estimate: a bag of standard topics in, the node's per-wheel inputs added."""

import subprocess

from bag_test_utils import write_messages
import numpy as np
import pytest
from rosbags.rosbag2 import Reader, Writer
from tire_force_node.bag import decode
from tire_force_node.bag.store import BagReader, deserialize, TYPESTORE
from tire_force_node.common.share import executable
from tire_force_node.estimation import build_config
import vehicle_bag_utils as drive

ROOT = drive.__file__.rsplit('/test/', 1)[0]
PARAMS = f'{ROOT}/config/vehicle_pair.yaml'
STATIC_FRONT = 1600 * drive.G * 1.5 / 2.7 / 2


@pytest.fixture
def params(tmp_path):
    path = tmp_path / 'params.yaml'
    path.write_text('tire_slip_estimator:\n  ros__parameters:\n    min_speed: 1.0\n')
    return path


def read(path, wheel, kind):
    with BagReader(path) as bag:
        data = decode.read_topics(bag, {f'/{wheel}/{kind}': decode.KINDS[kind]})
    return data[f'/{wheel}/{kind}']


def run(*args):
    return subprocess.run([str(executable('tire_force_estimate')), *map(str, args)],
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_the_drive_gets_the_chosen_slips_and_every_other_topic(tmp_path, params, storage):
    source = drive.write_drive_bag(tmp_path / 'in', storage)
    result = run(source, tmp_path / 'out', '--params-file', params, '--storage', storage)
    assert result.returncode == 0, result.stderr
    assert 'out: 200 of 200 joint_states stamps estimated (800 wheel outputs' in result.stdout
    assert 'odom 100 exact, 99 interpolated, 1 held' in result.stdout
    out = tmp_path / 'out'
    stamps = drive.T0 + np.arange(200) * 10_000_000
    braking = stamps - drive.T0 > drive.TURN_S * 1e9
    for w, wheel in enumerate(drive.WHEELS):
        slip = read(out, wheel, 'slip')
        np.testing.assert_array_equal(slip.stamp, stamps)
        expected = np.where(braking, drive.KAPPA_BRAKE[w], drive.KAPPA_TURN[w])
        # The last stamp has no odometry after it: held, 10 ms old, so not exact.
        np.testing.assert_allclose(slip.values['slip_ratio'][:-1], expected[:-1], atol=1e-12)
        assert abs(slip.values['slip_ratio'][-1] - expected[-1]) > 1e-3
        assert read(out, wheel, 'load').stamp.size == 200
    load = read(out, 'front_left', 'load').values['normal_load']
    # In the turn: f_y = 4.5 m/s^2, 1100 N off the inner front wheel (hand-worked).
    assert load[0] == pytest.approx(STATIC_FRONT - 1100.0, rel=1e-12)
    speed = read(out, 'front_left', 'velocity').values['speed']
    assert speed[0] == pytest.approx(np.hypot(15.0 - 0.3 * 0.8, 0.1 + 0.3 * 1.2) *
                                     np.cos(np.arctan2(0.1 + 0.3 * 1.2, 14.76)
                                            - drive.STEERING), rel=1e-12)
    with BagReader(out) as bag, BagReader(source) as before:
        for topic in ('/joint_states', '/imu', '/odom'):
            assert bag.counts[topic] == before.counts[topic]
        raw = next(bag.messages(['/front_left/slip']))[2]
        assert deserialize(raw, 'geometry_msgs/msg/Vector3Stamped').header.frame_id == \
            'front_left'


def test_custom_types_are_copied_with_their_stored_definition(tmp_path, params):
    messages = drive.drive_messages(duration=0.1)
    source = write_messages(tmp_path / 'in', 'sqlite3', messages)
    # Rewrite with one more topic of an unknown type.
    combined = tmp_path / 'combined'
    writer = Writer(combined, version=9)
    writer.open()
    with Reader(source) as reader:
        conns = {c.topic: writer.add_connection(c.topic, c.msgtype, typestore=TYPESTORE)
                 for c in reader.connections}
        for c, t, raw in reader.messages():
            writer.write(conns[c.topic], t, raw)
    custom = writer.add_connection('/custom', 'my_pkg/msg/Thing', msgdef='float64 a',
                                   rihs01='RIHS01_' + 'b' * 64)
    writer.write(custom, drive.T0, b'\x00\x01\x00\x00' + bytes(8))
    writer.close()
    result = run(combined, tmp_path / 'out', '--params-file', params)
    assert result.returncode == 0, result.stderr
    with Reader(tmp_path / 'out') as reader:
        (connection,) = [c for c in reader.connections if c.topic == '/custom']
        assert connection.msgtype == 'my_pkg/msg/Thing'
        assert connection.msgdef.data == 'float64 a'
        assert [raw for _, _, raw in reader.messages([connection])] == \
            [b'\x00\x01\x00\x00' + bytes(8)]


def test_stale_odometry_and_missing_joints_are_counted_not_guessed(tmp_path, params):
    source = drive.write_drive_bag(tmp_path / 'in', skip_odom=[(0.3, 0.6)], missing=[5, 6])
    result = run(source, tmp_path / 'out', '--params-file', params)
    assert result.returncode == 0, result.stderr
    # Odometry at 0.28 s, then 0.6 s: stamps 0.39..0.59 are over 0.1 s from 0.28 s.
    assert '179 of 200 joint_states stamps estimated' in result.stdout
    assert '21 skipped (21 with stale odom)' in result.stdout
    assert 'joint front_right_wheel_joint (velocity) missing from 2 message(s)' in result.stderr
    stamps = read(tmp_path / 'out', 'front_right', 'slip').stamp
    assert stamps.size == 177 and drive.T0 + 50_000_000 not in stamps
    assert read(tmp_path / 'out', 'front_left', 'slip').stamp.size == 179
    # Exact: 15 stamps up to 0.28 s, 70 from 0.6 s; held from 0.28 s: 0.29 .. 0.38 s (0.6 s
    # is over 0.1 s ahead) and the last stamp; stale: 0.39 .. 0.59 s.
    assert 'odom 85 exact, 83 interpolated, 11 held, 21 stale' in result.stdout


def test_the_shipped_pair_file_is_read_and_the_tool_uses_its_geometry(tmp_path):
    source = drive.write_drive_bag(tmp_path / 'in', duration=0.1)
    result = run(source, tmp_path / 'out', '--params-file', PARAMS, '--namespace', 'car1')
    assert result.returncode == 0, result.stderr
    assert 'warning' not in result.stderr
    with BagReader(tmp_path / 'out') as bag:
        assert '/car1/rear_right/velocity' in bag.topics
    assert build_config({})['vehicle.mass'] == 1600.0


@pytest.mark.parametrize('setup, message', [
    ('missing_topic', 'missing the standard vehicle topics: /odom'),
    ('typed', 'key ros__parameters.vehicle.mass: must be a floating-point value'),
    ('geometry', 'key ros__parameters.vehicle.cg_to_front_axle: 5 m is behind'),
    ('no_file', 'cannot read parameter file'),
    ('exists', 'exists already; pass --overwrite'),
])
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, params, setup, message):
    messages = drive.drive_messages(duration=0.1)
    if setup == 'missing_topic':
        messages = [m for m in messages if m[0] != '/odom']
    source = write_messages(tmp_path / 'in', 'sqlite3', messages)
    if setup == 'typed':
        params.write_text('/**:\n  ros__parameters:\n    vehicle:\n      mass: 1600\n')
    elif setup == 'geometry':
        params.write_text('/**:\n  ros__parameters:\n    vehicle.cg_to_front_axle: 5.0\n')
    elif setup == 'no_file':
        params = tmp_path / 'nothing.yaml'
    elif setup == 'exists':
        (tmp_path / 'out').mkdir()
    result = run(source, tmp_path / 'out', '--params-file', params)
    assert result.returncode == 1
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith('tire_force_estimate: error: ') and message in line
    assert (tmp_path / 'out').exists() == (setup == 'exists')
    assert not list(tmp_path.glob('.out.*'))


def test_topic_names_are_options(tmp_path, params):
    messages = [(topic.replace('/odom', '/car/odometry'), *rest)
                for topic, *rest in drive.drive_messages(duration=0.1)]
    source = write_messages(tmp_path / 'in', 'sqlite3', messages)
    assert run(source, tmp_path / 'a', '--params-file', params).returncode == 1
    result = run(source, tmp_path / 'b', '--params-file', params, '--odom', '/car/odometry')
    assert result.returncode == 0 and '10 of 10 joint_states' in result.stdout
