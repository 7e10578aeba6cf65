"""
The node as a separate process, started like a user does, driven from this process.

`tire_force_node --ros-args --params-file config/tire_force_node.yaml -p ... -r ...`; the
test talks to it over localhost DDS and through its parameter services only.
"""

import signal
import subprocess
import time

from node_test_utils import (CONFIG, DISCOVERY_S, EXECUTABLE, NS, Probe, ros_context,
                             spin_until, start_node, stop_process, WHEELS, wrench_tuple)
from process_timing import stop_once
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import ReliabilityPolicy
from tire_force_node.models import make_model, MODEL_NAMES
from tire_force_node.node.parameters import ParameterTable
import yaml

pytestmark = pytest.mark.ros

OVERRIDES = {'model': 'dugoff', 'dugoff.mu0': 0.9, 'front_left.frame_id': 'fl_hub',
             'output_depth': 50}
ROS_ARGS = ('--params-file', str(CONFIG), '-p', 'model:=dugoff', '-p', 'dugoff.mu0:=0.9',
            '-p', 'front_left.frame_id:=fl_hub', '-p', 'output_depth:=50',
            '-r', '__ns:=/car', '-r', 'rear_left/force:=/car/rl_force')
STOP_WITHIN_S = 2.0


@pytest.fixture(scope='module')
def context():
    with ros_context() as ctx:
        yield ctx


@pytest.fixture(scope='module')
def car(context, tmp_path_factory):
    """Run the node in namespace /car; yield (process, probe, log path)."""
    log = tmp_path_factory.mktemp('node') / 'node.log'
    process = start_node(log, *ROS_ARGS)
    executor = SingleThreadedExecutor(context=context)
    outputs = ['front_left/force', 'front_right/force', '/car/rl_force', 'rear_right/force']
    probe = Probe(executor, context=context, namespace='/car', target='/car/tire_force_node',
                  outputs=outputs)
    try:
        probe.wait_connected()
        yield process, probe, log
    finally:
        probe.destroy()
        executor.shutdown()
        stop_process(process)


def send(probe, wheel, stamp, kappa, alpha, fz, topic):
    count = len(probe.forces[topic])
    probe.send(wheel, stamp, kappa, alpha, fz)
    outputs = probe.wait_outputs(topic, count + 1)
    assert len(outputs) == count + 1, f'no output on {topic}'
    return outputs[-1]


def test_params_file_and_overrides_are_the_parameters(car):
    _, probe, _ = car
    from_file = yaml.safe_load(CONFIG.read_text())['/**']['ros__parameters']
    names = list(ParameterTable(WHEELS).defaults())

    def file_value(name):
        value = from_file
        for part in name.split('.'):
            value = value[part]
        return value
    expected = {name: OVERRIDES.get(name, file_value(name)) for name in names}
    assert dict(zip(names, probe.get(*names))) == expected


def test_outputs_stamps_frames_and_remapping(car):
    _, probe, _ = car
    model = make_model('dugoff', mu0=0.9)
    for i, wheel in enumerate(WHEELS):
        topic = '/car/rl_force' if wheel == 'rear_left' else f'{wheel}/force'
        stamp = (50 + i) * NS + 1234
        msg = send(probe, wheel, stamp, -0.1, 0.03, 4200.0, topic)
        fx, fy, mz = (float(v) for v in model.forces(-0.1, 0.03, 4200.0, 15.0))
        assert wrench_tuple(msg) == pytest.approx((fx, fy, 4200.0, mz, 0.0, 0.0), rel=1e-12)
        assert msg.header.stamp.sec * NS + msg.header.stamp.nanosec == stamp
        assert msg.header.frame_id == ('fl_hub' if wheel == 'front_left' else wheel)
    assert probe.node.count_publishers('/car/rear_left/force') == 0  # remapped away


def test_qos_of_the_topics(car):
    _, probe, _ = car

    def infos():
        # An endpoint's node name comes with the graph information, which may arrive after
        # the endpoint itself: wait for both.
        return ([i for i in probe.node.get_publishers_info_by_topic('/car/front_left/force')
                 if i.node_name == 'tire_force_node'],
                [i for i in probe.node.get_subscriptions_info_by_topic('/car/front_left/slip')
                 if i.node_name == 'tire_force_node'])
    assert spin_until(probe.executor, lambda: all(infos()))
    (out,), (sub,) = infos()
    assert out.qos_profile.reliability == ReliabilityPolicy.RELIABLE
    assert sub.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT


def test_model_switched_and_rejected_from_another_process(car):
    _, probe, _ = car
    topic = 'front_right/force'
    assert probe.set_parameters(model='magic_formula')[0].successful
    msg = send(probe, 'front_right', 60 * NS, -0.05, 0.02, 3500.0, topic)
    mf = tuple(float(v) for v in make_model('magic_formula').forces(-0.05, 0.02, 3500.0))
    assert wrench_tuple(msg)[:2] == pytest.approx(mf[:2], rel=1e-12)
    (result,) = probe.set_parameters(model='brush')
    assert not result.successful
    assert all(name in result.reason for name in MODEL_NAMES)
    result = probe.set_atomically(model='modified_dugoff', modified_dugoff__gx_constant=-1.0)
    assert not result.successful and 'modified_dugoff.gx_constant' in result.reason
    assert probe.get('model', 'modified_dugoff.gx_constant') == ['magic_formula', 1.5]
    msg = send(probe, 'front_right', 61 * NS, -0.05, 0.02, 3500.0, topic)
    assert wrench_tuple(msg)[:2] == pytest.approx(mf[:2], rel=1e-12)  # the old model answers
    assert probe.set_atomically(model='dugoff', dugoff__mu0=0.9).successful


def test_clean_shutdown_on_one_sigint(car):
    process, _, log = car
    # One signal (stop_process would send another while the node is still stopping).
    returncode, own, wall = stop_once(process, signal.SIGINT)
    output = log.read_text()
    assert returncode == 0, output
    # The node's own time: on a loaded machine its main thread waits seconds in the run
    # queue for the 0.2 s of CPU its shutdown needs (test/process_timing.py).
    assert own < STOP_WITHIN_S, f'stopped after {own:.2f} s of its own ({wall:.2f} s wall)'
    assert 'Traceback' not in output


def test_clean_shutdown_on_sigterm(context, tmp_path):
    log = tmp_path / 'node.log'
    process = start_node(log, '-r', '__node:=term_test')
    executor = SingleThreadedExecutor(context=context)
    watcher = rclpy.create_node('watcher', context=context)
    executor.add_node(watcher)
    try:
        assert spin_until(executor, lambda: 'term_test' in watcher.get_node_names())
        returncode, own, wall = stop_once(process, signal.SIGTERM)
        assert returncode == 0, log.read_text()
        assert own < STOP_WITHIN_S, f'stopped after {own:.2f} s of its own ({wall:.2f} s wall)'
    finally:
        executor.remove_node(watcher)
        watcher.destroy_node()
        executor.shutdown()
        stop_process(process)


@pytest.mark.parametrize('args, needle', [
    (('-p', 'dugoff.mu0:=7.0'), 'dugoff.mu0'),
    (('-p', 'speed:=3'), 'speed'),  # an integer for a float parameter
    (('-p', 'model:=nope'), 'valid models: ' + ', '.join(MODEL_NAMES)),
    (('-p', 'wheels:=[fl, fl]'), 'duplicate'),
])
def test_invalid_start_parameters_stop_the_node_with_a_reason(tmp_path, args, needle):
    log = tmp_path / 'node.log'
    process = start_node(log, '--params-file', str(CONFIG), *args)
    try:
        returncode = process.wait(timeout=DISCOVERY_S)
    finally:
        stop_process(process)
    output = log.read_text()
    assert returncode == 1, output
    assert needle in output and 'invalid parameters' in output
    assert 'Traceback' not in output


def test_invalid_params_file_value(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text(CONFIG.read_text().replace('mu0: 0.83', 'mu0: 0.0', 1))
    log = tmp_path / 'node.log'
    process = start_node(log, '--params-file', str(bad))
    try:
        returncode = process.wait(timeout=DISCOVERY_S)
    finally:
        stop_process(process)
    assert returncode == 1
    assert 'dugoff.mu0: mu0 must be in (0, 3], got 0.0' in log.read_text()


@pytest.mark.parametrize('text', [None, 'a: [\n', '/**:\n  ros__parameters:\n    [x]: 1\n'])
def test_unusable_params_file_is_one_line_naming_it(tmp_path, text):
    path = tmp_path / 'params.yaml'
    if text is not None:  # None: the file does not exist
        path.write_text(text)
    process = subprocess.run([str(EXECUTABLE), '--ros-args', '--params-file', str(path)],
                             capture_output=True, text=True, timeout=DISCOVERY_S)
    assert process.returncode == 1
    assert process.stdout == '' and process.stderr.count('\n') == 1, process.stderr
    assert process.stderr.startswith('tire_force_node: error: ')
    assert f"'--params-file {path}'" in process.stderr and '.c:' not in process.stderr


def test_help_prints_the_interface_and_exits_0():
    process = subprocess.run([str(EXECUTABLE), '--help'], capture_output=True, text=True,
                             timeout=DISCOVERY_S)
    assert process.returncode == 0 and process.stderr == ''
    assert process.stdout.startswith('usage: tire_force_node')
    assert 'W/slip' in process.stdout and 'docs/node.md' in process.stdout


def test_unknown_argument_is_one_line_and_exit_2():
    process = subprocess.run([str(EXECUTABLE), '--bogus', '--ros-args', '-p', 'speed:=20.0'],
                             capture_output=True, text=True, timeout=DISCOVERY_S)
    assert process.returncode == 2 and process.stdout == ''
    assert process.stderr.count('\n') == 1 and '--bogus' in process.stderr, process.stderr


def test_overrides_that_match_no_parameter_are_warned_about(tmp_path):
    params = tmp_path / 'params.yaml'
    params.write_text('/**:\n  ros__parameters:\n    speeed: 20.0\n    dugoff:\n'
                      '      mu0: 0.9\n/other_node:\n  ros__parameters:\n    foo: 1\n')
    log = tmp_path / 'node.log'
    process = start_node(log, '--params-file', str(params), '-p', 'dugoff.mu00:=1.0')
    try:
        deadline = time.monotonic() + DISCOVERY_S
        while 'model magic_formula' not in log.read_text() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert stop_process(process) == 0
    finally:
        stop_process(process)
    warnings = [line for line in log.read_text().splitlines() if line.startswith('[WARN]')]
    assert len(warnings) == 2, warnings
    assert "'dugoff.mu00' matches no parameter" in warnings[0]
    assert "'speeed' matches no parameter" in warnings[1]
