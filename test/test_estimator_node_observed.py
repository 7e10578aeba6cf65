"""
The live estimator (and the pipeline) publishes the observed forces of tire_force_estimate.

A real rclpy node over localhost DDS takes a drive whose yaw rate swings and whose rear
wheels report their torque as effort; its ``vehicle``, ``front_axle``, ``rear_axle`` and
``W/observed_force`` are compared with the offline tool's on the same messages. The live
differentiator is causal, the offline one centred, over the same ``observed_force.window``
samples: the live value at a stamp is the offline value of (n - 1)/2 stamps before,
exactly (the same samples, the same code), and at the same stamp it differs by at most what
the force moves in that lag.
"""

import itertools
import math
import time

from node_test_utils import NS, Probe, ros_context, spin_for, spin_until
import numpy as np
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from test_estimator_node import Feeder, live_values, offline_run
from tire_force_node.bag.store import serialize
from tire_force_node.car_logs import estimate as offline
from tire_force_node.messages.observed import observed_wrenches
from tire_force_node.node.pipeline import make_pipeline
from tire_force_node.node.slip_estimator import SlipEstimator
import vehicle_bag_utils as drive

pytestmark = pytest.mark.ros
WINDOW = 11
HALF = (WINDOW - 1) // 2
#: Yaw inertia known, rear wheels' effort a torque; the front wheels' not (not observed).
STARTED = {'max_wait': 1.0, 'vehicle.yaw_inertia': 2700.0, 'observed_force.window': WINDOW,
           'rear_left.inertia': 1.2, 'rear_left.effort_is_torque': True,
           'rear_right.inertia': 1.2, 'rear_right.effort_is_torque': True}
PUBLISHED = ('vehicle', 'front_axle', 'rear_axle', 'rear_left', 'rear_right')
NOT_PUBLISHED = ('front_left', 'front_right')
TOPICS = [f'/{name}/observed_force' for name in PUBLISHED + NOT_PUBLISHED]
_STARTS = itertools.count(1000 * NS, 10 * NS)


def observed_drive(start_ns, duration=1.5):
    """Return the drive's messages with a swinging yaw rate and the rear wheels' torques."""
    messages = drive.drive_messages(duration=duration, start_ns=start_ns)
    for topic, _, stamp, msg in messages:
        t = (stamp - start_ns) / NS
        if topic == '/imu':
            msg.angular_velocity.z = drive.YAW_RATE + 0.1 * math.sin(2.0 * math.pi * t)
        elif topic == '/joint_states':
            torque = 80.0 + 60.0 * math.sin(3.0 * math.pi * t)
            msg.effort = np.array([0.0, 0.0, torque, -0.5 * torque, 0.0, 0.0])
    return messages


@pytest.fixture(scope='module', params=['estimator', 'pipeline'])
def system(request):
    with ros_context() as context:
        executor = SingleThreadedExecutor(context=context)
        build = SlipEstimator if request.param == 'estimator' else make_pipeline
        node = build(context=context, parameter_overrides=[
            Parameter(name, value=value) for name, value in STARTED.items()])
        nodes = [node, *getattr(node, 'companions', ())]
        for each in nodes:
            executor.add_node(each)
        feeder = Feeder(executor, context)
        probe = Probe(executor, context=context, target='/tire_slip_estimator', wheels=(),
                      outputs=TOPICS[:len(PUBLISHED)])
        for topic in TOPICS[len(PUBLISHED):]:
            probe.subscribe(topic)
        try:
            assert spin_until(executor, lambda: feeder.connected()
                              and probe.set_client.service_is_ready()
                              and all(probe.node.count_publishers(t) for t in
                                      TOPICS[:len(PUBLISHED)])), 'not discovered'
            yield node, feeder, probe
        finally:
            executor.remove_node(feeder.node)
            feeder.node.destroy_node()
            probe.destroy()
            for each in nodes:
                executor.remove_node(each)
            node.destroy_node()
            executor.shutdown()


def offline_observed(tmp_path, messages, config):
    """Return {name: [(stamp, (Fx, Fy, Fz, Mz))]} as tire_force_estimate writes them."""
    joints, chosen, result, usable, inputs = offline_run(tmp_path, messages, config)
    observed = offline.observe_all(config, joints, chosen, result, inputs, usable)
    expected = {}
    for row, index in enumerate(chosen):
        for name, frame, values in observed_wrenches(config['marker_frame'], config.wheels,
                                                     *observed.at(row)):
            expected.setdefault(name, []).append((joints.stream.stamps[index], frame, values))
    return expected


def live(probe, name):
    return [(msg.header.stamp.sec * NS + msg.header.stamp.nanosec, msg.header.frame_id,
             (msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z, msg.wrench.torque.z))
            for msg in probe.forces[f'/{name}/observed_force']]


def send(node, feeder, probe, messages):
    """Restart the node's observers (a parameter set), send ``messages``, wait for the outputs."""
    assert node.set_parameters([Parameter('max_wait', value=1.0)])[0].successful
    probe.clear()
    feeder.send(node, messages)
    stamps = sum(topic == '/joint_states' for topic, *_ in messages)
    assert spin_until(feeder.executor, lambda: len(probe.forces['/vehicle/observed_force'])
                      >= stamps - WINDOW + 1, 20.0)
    spin_for(feeder.executor, 0.1)


def test_live_observed_forces_are_the_offline_ones_half_a_window_back(system, tmp_path):
    node, feeder, probe = system
    messages = observed_drive(next(_STARTS))
    send(node, feeder, probe, messages)
    expected = offline_observed(tmp_path, messages, node.config)
    stamps = [stamp for topic, _, stamp, _ in messages if topic == '/joint_states']
    for name in PUBLISHED:
        got, want = live(probe, name), expected[name]
        # The first window - 1 stamps have no live value; every later stamp has one.
        assert [g[0] for g in got] == stamps[WINDOW - 1:], name
        offline_by_stamp = {stamp: (frame, values) for stamp, frame, values in want}
        # The same samples, the same equations: exact, the offline one HALF stamps back.
        for (stamp, frame, values), earlier in zip(got, stamps[WINDOW - 1 - HALF:]):
            assert (frame, values) == offline_by_stamp[earlier], (name, stamp)
        # Against the same stamp: within the HALF steps' movement of the offline force.
        series = np.array([values for _, _, values in want])
        step = np.max(np.abs(np.diff(series, axis=0)), axis=0)
        # (The offline tool has no value for the last HALF stamps: its window is centred.)
        both = [(values, offline_by_stamp[stamp][1]) for stamp, _, values in got
                if stamp in offline_by_stamp]
        assert len(both) == len(got) - HALF, name
        lagged, same = (np.array(side) for side in zip(*both))
        assert np.all(np.abs(lagged - same) <= HALF * step + 1e-9), name
        assert np.all(np.isfinite(lagged)), name
        print(f'{name}: live - offline at the same stamp, largest |dF|: '
              f'{np.max(np.abs(lagged - same), axis=0).round(1)} N (N m)')
    assert len(live(probe, 'front_axle')) > 100 and \
        np.ptp([v[1] for *_, v in live(probe, 'front_axle')]) > 100.0  # the yaw swing shows
    for name in NOT_PUBLISHED:
        assert not probe.forces[f'/{name}/observed_force'], name
        assert probe.node.count_publishers(f'/{name}/observed_force') == 0, name


def test_a_missing_yaw_inertia_stops_the_axle_forces_and_is_said_once(system, tmp_path):
    node, feeder, probe = system
    try:
        assert node.set_parameters([Parameter('vehicle.yaw_inertia', value=0.0)])[0].successful
        assert node.counters.unobserved.startswith(
            'no front_axle/rear_axle observed_force: vehicle.yaw_inertia is 0 (unknown)')
        send(node, feeder, probe, observed_drive(next(_STARTS), duration=0.4))
        assert not probe.forces['/front_axle/observed_force']
        assert not probe.forces['/rear_axle/observed_force']
        vehicle = live(probe, 'vehicle')
        assert vehicle and all(values[3] == 0.0 for *_, values in vehicle)  # no I_z r'
        assert live(probe, 'rear_left')
        probe.diagnostics.clear()

        def estimator_status():  # the pipeline's force node reports on /diagnostics too
            return [status for array in probe.diagnostics for status in array.status
                    if status.name == 'tire_slip_estimator']
        assert spin_until(feeder.executor, estimator_status, 5.0)
        values = {kv.key: kv.value for kv in estimator_status()[-1].values}
        assert values['observed_force'] == node.counters.unobserved
    finally:
        node.set_parameters([Parameter('vehicle.yaw_inertia', value=2700.0)])
    assert 'yaw_inertia' not in node.counters.unobserved


def test_observed_forces_switched_off_are_not_published_and_the_rest_is(system):
    node, feeder, probe = system
    try:
        assert node.set_parameters([Parameter('publish_observed_forces', value=False)])[0] \
            .successful
        assert node.counters.unobserved == 'none published (publish_observed_forces is false)'
        cycles = node.counters.cycles
        assert node.set_parameters([Parameter('max_wait', value=1.0)])[0].successful
        probe.clear()
        messages = observed_drive(next(_STARTS), duration=0.4)
        feeder.send(node, messages)
        stamps = sum(topic == '/joint_states' for topic, *_ in messages)
        # The estimate goes on (only the last stamp may still wait for odometry after it).
        assert spin_until(feeder.executor, lambda: node.counters.cycles >= cycles + stamps - 1,
                          20.0)
        spin_for(feeder.executor, 0.2)
        for topic in ('/front_axle/observed_force', '/rear_axle/observed_force'):
            assert not probe.forces[topic], topic
        assert not live(probe, 'vehicle') and not live(probe, 'rear_left')
    finally:
        node.set_parameters([Parameter('publish_observed_forces', value=True)])
    assert node.counters.unobserved != 'none published (publish_observed_forces is false)'


def relative(messages, start_ns):
    """Return [(stamp - start_ns, frame_id, values)] of recorded WrenchStamped messages."""
    return [(msg.header.stamp.sec * NS + msg.header.stamp.nanosec - start_ns,
             msg.header.frame_id, (msg.wrench.force.x, msg.wrench.force.y,
                                   msg.wrench.force.z, msg.wrench.torque.z))
            for msg in messages]


def test_a_backlog_is_answered_as_one_block_with_the_numbers_of_one_cycle_at_a_time(system):
    # A process that has fallen behind takes every joint_states waiting and answers them as
    # one block: one estimate, one observer run, one force evaluation (the pipeline). The
    # same drive (the same values, stamps shifted) answered one cycle at a time must give
    # the same numbers, every output, to the last bit.
    node, feeder, probe = system
    forces = [f'/{wheel}/force' for wheel in drive.WHEELS]
    for topic in forces:
        if topic not in probe.forces:
            probe.subscribe(topic)
    outputs = [f'/{name}/observed_force' for name in PUBLISHED]
    if getattr(node, 'companions', ()):  # the pipeline: its forces too
        outputs += forces
    runs = []
    for backlog in (False, True):
        start = next(_STARTS)
        messages = observed_drive(start, duration=0.4)  # 40 joint_states, 80 IMU, 20 odom
        assert node.set_parameters([Parameter('max_wait', value=1.0)])[0].successful
        probe.clear()
        feeder.clear()
        if backlog:
            cycles = node.counters.cycles
            for topic, _, _, message in messages:  # all waiting before the node runs
                feeder.publishers[topic].publish(serialize(message))
            time.sleep(0.5)
            assert spin_until(feeder.executor, lambda: node.counters.cycles > cycles, 10.0)
            assert node.counters.cycles - cycles >= 30  # a block, not cycle by cycle
        else:
            feeder.send(node, messages)
        assert spin_until(feeder.executor,
                          lambda: len(probe.forces['/vehicle/observed_force']) >= 40 - WINDOW,
                          20.0)
        spin_for(feeder.executor, 1.2)  # the last one waits max_wait for odometry after it
        runs.append(({topic: relative(probe.forces[topic], start) for topic in outputs},
                     {key: [(stamp - start, values) for stamp, values in
                            (live_values(msg, key[1]) for msg in received)]
                      for key, received in feeder.outputs.items()}))
    one_at_a_time, block = runs
    assert all(one_at_a_time[0][topic] for topic in outputs)
    assert one_at_a_time == block
