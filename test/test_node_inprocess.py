"""
The node in this process, driven by a second node over localhost DDS.

Every input goes through real topics and every parameter change through the node's
SetParameters / SetParametersAtomically services, called by the probe node; expected forces
come from the models library called directly.
"""

import contextlib
import itertools
import math
import time

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from node_test_utils import (all_finite, assert_output, expected_forces, load_msg,
                             node_fixtures, NS, Probe, ros_context, slip_msg,
                             spin_for, spin_until, velocity_msg, WHEELS, wrench_tuple)
import numpy as np
import pytest
import rclpy
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64
from tire_force_node.models import make_model, MAX_SLIP_ANGLE, MODEL_CLASSES, MODEL_NAMES
from tire_force_node.models.base import Parameter as Spec, TireModel
from tire_force_node.node import batch
from tire_force_node.node import TireForceNode

pytestmark = pytest.mark.ros

# Distinct, increasing stamps for every message of this module (ns; 1000 s onwards).
_STAMPS = itertools.count(1000 * NS, NS)


def next_stamp():
    return next(_STAMPS)


@pytest.fixture(scope='module')
def context():
    with ros_context() as ctx:
        yield ctx


system, running = node_fixtures(extra_outputs=MODEL_NAMES)


def send_and_wait(probe, wheel, kappa, alpha, fz, camber=0.0, topic=None):
    """Send one load + slip pair to ``wheel``; return (stamp, the output it produced)."""
    topic = topic or f'{wheel}/force'
    count = len(probe.forces[topic])
    stamp = next_stamp()
    probe.send(wheel, stamp, kappa, alpha, fz, camber)
    outputs = probe.wait_outputs(topic, count + 1)
    assert len(outputs) == count + 1, f'no output on {topic}'
    return stamp, outputs[-1]


def test_outputs_match_the_library_for_each_model_and_wheel(running):
    _, probe = running
    for name in MODEL_NAMES:
        assert probe.set_parameters(model=name)[0].successful
        model = make_model(name)
        for i, wheel in enumerate(WHEELS):
            # A different sample per wheel, braking and cornering with some camber.
            kappa, alpha, fz = -0.02 * (i + 1), 0.015 * (i + 1) * (-1) ** i, 3000.0 + 700.0 * i
            stamp, msg = send_and_wait(probe, wheel, kappa, alpha, fz, camber=0.01)
            assert_output(msg, expected_forces(model, kappa, alpha, fz, camber=0.01), fz, stamp,
                          wheel)
            assert abs(msg.wrench.force.x) > 1.0 and abs(msg.wrench.force.y) > 1.0


@pytest.mark.parametrize('size, batches', [(1, [1, 1, 1, 1]), (2, [2, 2]), (4, [4]),
                                           (9, [4])])
def test_batch_size_sets_the_slips_of_one_model_call(running, monkeypatch, size, batches):
    _, probe = running
    assert probe.set_parameters(batch_size=size)[0].successful
    sizes = []
    evaluate = batch.evaluate

    def recording(model, samples, inputs=None):
        sizes.append(len(samples))
        return evaluate(model, samples, inputs)

    monkeypatch.setattr(batch, 'evaluate', recording)
    model = make_model('magic_formula')
    stamp = next_stamp()
    samples = {w: (-0.02 * (i + 1), 0.01 * (i - 1.5), 3000.0 + 300.0 * i)
               for i, w in enumerate(WHEELS)}
    for wheel, (_, _, fz) in samples.items():
        probe.load[wheel].publish(load_msg(stamp, fz))
    for wheel, (kappa, alpha, _) in samples.items():
        probe.slip[wheel].publish(slip_msg(stamp, kappa, alpha))
    time.sleep(0.05)  # all eight delivered before the node spins: one cycle, queued at once
    for wheel, (kappa, alpha, fz) in samples.items():
        (msg,) = probe.wait_outputs(f'{wheel}/force', 1)
        assert_output(msg, expected_forces(model, kappa, alpha, fz), fz, stamp, wheel)
    assert sizes == batches


def test_a_burst_of_every_wheel_gets_one_output_each(running):
    """All wheels at once, then two slips of one wheel back to back."""
    _, probe = running
    model = make_model('magic_formula')
    stamp = next_stamp()
    samples = {w: (-0.03 * (i + 1), 0.02 * (i - 1.5), 3500.0 + 250.0 * i)
               for i, w in enumerate(WHEELS)}
    for wheel, (kappa, alpha, fz) in samples.items():
        probe.send(wheel, stamp, kappa, alpha, fz)
    for wheel, (kappa, alpha, fz) in samples.items():
        (msg,) = probe.wait_outputs(f'{wheel}/force', 1)
        assert_output(msg, expected_forces(model, kappa, alpha, fz), fz, stamp, wheel)
    probe.send('rear_left', stamp + 1, -0.1, 0.0, 4000.0)
    probe.send('rear_left', stamp + 2, 0.1, 0.0, 4000.0)
    first, second = probe.wait_outputs('rear_left/force', 3)[1:]
    assert_output(first, expected_forces(model, -0.1, 0.0, 4000.0), 4000.0, stamp + 1, 'rear_left')
    assert_output(second, expected_forces(model, 0.1, 0.0, 4000.0), 4000.0, stamp + 2, 'rear_left')
    spin_for(probe.executor, 0.2)
    assert all(len(probe.forces[f'{w}/force']) == (3 if w == 'rear_left' else 1)
               for w in WHEELS)


def send_at(probe, wheel, stamp, kappa, alpha, fz):
    """Send one load + slip pair to ``wheel`` at ``stamp``; return the output."""
    topic = f'{wheel}/force'
    count = len(probe.forces[topic])
    probe.send(wheel, stamp, kappa, alpha, fz)
    outputs = probe.wait_outputs(topic, count + 1)
    assert len(outputs) == count + 1, f'no output on {topic}'
    return outputs[-1]


def speed_source(probe, wheel):
    """Return the speed_source value of ``wheel`` in the next diagnostics."""
    probe.diagnostics.clear()
    assert spin_until(probe.executor, lambda: probe.diagnostics, 5.0)
    (status,) = [s for s in probe.diagnostics[0].status if s.hardware_id == wheel]
    return status, {kv.key: kv.value for kv in status.values}['speed_source']


def test_velocity_topic_replaces_the_speed_parameter_while_fresh(running):
    node, probe = running
    assert probe.set_parameters(model='dugoff', speed=10.0)[1].successful
    dugoff = make_model('dugoff')

    def fx(msg, speed):
        # Dugoff's friction falls with sliding speed, so the speed shows in the force.
        expected_fx = expected_forces(dugoff, -0.2, 0.05, 4000.0, speed=speed)[0]
        return wrench_tuple(msg)[0] == pytest.approx(expected_fx, rel=1e-12)
    start = next_stamp()
    assert fx(send_at(probe, 'rear_left', start, -0.2, 0.05, 4000.0), 10.0)
    assert speed_source(probe, 'rear_left')[1] == 'parameter speed'
    stamp = next_stamp()
    probe.velocity['rear_left'].publish(velocity_msg(stamp, 30.0))
    spin_for(probe.executor, 0.2)
    # 0.4 s after the velocity by stamps: within velocity_timeout 0.5 s.
    assert fx(send_at(probe, 'rear_left', stamp + 400_000_000, -0.2, 0.05, 4000.0), 30.0)
    assert speed_source(probe, 'rear_left')[1] == 'rear_left/velocity'
    assert fx(send_at(probe, 'rear_right', stamp + 400_000_000, -0.2, 0.05, 4000.0), 10.0)
    # 0.6 s after it: stale, the parameter speed again, counted and reported.
    before = node.counters('rear_left')
    assert fx(send_at(probe, 'rear_left', stamp + 600_000_000, -0.2, 0.05, 4000.0), 10.0)
    assert node.counters('rear_left').stale_velocity == before.stale_velocity + 1
    status, source = speed_source(probe, 'rear_left')
    assert source == 'parameter speed (rear_left/velocity stale)'
    assert status.level == DiagnosticStatus.WARN and 'stale velocity' in status.message
    # A zero speed is used like any other (it used to stick forever: now it goes stale too).
    probe.velocity['rear_left'].publish(velocity_msg(stamp + 700_000_000, 0.0))
    spin_for(probe.executor, 0.2)
    assert fx(send_at(probe, 'rear_left', stamp + 700_000_000, -0.2, 0.05, 4000.0), 0.0)
    assert fx(send_at(probe, 'rear_left', stamp + 1_300_000_000, -0.2, 0.05, 4000.0), 10.0)
    # A longer velocity_timeout takes effect from the next message.
    assert probe.set_parameters(velocity_timeout=1.0)[0].successful
    assert fx(send_at(probe, 'rear_left', stamp + 1_400_000_000, -0.2, 0.05, 4000.0), 0.0)


def test_frame_id_parameter_and_stamp_rule(running):
    _, probe = running
    assert probe.set_parameters(front_left__frame_id='fl_hub')[0].successful
    stamp, msg = send_and_wait(probe, 'front_left', 0.01, 0.0, 4000.0)
    assert msg.header.frame_id == 'fl_hub'
    assert msg.header.stamp.sec * NS + msg.header.stamp.nanosec == stamp
    assert not probe.set_parameters(front_left__frame_id='')[0].successful
    assert probe.get('front_left.frame_id') == ['fl_hub']


def test_publish_all_models_side_by_side(running):
    node, probe = running
    assert probe.set_parameters(publish_all_models=True, model='modified_dugoff')[1].successful
    topics = [f'front_right/force/{m}' for m in MODEL_NAMES]
    assert spin_until(probe.executor, lambda: all(
        probe.node.count_publishers(t) > 0 for t in topics))
    spin_for(probe.executor, 0.5)  # let the new publishers match the probe's readers
    stamp, active = send_and_wait(probe, 'front_right', -0.08, -0.04, 5000.0)
    for name, topic in zip(MODEL_NAMES, topics):
        (msg,) = probe.wait_outputs(topic, 1)
        assert_output(msg, expected_forces(make_model(name), -0.08, -0.04, 5000.0), 5000.0, stamp,
                      'front_right')
    assert wrench_tuple(active) == wrench_tuple(
        probe.forces['front_right/force/modified_dugoff'][0])
    assert probe.set_parameters(publish_all_models=False)[0].successful
    assert spin_until(probe.executor, lambda: all(
        probe.node.count_publishers(t) == 0 for t in topics))


def test_unknown_model_is_rejected_with_the_valid_names(running):
    _, probe = running
    assert probe.set_parameters(model='dugoff')[0].successful
    (result,) = probe.set_parameters(model='pacejka2002')
    assert not result.successful
    assert 'pacejka2002' in result.reason
    assert all(name in result.reason for name in MODEL_NAMES)
    assert probe.get('model') == ['dugoff']
    stamp, msg = send_and_wait(probe, 'rear_left', -0.1, 0.03, 4500.0)
    assert_output(msg, expected_forces(make_model('dugoff'), -0.1, 0.03, 4500.0), 4500.0, stamp,
                  'rear_left')


def test_model_parameters_set_and_rejected_singly(running):
    _, probe = running
    assert all(r.successful for r in probe.set_parameters(model='dugoff', dugoff__mu0=0.5))
    stamp, msg = send_and_wait(probe, 'front_left', -0.1, 0.02, 4000.0)
    assert_output(msg, expected_forces(make_model('dugoff', mu0=0.5), -0.1, 0.02, 4000.0), 4000.0,
                  stamp, 'front_left')
    # Above the descriptor's FloatingPointRange: rclpy's own check names it.
    (result,) = probe.set_parameters(dugoff__mu0=5.0)
    assert not result.successful and 'dugoff.mu0' in result.reason and '3.0' in result.reason
    # On the open end of (0, 3]: inside the closed descriptor range, refused by the library.
    (result,) = probe.set_parameters(dugoff__mu0=0.0)
    assert not result.successful and result.reason == 'dugoff.mu0: mu0 must be in (0, 3], got 0.0'
    (result,) = probe.set_parameters(dugoff__mu0='high')  # wrong type: rclpy's check
    assert not result.successful and 'type' in result.reason
    (result,) = probe.set_parameters(wheels=['a'])
    assert not result.successful and 'read-only' in result.reason
    assert probe.get('dugoff.mu0', 'wheels') == [0.5, list(WHEELS)]
    if 'mf61' in MODEL_CLASSES:  # a string parameter the library checks (the file exists)
        (result,) = probe.set_parameters(mf61__tir_file='no_such_tyre.tir')
        assert not result.successful
        assert result.reason.startswith('mf61') and 'no_such_tyre.tir' in result.reason
        assert probe.get('mf61.tir_file') == [make_model('mf61').parameters['tir_file']]
    stamp, msg = send_and_wait(probe, 'front_left', -0.1, 0.02, 4000.0)
    assert_output(msg, expected_forces(make_model('dugoff', mu0=0.5), -0.1, 0.02, 4000.0), 4000.0,
                  stamp, 'front_left')
    # SetParameters applies its values one by one: the good one stays, the bad one not.
    results = probe.set_parameters(dugoff__mu0=0.6, dugoff__friction_reduction=-1.0)
    assert [r.successful for r in results] == [True, False]
    assert probe.get('dugoff.mu0', 'dugoff.friction_reduction') == [0.6, 0.0115]


def test_atomic_sets_apply_all_or_nothing(running):
    _, probe = running
    result = probe.set_atomically(model='modified_dugoff', modified_dugoff__mu0=0.7,
                                  modified_dugoff__cornering_stiffness=-5.0)
    assert not result.successful
    assert 'modified_dugoff.cornering_stiffness' in result.reason
    assert probe.get('model', 'modified_dugoff.mu0',
                     'modified_dugoff.cornering_stiffness') == ['magic_formula', 0.83, 26000.0]
    stamp, msg = send_and_wait(probe, 'front_left', -0.1, 0.02, 4000.0)
    assert_output(msg, expected_forces(make_model('magic_formula'), -0.1, 0.02, 4000.0), 4000.0,
                  stamp, 'front_left')
    # rclpy applies use_sim_time in its own callback before the node's: undone on rejection.
    node, _ = running
    result = probe.set_atomically(use_sim_time=True, model='nope')
    assert not result.successful and not node.get_clock().ros_time_is_active
    assert probe.get('use_sim_time') == [False]
    result = probe.set_atomically(model='modified_dugoff', modified_dugoff__mu0=0.7,
                                  modified_dugoff__cornering_stiffness=30000.0)
    assert result.successful
    stamp, msg = send_and_wait(probe, 'front_left', -0.1, 0.02, 4000.0)
    model = make_model('modified_dugoff', mu0=0.7, cornering_stiffness=30000.0)
    assert_output(msg, expected_forces(model, -0.1, 0.02, 4000.0), 4000.0, stamp, 'front_left')


def test_no_message_sees_a_half_updated_model(running):
    """Switch two parameters together while slips stream in: every output is A or B."""
    node, probe = running
    assert probe.set_parameters(model='dugoff')[0].successful
    configs = [{'dugoff__mu0': 0.5, 'dugoff__cornering_stiffness': 20000.0},
               {'dugoff__mu0': 0.9, 'dugoff__cornering_stiffness': 40000.0}]
    models = [make_model('dugoff', **{k.split('__')[1]: v for k, v in c.items()})
              for c in configs]
    sample = (-0.05, 0.08, 4000.0)
    whole = [expected_forces(m, *sample)[:2] for m in models]
    mixed = [expected_forces(make_model('dugoff', mu0=0.5, cornering_stiffness=40000.0), *sample),
             expected_forces(make_model('dugoff', mu0=0.9, cornering_stiffness=20000.0), *sample)]
    assert all(m[:2] != w for m in mixed for w in whole)  # a mix would be visible
    assert probe.set_atomically(**configs[1]).successful
    futures, sent = [], 0
    # 1 ms apart: a slip taken before its own load still has a fresh one (the previous).
    base = next_stamp()
    stale_before = node.counters('rear_right').stale
    for round_ in range(12):
        request = probe.atomic_client.srv_type.Request(parameters=[
            Parameter(k.replace('__', '.'), value=v).to_parameter_msg()
            for k, v in configs[round_ % 2].items()])
        futures.append(probe.atomic_client.call_async(request))
        for _ in range(5):
            probe.send('rear_right', base + sent * 1_000_000, *sample)
            sent += 1
        # Spin until the burst is answered (inputs are keep-last 5): the request of this
        # round is served somewhere between the burst's messages.
        probe.wait_outputs('rear_right/force', sent)
    assert spin_until(probe.executor, lambda: all(f.done() for f in futures))
    assert all(f.result().result.successful for f in futures)
    outputs = probe.wait_outputs('rear_right/force', sent)
    assert node.counters('rear_right').stale == stale_before
    assert len(outputs) == sent
    seen = set()
    for msg in outputs:
        forces = wrench_tuple(msg)[:2]
        matches = [i for i, w in enumerate(whole) if forces == pytest.approx(w, rel=1e-12)]
        assert matches, f'output {forces} is neither configuration'
        seen.add(matches[0])
    assert seen == {0, 1}


def test_stale_loads_give_no_output(running):
    node, probe = running
    wheel = 'rear_left'
    before = node.counters(wheel)
    stamp = next_stamp()
    probe.load[wheel].publish(load_msg(stamp, 4000.0))
    spin_for(probe.executor, 0.1)
    # 0.2 s after the load by stamps: older than load_timeout 0.1 s, whatever the arrival.
    probe.slip[wheel].publish(slip_msg(stamp + 200_000_000, -0.05, 0.0))
    # 0.05 s after the load: fresh.
    probe.slip[wheel].publish(slip_msg(stamp + 50_000_000, -0.05, 0.0))
    outputs = probe.wait_outputs(f'{wheel}/force', 1)
    spin_for(probe.executor, 0.3)
    assert len(outputs) == 1
    assert outputs[0].header.stamp.nanosec == 50_000_000
    assert node.counters(wheel).stale == before.stale + 1
    # A longer load_timeout takes effect from the next message.
    assert probe.set_parameters(load_timeout=0.5)[0].successful
    probe.slip[wheel].publish(slip_msg(stamp + 400_000_000, -0.05, 0.0))
    assert len(probe.wait_outputs(f'{wheel}/force', 2)) == 2


def test_unstamped_messages_use_arrival_time(running):
    node, probe = running
    wheel = 'front_right'
    before = node.counters(wheel)
    probe.load[wheel].publish(load_msg(0, 4000.0))
    spin_for(probe.executor, 0.4)  # 0.4 s of arrival time > load_timeout
    probe.slip[wheel].publish(slip_msg(0, -0.05, 0.0))
    assert spin_until(probe.executor, lambda: node.counters(wheel).stale == before.stale + 1)
    probe.send(wheel, 0, -0.05, 0.0, 4000.0)  # load and slip arrive together: fresh
    (msg,) = probe.wait_outputs(f'{wheel}/force', 1)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (0, 0)  # the slip's stamp


def test_bad_inputs_are_counted_never_crash_never_nan(running):
    node, probe = running
    wheel = 'front_left'
    topic = f'{wheel}/force'
    model = make_model('magic_formula')
    before = node.counters(wheel)
    stamp, _ = send_and_wait(probe, wheel, -0.05, 0.01, 4000.0)  # a good load to keep
    bad_slips = [slip_msg(stamp, math.nan, 0.0), slip_msg(stamp, 0.0, math.inf),
                 slip_msg(stamp, 0.0, 0.0, camber=-math.inf),
                 slip_msg(stamp, 0.0, 0.0, sec=-1)]
    for msg in bad_slips:
        probe.slip[wheel].publish(msg)
    bad_load = load_msg(stamp, math.inf)
    negative_load = load_msg(stamp, 4000.0)
    negative_load.header.stamp.sec = -5
    probe.load[wheel].publish(bad_load)
    probe.load[wheel].publish(negative_load)
    probe.velocity[wheel].publish(velocity_msg(stamp, math.nan))
    assert spin_until(probe.executor, lambda: node.counters(wheel).rejected
                      == before.rejected + 7)
    # The good load and the default speed were kept: the next slip uses them.
    count = len(probe.forces[topic])
    probe.slip[wheel].publish(slip_msg(stamp + 1, -0.05, 0.01))
    (msg,) = probe.wait_outputs(topic, count + 1)[count:]
    assert_output(msg, expected_forces(model, -0.05, 0.01, 4000.0), 4000.0, stamp + 1, wheel)
    # Airborne: a negative load gives zero force and Fz = 0.
    _, msg = send_and_wait(probe, wheel, -0.05, 0.01, -300.0)
    assert wrench_tuple(msg) == (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    # Out of the models' range: clamped as the library does, and counted.
    for kappa, alpha, clamped in ((-3.0, 0.0, (-1.0, 0.0)),
                                  (0.0, 2.0, (0.0, MAX_SLIP_ANGLE)),
                                  (0.0, -math.pi / 2, (0.0, -MAX_SLIP_ANGLE))):
        stamp, msg = send_and_wait(probe, wheel, kappa, alpha, 4000.0)
        assert_output(msg, expected_forces(model, *clamped, 4000.0), 4000.0, stamp, wheel)
    after = node.counters(wheel)
    assert (after.rejected_slip - before.rejected_slip, after.rejected_load
            - before.rejected_load, after.rejected_velocity - before.rejected_velocity) == (
        4, 2, 1)
    assert (after.airborne - before.airborne, after.clamped - before.clamped) == (1, 3)
    assert 'rejected' in after.last_problem or 'clamped' in after.last_problem
    assert all(all_finite(m) for m in probe.forces[topic])
    # The next diagnostics report this wheel as WARN with the totals.
    probe.diagnostics.clear()
    assert spin_until(probe.executor, lambda: probe.diagnostics, 5.0)
    (status,) = [s for s in probe.diagnostics[0].status if s.hardware_id == wheel]
    values = {kv.key: kv.value for kv in status.values}
    assert status.level == DiagnosticStatus.WARN, status.message
    assert int(values['rejected']) == after.rejected
    assert int(values['clamped']) == after.clamped and int(values['airborne']) == after.airborne


def test_peers_that_cannot_talk_to_a_topic_are_reported_and_logged_once(running, capfd):
    _, probe = running
    with contextlib.ExitStack() as stack:
        check_mismatched_peers_reported(probe, capfd, stack)


def check_mismatched_peers_reported(probe, capfd, stack):
    qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    # Fast DDS refuses a second type on a topic within one participant: another context.
    other_context = stack.enter_context(ros_context())
    intruder = Node('intruder', context=other_context)
    wrong_type = intruder.create_publisher(Float64, 'rear_right/load', 10)
    durable = probe.node.create_subscription(WrenchStamped, 'rear_right/force',
                                             lambda msg: None, qos)
    expected_lines = [
        '/rear_right/load: publisher /intruder has type std_msgs/msg/Float64, not '
        'geometry_msgs/msg/WrenchStamped: no messages pass',
        '/rear_right/force: subscription /probe has incompatible QoS (Volatile publisher and '
        'transient local subscription): no messages pass']
    try:
        for _ in range(10):  # discovery, and the wheels' checks in turn: both peers found
            statuses = next_report(probe)
            if statuses['rear_right'][1]['mismatched_peers'] == '2':
                break
        for statuses in (statuses, next_report(probe)):  # and the report after it
            status, values = statuses['rear_right']
            assert values['mismatches'].split(' | ') == expected_lines
            assert status.level == DiagnosticStatus.ERROR  # no input either
            assert '; 2 mismatched peer(s): /rear_right/load: publisher /intruder' \
                in status.message
            assert statuses['front_left'][1]['mismatched_peers'] == '0'
        log = capfd.readouterr().err
        assert [log.count(line) for line in expected_lines] == [1, 1]  # once, not per report
    finally:
        intruder.destroy_publisher(wrong_type)
        intruder.destroy_node()
        probe.node.destroy_subscription(durable)
    for _ in range(10):
        if next_report(probe)['rear_right'][1]['mismatched_peers'] == '0':
            break
    else:
        raise AssertionError('mismatched peers still reported after they left')


def next_report(probe):
    """Wait for the next diagnostics; return {wheel: (status, {key: value})}."""
    probe.diagnostics.clear()
    assert spin_until(probe.executor, lambda: probe.diagnostics, 5.0), 'no diagnostics'
    return {s.hardware_id: (s, {kv.key: kv.value for kv in s.values})
            for s in probe.diagnostics[0].status}


def test_diagnostics_per_wheel_at_1_hz(running):
    node, probe = running
    probe.set_parameters(model='dugoff')
    # The stamps the other tests took since front_left's last slip (one counter, 1 s per
    # stamp) are gaps in its slip stamps (missed_slips, WARN): counted before the period.
    probe.send('front_left', next_stamp(), -0.02, 0.01, 4000.0)
    spin_for(probe.executor, 1.2)  # one full period without inputs
    probe.diagnostics.clear()
    # front_left gets 50 Hz input for a while; the other wheels none.
    deadline_messages = []
    while len(probe.diagnostics) < 2:
        probe.send('front_left', next_stamp(), -0.02, 0.01, 4000.0)
        spin_for(probe.executor, 0.02)
        deadline_messages.append(1)
        assert len(deadline_messages) < 400, 'no diagnostics'
    first, second = probe.diagnostics[:2]
    period = (second.header.stamp.sec - first.header.stamp.sec
              + (second.header.stamp.nanosec - first.header.stamp.nanosec) / 1e9)
    assert 0.8 < period < 1.2
    statuses = {s.hardware_id: s for s in second.status}
    assert sorted(statuses) == sorted(WHEELS)
    ok = statuses['front_left']
    values = {kv.key: kv.value for kv in ok.values}
    assert ok.level == DiagnosticStatus.OK, ok.message
    assert ok.name == 'tire_force_node: front_left'
    assert values['model'] == 'dugoff' and values['frame_id'] == 'front_left'
    assert 5.0 < float(values['slip_rate_hz']) < 60.0  # about 40 Hz, loaded machine
    assert 0 < int(values['outputs']) <= node.counters('front_left').outputs
    for wheel in WHEELS[1:]:
        assert statuses[wheel].level == DiagnosticStatus.ERROR
        assert statuses[wheel].message.startswith('no slip and no load input')


def test_invalid_start_parameters_raise_naming_the_parameter(context):
    with pytest.raises(InvalidParameterValueException, match='dugoff.mu0'):
        TireForceNode('bad_start', context=context,
                      parameter_overrides=[Parameter('dugoff.mu0', value=7.0)])
    with pytest.raises(InvalidParameterValueException, match='valid models'):
        TireForceNode('bad_start', context=context,
                      parameter_overrides=[Parameter('model', value='nope')])
    with pytest.raises(InvalidParameterTypeException):
        TireForceNode('bad_start', context=context,
                      parameter_overrides=[Parameter('speed', value=3)])


def test_use_sim_time(context):
    executor = SingleThreadedExecutor(context=context)
    node = TireForceNode(context=context, namespace='/sim',
                         parameter_overrides=[Parameter('use_sim_time', value=True)])
    executor.add_node(node)
    probe = Probe(executor, context=context, namespace='/sim', target='/sim/tire_force_node')
    clock = probe.node.create_publisher(Clock, '/clock', 10)
    try:
        probe.wait_connected()
        sim = [2000 * NS]

        def tick(seconds):
            # Advance simulated time in 0.1 s steps, 5 times faster than the wall clock.
            for _ in range(int(round(seconds / 0.1))):
                sim[0] += NS // 10
                clock.publish(Clock(clock=rclpy.time.Time(nanoseconds=sim[0]).to_msg()))
                spin_for(executor, 0.02)
        tick(0.3)
        probe.diagnostics.clear()
        tick(2.0)
        ours = [a for a in probe.diagnostics if a.status[0].name.startswith('sim/')]
        assert ours and all(2000 <= a.header.stamp.sec <= 2003 for a in ours)
        # Arrival times are on the simulated clock: 0.5 s of sim time in 0.1 s of wall time.
        before = node.counters('front_left')
        probe.load['front_left'].publish(load_msg(0, 4000.0))
        spin_for(executor, 0.05)
        tick(0.5)
        probe.slip['front_left'].publish(slip_msg(0, -0.05, 0.0))
        assert spin_until(executor, lambda: node.counters('front_left').stale
                          == before.stale + 1, 5.0)
        # Stamped messages are answered while simulated time stands still.
        stamp, msg = send_and_wait(probe, 'front_left', -0.05, 0.01, 4000.0)
        assert_output(msg, expected_forces(make_model('magic_formula'), -0.05, 0.01, 4000.0),
                      4000.0, stamp, 'front_left')
    finally:
        probe.destroy()
        executor.remove_node(node)
        node.destroy_node()
        executor.shutdown()


class LinearFileModel(TireModel):
    """A test model with a free string parameter, to show the node is generic."""

    NAME = 'linear_file'
    PARAMETERS = (Spec('table', 'stiff.txt', '', 'table file name', kind='string'),
                  Spec('stiffness', 1000.0, 'N', 'slip stiffness, N', minimum=0.0))

    def _check_consistency(self):
        if not self._params['table'].endswith('.txt'):
            raise ValueError(f'table {self._params["table"]!r} is not a .txt file')

    def _evaluate(self, inputs):
        k = self._params['stiffness']
        # kappa = 0.75 gives an infinite force, to show a model failure costs one output.
        fx = np.where(inputs.slip_ratio == 0.75, np.inf, k * inputs.slip_ratio)
        return fx, -k * inputs.slip_angle, 0.0 * inputs.slip_angle


def test_a_new_model_with_a_string_parameter_needs_no_node_change(context, monkeypatch):
    monkeypatch.setitem(MODEL_CLASSES, 'linear_file', LinearFileModel)
    executor = SingleThreadedExecutor(context=context)
    node = TireForceNode(context=context, namespace='/generic',
                         parameter_overrides=[Parameter('model', value='linear_file')])
    executor.add_node(node)
    probe = Probe(executor, context=context, namespace='/generic',
                  target='/generic/tire_force_node')
    try:
        probe.wait_connected()
        assert probe.get('linear_file.table') == ['stiff.txt']
        (result,) = probe.set_parameters(linear_file__table='stiff.csv')
        assert not result.successful and 'not a .txt file' in result.reason
        assert probe.set_atomically(linear_file__table='soft.txt',
                                    linear_file__stiffness=200.0).successful
        stamp, msg = send_and_wait(probe, 'rear_right', 0.1, 0.2, 3000.0)
        assert_output(msg, (20.0, -40.0, 0.0), 3000.0, stamp, 'rear_right')  # 200 * 0.1
        before = node.counters('rear_right')
        probe.send('rear_right', stamp + 1, 0.75, 0.0, 3000.0)
        assert spin_until(executor, lambda: node.counters('rear_right').model_errors
                          == before.model_errors + 1, 5.0)
        assert 'non-finite' in node.counters('rear_right').last_problem
        stamp, msg = send_and_wait(probe, 'rear_right', -0.1, 0.0, 3000.0)
        assert_output(msg, (-20.0, 0.0, 0.0), 3000.0, stamp, 'rear_right')
        assert len(probe.forces['rear_right/force']) == 2  # none for the failed sample
    finally:
        probe.destroy()
        executor.remove_node(node)
        node.destroy_node()
        executor.shutdown()
