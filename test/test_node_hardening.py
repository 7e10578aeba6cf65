"""
No parameter value or peer stops, freezes, bloats or reads through the node (issue 11).

Each value goes through the node's SetParameters service, called by a probe node over
localhost DDS; after each refusal the node still answers a slip with the library's force.
"""

import os
import re
import subprocess

from geometry_msgs.msg import Vector3Stamped
from node_test_utils import (load_msg, node_and_probe, NS, ros_context, slip_msg,
                             spin_until, start_node, stop_process)
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from tire_force_node.models import make_model
from tire_force_node.models.mf61.model import DEFAULT_TIR_FILE
from tire_force_node.models.tir_model import DATA_DIR
from tire_force_node.node import TireForceNode
from tire_force_node.node.diagnostics import Throttle

pytestmark = pytest.mark.ros

WHEEL = 'rear_right'
#: Longest reason a refusal may give: a few dozen characters of the value, and the rule.
MAX_REASON = 400
#: The documented cap of a .tir file, bytes.
MAX_FILE_BYTES = 4 * 1024 * 1024


@pytest.fixture(scope='module')
def system():
    with node_and_probe('/hard') as pair:
        yield pair


_stamp = [2000 * NS]


def answers(probe, fz=4000.0):
    """Send one load + slip; return the output (the node is alive and computing)."""
    topic = f'{WHEEL}/force'
    count = len(probe.forces[topic])
    _stamp[0] += NS // 100
    probe.send(WHEEL, _stamp[0], 0.05, 0.02, fz)
    outputs = probe.wait_outputs(topic, count + 1)
    assert len(outputs) == count + 1, 'the node gave no output'
    return outputs[-1]


def refused(probe, **values):
    """Set the values one by one; assert each is refused; return the reasons."""
    results = probe.set_parameters(**values)
    assert not any(r.successful for r in results), [r.reason for r in results]
    for result in results:
        assert '\n' not in result.reason and len(result.reason) <= MAX_REASON, result.reason
    return [r.reason for r in results]


@pytest.mark.parametrize('name', ['load_timeout', 'velocity_timeout'])
def test_huge_timeouts_are_refused_and_the_node_keeps_answering(system, name):
    node, probe = system
    (reason,) = refused(probe, **{name: 1e300})
    assert name in reason
    descriptor = node.describe_parameter(name)
    (fp_range,) = descriptor.floating_point_range
    assert fp_range.to_value == 86400.0 and 'inf' not in descriptor.description
    assert probe.set_parameters(**{name: 86400.0})[0].successful  # the largest allowed
    answers(probe)
    assert probe.set_parameters(load_timeout=0.1, velocity_timeout=0.5)[0].successful


def test_every_numeric_descriptor_has_a_finite_range(system):
    node, _ = system
    for name, parameter in node._parameters.items():
        descriptor = node.describe_parameter(name)
        if isinstance(parameter.value, float):
            (fp_range,) = descriptor.floating_point_range
            assert abs(fp_range.from_value) <= 1e9 and abs(fp_range.to_value) <= 1e9, name
            assert 'inf' not in descriptor.additional_constraints, name
        elif isinstance(parameter.value, int) and not isinstance(parameter.value, bool):
            (int_range,) = descriptor.integer_range
            assert int_range.to_value <= 100000, name


@pytest.mark.parametrize('value, needle', [
    ('~nosuchuser/x.tir', 'cannot use'),
    ('a' * 300, 'tir_file'),
    ('/dev/zero', 'not a regular file'),
    ('x' * 5000, 'at most 4096 characters'),
])
def test_tir_paths_that_cannot_be_files_are_refused(system, value, needle):
    node, probe = system
    (reason,) = refused(probe, mf61__tir_file=value)
    assert needle in reason
    assert node.state.models['mf61'].parameters['tir_file'] == DEFAULT_TIR_FILE
    answers(probe)


@pytest.mark.timeout(60)
def test_a_fifo_is_refused_without_waiting_for_a_writer(system, tmp_path):
    _, probe = system
    fifo = tmp_path / 'pipe.tir'
    os.mkfifo(fifo)
    (reason,) = refused(probe, mf61__tir_file=str(fifo))
    assert 'not a regular file' in reason
    answers(probe)


def _tir_text():
    return (DATA_DIR / DEFAULT_TIR_FILE).read_text()


def test_a_big_file_is_refused_before_it_is_read(system, tmp_path):
    _, probe = system
    big = tmp_path / 'big.tir'
    big.write_text(_tir_text() + '$' + 'x' * MAX_FILE_BYTES + '\n')
    (reason,) = refused(probe, mf61__tir_file=str(big))
    assert f'more than the {MAX_FILE_BYTES}' in reason
    answers(probe)


def test_refusals_quote_no_line_of_a_file_that_is_not_a_tir(system, tmp_path):
    _, probe = system
    secret = tmp_path / 'shadow'
    secret.write_text('admin:$6$hunter2salt$hashhashhash:19000:0:99999:7:::\nother line\n')
    (reason,) = refused(probe, mf61__tir_file=str(secret))
    assert 'not a tyre property file' in reason
    assert 'admin' not in reason and 'hunter2' not in reason


def test_refusals_quote_a_few_dozen_characters_of_a_long_value(system, tmp_path):
    _, probe = system
    long_line = tmp_path / 'long.tir'
    long_line.write_text(_tir_text() + "[LONG]\nVALUE = '" + 'y' * 1_000_000 + '\n')
    (reason,) = refused(probe, mf61__tir_file=str(long_line))
    assert 'unterminated' in reason and 'y' * 41 not in reason
    (reason,) = refused(probe, model='m' * 1_000_000)
    assert 'm' * 41 not in reason
    (reason,) = refused(probe, magic_formula__coefficients='c' * 3000)
    assert 'c' * 41 not in reason and 'bakker1987' in reason
    answers(probe)


@pytest.mark.parametrize('value', ['f' * 1_000_000, 'f' * 257, '/base_link', 'a b',
                                   'car//wheel', ''])
def test_frame_ids_follow_the_tf_frame_name_rules(system, value):
    _, probe = system
    (reason,) = refused(probe, rear_right__frame_id=value)
    assert 'TF frame name' in reason or 'at most 4096 characters' in reason
    assert answers(probe).header.frame_id == WHEEL


def test_a_tf_frame_name_with_a_prefix_is_accepted(system):
    _, probe = system
    assert probe.set_parameters(rear_right__frame_id='car1/rear_right_wheel')[0].successful
    assert answers(probe).header.frame_id == 'car1/rear_right_wheel'
    assert probe.set_parameters(rear_right__frame_id=WHEEL)[0].successful


def test_a_huge_model_coefficient_is_refused(system):
    node, probe = system
    (reason,) = refused(probe, magic_formula__bx=1e308)
    assert 'magic_formula.bx' in reason and 'Max: 1000000000.0' in reason  # rclpy's check
    assert node.state.models['magic_formula'].parameters['bx'] != 1e308
    msg = answers(probe)
    expected = make_model('magic_formula').forces(0.05, 0.02, 4000.0)
    assert msg.wrench.force.x == pytest.approx(float(expected.fx), rel=1e-12)


def test_a_tir_file_whose_model_gives_no_finite_force_is_refused(system, tmp_path):
    node, probe = system
    bad = tmp_path / 'huge.tir'
    text, count = re.subn(r'(?m)^PKY1\s*=\s*\S+', 'PKY1 = 1e308', _tir_text())
    assert count == 1
    bad.write_text(text)
    assert make_model('mf61', tir_file=str(bad))  # the file itself parses
    (reason,) = refused(probe, mf61__tir_file=str(bad))
    assert 'non-finite forces' in reason
    assert node.state.models['mf61'].parameters['tir_file'] == DEFAULT_TIR_FILE


def test_an_input_with_an_over_long_frame_id_is_rejected_unread(system):
    node, probe = system
    before = node.counters(WHEEL)
    publisher = probe.node.create_publisher(
        Vector3Stamped, f'{WHEEL}/slip', QoSProfile(depth=10,
                                                    reliability=ReliabilityPolicy.RELIABLE))
    try:
        assert spin_until(probe.executor, lambda: publisher.get_subscription_count() > 0)
        _stamp[0] += NS // 100
        probe.load[WHEEL].publish(load_msg(_stamp[0], 4000.0))
        msg = slip_msg(_stamp[0], 0.05, 0.02)
        msg.header.frame_id = 'x' * 100_000
        publisher.publish(msg)
        assert spin_until(probe.executor, lambda: node.counters(WHEEL).rejected_slip
                          == before.rejected_slip + 1)
        assert 'longer than' in node.counters(WHEEL).last_problem
        assert len(node.counters(WHEEL).last_problem) < MAX_REASON
        assert node.counters(WHEEL).outputs == before.outputs
        answers(probe)
    finally:
        probe.node.destroy_publisher(publisher)
    assert len(serialize_message(msg)) > 100_000  # what the middleware had to take


def test_the_suppressed_count_says_it_counts_every_reason(system, capfd):
    node, probe = system
    node._throttle = Throttle(0.3)
    bad = [load_msg(_stamp[0], float('nan')), load_msg(_stamp[0], 4000.0)]
    bad[1].header.stamp.nanosec = 2_000_000_000  # out of range
    capfd.readouterr()
    before = node.counters(WHEEL).rejected_load
    for msg in bad + bad:
        probe.load[WHEEL].publish(msg)
    assert spin_until(probe.executor,
                      lambda: node.counters(WHEEL).rejected_load == before + 4)
    spin_until(probe.executor, lambda: False, 0.4)
    probe.load[WHEEL].publish(bad[0])
    assert spin_until(probe.executor,
                      lambda: node.counters(WHEEL).rejected_load == before + 5)
    log = capfd.readouterr().err
    assert '(3 more rejected load, any reason, since the last report)' in log, log


def test_a_second_node_of_the_same_name_is_warned_about(system):
    node, probe = system
    with ros_context() as context:
        twin = TireForceNode(context=context, namespace='/hard')
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(twin)
        try:
            def warned():
                executor.spin_once(timeout_sec=0.01)
                return any('other node(s) named /hard/tire_force_node' in status.message
                           for array in probe.diagnostics for status in array.status
                           if status.level != status.OK)
            probe.diagnostics.clear()
            assert spin_until(probe.executor, warned, 10.0)
        finally:
            executor.remove_node(twin)
            twin.destroy_node()
            executor.shutdown()


def _run_node(tmp_path, *ros_args):
    """Start the node with ``ros_args``; return (exit code or None if running, log)."""
    log = tmp_path / 'node.log'
    process = start_node(log, *ros_args)
    try:
        code = process.wait(timeout=20)
    except subprocess.TimeoutExpired:
        code = stop_process(process)
        return None, log.read_text()
    return code, log.read_text()


@pytest.mark.parametrize('args, needle', [
    (['-p', 'mf61.tir_file:=~nosuchuser/x.tir'], 'tir_file: cannot use'),
    (['-p', 'load_timeout:=1.0e300'], 'load_timeout'),
    (['-p', 'model:=' + 'm' * 20000], 'model'),
])
def test_bad_start_values_end_the_node_with_one_fatal_line(tmp_path, args, needle):
    code, log = _run_node(tmp_path, *args)
    assert code == 1, log
    assert 'Traceback' not in log and log.count('[FATAL]') == 1 and needle in log, log
    assert len(log) < 500 and 'm' * 41 not in log
