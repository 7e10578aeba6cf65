"""
tire_slip_estimator in this process, fed the standard topics by a second node over DDS.

The expected outputs are the offline tool's (its functions on the same messages written as
a bag): equal to the last bit, whatever order the three topics of one stamp arrive in.
"""

import itertools
import time

from bag_test_utils import write_messages
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import TwistStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from node_test_utils import NS, Probe, ros_context, spin_for, spin_until
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState
from tire_force_node.bag.store import BagReader, serialize
from tire_force_node.car_logs import estimate as offline
from tire_force_node.car_logs.calibrate import nested
from tire_force_node.estimation import build_config
from tire_force_node.estimation.params_file import config_from_params_file
from tire_force_node.node.slip_estimator import SlipEstimator
import vehicle_bag_utils as drive
from visualization_msgs.msg import MarkerArray
import yaml

pytestmark = pytest.mark.ros
RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
# Each test's stamps come later than the last one's: the node keeps about a second of
# samples behind the newest, so older stamps would find them gone.
_STARTS = itertools.count(10 * NS, 10 * NS)
#: The node's start values: a stamp waits for the next IMU and odometry up to max_wait of
#: wall time, and the feeder on a loaded machine can take longer than the default 50 ms.
STARTED = {'max_wait': 0.5}
KINDS = (('load', WrenchStamped), ('velocity', TwistStamped), ('slip', Vector3Stamped))


def next_start():
    return next(_STARTS)


class Feeder:
    """Publishes the three topics (raw CDR of rosbags messages) and records the outputs."""

    def __init__(self, executor, context):
        self.node = Node('feeder', context=context)
        executor.add_node(self.node)
        self.executor = executor
        self.publishers = {topic: self.node.create_publisher(cls, topic.lstrip('/'), RELIABLE)
                           for topic, cls in (('/joint_states', JointState), ('/imu', Imu),
                                              ('/odom', Odometry))}
        self.outputs = {}
        self._subs = []
        for wheel in drive.WHEELS:
            for kind, cls in KINDS:
                received = self.outputs[(wheel, kind)] = []
                self._subs.append(self.node.create_subscription(
                    cls, f'{wheel}/{kind}', received.append, RELIABLE))
        self.markers = []
        self.node.create_subscription(MarkerArray, 'markers', self.markers.append, 10)

    def connected(self):
        return all(p.get_subscription_count() > 0 for p in self.publishers.values()) and \
            all(s.get_publisher_count() > 0 for s in self._subs)

    def send(self, node, messages, order=('/joint_states', '/odom', '/imu')):
        """
        Publish bag messages stamp by stamp, each stamp's topics in ``order``.

        Each stamp's messages go out together; the next stamp once ``node`` has taken them
        (its best-effort input queues must not overflow).
        """
        rank = {topic: i for i, topic in enumerate(order)}
        taken = node.counters
        start = taken.joint_states + taken.imu + taken.odom
        sent = 0
        ordered = sorted(messages, key=lambda m: (m[2], rank[m[0]]))
        for i, (topic, _, stamp, message) in enumerate(ordered):
            self.publishers[topic].publish(serialize(message))
            sent += 1
            if i + 1 == len(ordered) or ordered[i + 1][2] != stamp:
                assert spin_until(self.executor, lambda: taken.joint_states + taken.imu
                                  + taken.odom - start >= sent, 10.0), 'inputs not taken'

    def clear(self):
        for received in self.outputs.values():
            received.clear()

    def count(self, kind='slip'):
        return sum(len(self.outputs[(w, kind)]) for w in drive.WHEELS)


@pytest.fixture(scope='module')
def system():
    with ros_context() as context:
        executor = SingleThreadedExecutor(context=context)
        node = SlipEstimator(context=context, parameter_overrides=[
            Parameter(name, value=value) for name, value in STARTED.items()])
        executor.add_node(node)
        feeder = Feeder(executor, context)
        probe = Probe(executor, context=context, target='/tire_slip_estimator', wheels=(),
                      outputs=[])
        try:
            assert spin_until(executor, lambda: feeder.connected()
                              and probe.set_client.service_is_ready()), 'not discovered'
            yield node, feeder, probe
        finally:
            for other in (feeder.node, node):
                executor.remove_node(other)
                other.destroy_node()
            probe.destroy()
            executor.shutdown()


def offline_run(tmp_path, messages, config):
    """Return (joints, chosen, result, usable, inputs) of tire_force_estimate on ``messages``."""
    bag = write_messages(tmp_path / 'bag', 'sqlite3', messages)
    with BagReader(bag) as reader:
        joints, imu, odom = offline.read_inputs(
            reader, {'joint_states': '/joint_states', 'imu': '/imu', 'odom': '/odom'}, config)
    return (joints, *offline.estimate_all(config, joints, imu, odom, offline.Summary()))


def offline_outputs(tmp_path, messages, config):
    """Return {(wheel, kind): [(stamp, values)]} as tire_force_estimate computes them."""
    joints, chosen, result, usable, _ = offline_run(tmp_path, messages, config)
    expected = {}
    for row, index in enumerate(chosen):
        stamp = joints.stream.stamps[index]
        for w, wheel in enumerate(config.wheels):
            if usable[row, w]:
                expected.setdefault((wheel, 'slip'), []).append((stamp, (
                    result.slip_ratio[row, w], result.slip_angle[row, w],
                    result.camber[row, w])))
                expected.setdefault((wheel, 'load'), []).append(
                    (stamp, (result.normal_load[row, w],)))
                expected.setdefault((wheel, 'velocity'), []).append(
                    (stamp, (result.speed[row, w],)))
    return expected


def live_values(msg, kind):
    stamp = msg.header.stamp.sec * NS + msg.header.stamp.nanosec
    if kind == 'slip':
        return stamp, (msg.vector.x, msg.vector.y, msg.vector.z)
    if kind == 'load':
        return stamp, (msg.wrench.force.z,)
    return stamp, (msg.twist.linear.x,)


@pytest.mark.parametrize('order', [('/joint_states', '/odom', '/imu'),
                                   ('/imu', '/odom', '/joint_states')])
def test_outputs_equal_the_offline_path_bit_for_bit(system, tmp_path, order):
    node, feeder, _ = system
    assert_live_equals_offline(node, feeder, tmp_path, node.config, order)


def assert_live_equals_offline(node, feeder, tmp_path, config, order=None):
    """Send 1.5 s of the drive; assert the node's outputs are the offline ones of ``config``."""
    feeder.clear()
    messages = drive.drive_messages(duration=1.5, start_ns=next_start())
    # Equal to the offline path GIVEN every sample: a joint_states stamp without odometry
    # of its own (50 Hz odometry) waits for the next stamp's, which the feeder sends once
    # this stamp is taken; under load that round trip can exceed a short max_wait, and a
    # stamp decided by max_wait is the live node's degraded answer, not the offline one.
    # So the longest max_wait: only the last stamp may wait it out.
    waited_out, default = node.counters.waited_out, node.config['max_wait']
    assert node.set_parameters([Parameter('max_wait', value=1.0)])[0].successful
    try:
        feeder.send(node, messages, *([order] if order else []))
        expected = offline_outputs(tmp_path, messages, config)
        # The last stamp waits max_wait for odometry after it, then is held as offline.
        assert spin_until(feeder.executor, lambda: feeder.count() >= 4 * 150, 20.0)
        spin_for(feeder.executor, 0.1)
    finally:
        node.set_parameters([Parameter('max_wait', value=default)])
    assert node.counters.waited_out - waited_out <= 1, node.counters.last_problem
    for key, values in expected.items():
        got = [live_values(msg, key[1]) for msg in feeder.outputs[key]]
        assert got == values, key
        assert all(msg.header.frame_id == key[0] for msg in feeder.outputs[key])
    return expected


#: What tire_force_calibrate writes (its keys), at values that change every output.
CALIBRATION = {'front_left.steering_scale': 0.9, 'front_left.steering_offset': 0.004,
               'front_right.steering_scale': 1.1, 'front_right.steering_offset': -0.003,
               'rear_left.radius': 0.301, 'odom.yaw_offset': 0.02,
               'odom.lateral_velocity_offset': 0.05, 'imu.gyro_bias_z': 0.004}


def test_the_calibration_keys_are_read_alike_by_the_node_and_the_offline_tool(
        system, tmp_path):
    node, feeder, probe = system
    params = tmp_path / 'calibrated.yaml'
    params.write_text(yaml.safe_dump({'tire_slip_estimator': {'ros__parameters': nested(
        {**build_config(STARTED).values, **CALIBRATION})}}))
    from_file, ignored = config_from_params_file(params)
    assert ignored == []
    result = probe.set_atomically(**{k.replace('.', '__'): v for k, v in CALIBRATION.items()})
    assert result.successful, result.reason
    try:
        assert dict(node.config.values) == dict(from_file.values)
        calibrated = assert_live_equals_offline(node, feeder, tmp_path / 'a', from_file)
    finally:
        defaults = build_config(STARTED)
        assert probe.set_atomically(**{k.replace('.', '__'): defaults[k]
                                       for k in CALIBRATION}).successful
    assert node.config.values == build_config(STARTED).values
    plain = offline_outputs(tmp_path / 'b', drive.drive_messages(duration=1.5),
                            build_config(STARTED))
    for key in (('front_left', 'slip'), ('front_right', 'slip'), ('rear_left', 'slip')):
        # Each key moved its wheel's slips (the stamps differ; compare the values).
        assert [v for _, v in calibrated[key]] != [v for _, v in plain[key]], key


def test_mounting_filter_and_observer_give_the_offline_numbers_bit_for_bit(system, tmp_path):
    # The stateful steps (the lever arm's w', the attitude filter, the observer) run in the
    # estimation room's BodyMotion for both: a new parameter set starts it afresh, as the
    # offline tool starts a bag.
    node, feeder, probe = system
    result = probe.set_atomically(
        imu__x=0.5, imu__z=0.3, imu__yaw=0.05, attitude_source='filter',
        lateral_velocity_source='observer', vehicle__front_cornering_stiffness=90000.0,
        vehicle__rear_cornering_stiffness=80000.0)
    assert result.successful, result.reason
    try:
        feeder.clear()
        messages = drive.drive_messages(duration=1.0, start_ns=next_start())
        feeder.send(node, messages)
        expected = offline_outputs(tmp_path, messages, node.config)
        assert spin_until(feeder.executor, lambda: feeder.count() >= 4 * 100, 20.0)
        spin_for(feeder.executor, 0.1)
        for key, values in expected.items():
            assert [live_values(msg, key[1]) for msg in feeder.outputs[key]] == values, key
        (tmp_path / 'plain').mkdir()
        plain = offline_outputs(tmp_path / 'plain', messages, build_config({}))
        assert plain[('front_left', 'slip')] != expected[('front_left', 'slip')]
    finally:
        result = probe.set_atomically(
            imu__x=0.0, imu__z=0.0, imu__yaw=0.0, attitude_source='auto',
            lateral_velocity_source='odom', vehicle__front_cornering_stiffness=0.0,
            vehicle__rear_cornering_stiffness=0.0)
        assert result.successful, result.reason


def test_latest_odometry_is_not_waited_for_and_gives_the_offline_numbers(system, tmp_path):
    # 50 Hz odometry, sent before the joint_states of its stamp: with 'latest' no stamp
    # waits for the next odometry sample, and the offline rule holds the one before.
    node, feeder, probe = system
    waited_out = node.counters.waited_out
    assert probe.set_atomically(odom_alignment='latest').successful
    try:
        assert node.config['odom_alignment'] == 'latest'
        latest = assert_live_equals_offline(node, feeder, tmp_path / 'a', node.config,
                                            ('/odom', '/imu', '/joint_states'))
        assert node.counters.waited_out == waited_out  # not even the last stamp waited
    finally:
        assert probe.set_atomically(odom_alignment='interpolate').successful
    interpolated = offline_outputs(tmp_path / 'b', drive.drive_messages(duration=1.5),
                                   node.config)
    # The rule changed the numbers (held, not interpolated, odometry at every other stamp).
    assert [v for _, v in latest[('front_left', 'slip')]] != \
        [v for _, v in interpolated[('front_left', 'slip')]]


def test_an_orientation_that_is_no_unit_quaternion_is_counted_and_not_used(system):
    node, feeder, _ = system
    feeder.clear()
    before = node.counters.rejected
    messages = drive.drive_messages(duration=0.02, start_ns=next_start())
    imu = [m for topic, _, _, m in messages if topic == '/imu'][0]
    imu.orientation.w = 0.5
    feeder.publishers['/imu'].publish(serialize(imu))
    assert spin_until(feeder.executor, lambda: node.counters.rejected > before, 5.0)
    assert 'orientation is not a unit quaternion (norm 0.5)' in node.counters.last_problem
    spin_for(feeder.executor, 0.2)
    assert feeder.count() == 0   # nothing published from it (no joint_states sent either)


def test_stale_odometry_and_missing_joints_are_counted_and_diagnosed(system):
    node, feeder, probe = system
    feeder.clear()
    before = node.counters.snapshot()
    messages = drive.drive_messages(duration=1.0, skip_odom=[(0.3, 0.6)], missing=[5],
                                    start_ns=next_start())
    feeder.send(node, messages)
    assert spin_until(feeder.executor, lambda: len(feeder.outputs[('front_left', 'slip')])
                      >= 79, 20.0)
    spin_for(feeder.executor, 0.1)
    counters = node.counters
    assert counters.stale_odom - before.stale_odom == 21
    assert counters.missing_joints - before.missing_joints == 1
    assert len(feeder.outputs[('front_left', 'slip')]) == 79
    assert len(feeder.outputs[('front_right', 'slip')]) == 78
    probe.diagnostics.clear()
    assert spin_until(feeder.executor, lambda: probe.diagnostics, 5.0)
    (status,) = probe.diagnostics[-1].status
    assert status.level in (DiagnosticStatus.WARN, DiagnosticStatus.ERROR)
    values = {kv.key: kv.value for kv in status.values}
    assert int(values['stale_odom']) == counters.stale_odom
    assert 'front_right_wheel_joint' in counters.last_problem or \
        'odom' in counters.last_problem


def test_unstamped_messages_are_rejected_not_used(system):
    node, feeder, _ = system
    before = node.counters.rejected
    messages = drive.drive_messages(duration=0.02, start_ns=next_start())
    topic, _, _, msg = messages[0]
    msg.header.stamp.sec = msg.header.stamp.nanosec = 0
    feeder.publishers[topic].publish(serialize(msg))
    assert spin_until(feeder.executor, lambda: node.counters.rejected > before, 5.0)
    assert 'header stamp is zero' in node.counters.last_problem


def test_geometry_changes_atomically_and_bad_sets_keep_the_old_config(system):
    node, _, probe = system
    old = node.config
    (result,) = probe.set_parameters(vehicle__cg_to_front_axle=3.5)
    assert not result.successful and 'behind the rear axle' in result.reason
    assert node.config is old
    result = probe.set_atomically(vehicle__mass=1200.0, vehicle__cg_to_front_axle=1.35,
                                  vehicle__front_roll_share=0.5)
    assert result.successful, result.reason
    assert node.config['vehicle.mass'] == 1200.0 and node.config.x[2] == pytest.approx(-1.35)
    (result,) = probe.set_parameters(wheels=['a', 'b', 'c', 'd'])
    assert not result.successful
    result = probe.set_atomically(vehicle__mass=1600.0, vehicle__cg_to_front_axle=1.2,
                                  vehicle__front_roll_share=1.2 / 2.7)
    assert result.successful
    assert node.config.values == build_config(STARTED).values


def test_force_arrows_at_the_contact_points():
    with ros_context() as context:
        executor = SingleThreadedExecutor(context=context)
        node = SlipEstimator(context=context, namespace='/arrows', parameter_overrides=[
            Parameter('publish_markers', value=True), Parameter('marker_rate', value=50.0)])
        executor.add_node(node)
        feeder = Node('forces', namespace='/arrows', context=context)
        executor.add_node(feeder)
        markers = []
        feeder.create_subscription(MarkerArray, 'markers', markers.append, 10)
        force = feeder.create_publisher(WrenchStamped, 'front_left/force', RELIABLE)
        try:
            assert spin_until(executor, lambda: force.get_subscription_count() > 0)
            msg = WrenchStamped()
            msg.wrench.force.x, msg.wrench.force.y = 1000.0, -2000.0
            force.publish(msg)
            assert spin_until(executor, lambda: markers and markers[-1].markers, 10.0)
            (arrow,) = markers[-1].markers
            assert arrow.header.frame_id == 'base_link' and arrow.ns == 'tire_forces'
            start, end = arrow.points
            # No joint_states yet: steering 0; 0.2 mm/N: (0.2, -0.4) m from (1.2, 0.8).
            assert (start.x, start.y, start.z) == (1.2, 0.8, 0.0)
            assert (end.x, end.y) == pytest.approx((1.4, 0.4))
        finally:
            for other in (feeder, node):
                executor.remove_node(other)
                other.destroy_node()
            executor.shutdown()


def test_a_backlog_of_imu_samples_is_taken_before_joint_states_are_decided(system, tmp_path):
    # The executor takes one message per subscription per wait round, and the IMU comes at
    # twice the joint_states rate: on a busy machine its samples queued up behind, and
    # joint_states found them "late" (waited out, then stale). A backlog sent before the
    # node spins, with max_wait 0 (no slack at all), must give the offline outputs.
    node, feeder, probe = system
    (result,) = probe.set_parameters(max_wait=0.0)
    assert result.successful
    try:
        feeder.clear()
        before = node.counters.snapshot()
        messages = drive.drive_messages(duration=0.2, start_ns=next_start())
        for topic, _, _, message in messages:  # 40 IMU, 20 joint_states, 10 odometry
            feeder.publishers[topic].publish(serialize(message))
        time.sleep(0.5)  # all in the node's reader queues, none taken yet
        assert spin_until(feeder.executor,
                          lambda: node.counters.joint_states - before.joint_states == 20)
        expected = offline_outputs(tmp_path, messages, node.config)
        assert sum(len(values) for values in expected.values()) == 12 * 20
        # The node has answered; its 240 outputs still have to reach the feeder's callbacks,
        # which on a busy machine takes more than a fixed 0.1 s (4 suites on 2 cores: 4 of
        # 20 not yet taken). Then a while longer, for any output too many.
        assert spin_until(feeder.executor, lambda: all(
            len(feeder.outputs[key]) >= len(values) for key, values in expected.items()))
        spin_for(feeder.executor, 0.1)
        # Only the last joint_states has no odometry after it: held, as offline.
        assert (node.counters.held - before.held, node.counters.joint_states
                - before.joint_states, node.counters.imu - before.imu) == (1, 20, 40)
        for key, values in expected.items():
            assert [live_values(msg, key[1]) for msg in feeder.outputs[key]] == values, key
    finally:
        probe.set_parameters(max_wait=0.05)


def test_a_looped_bag_restarts_the_estimate(system, tmp_path):
    node, feeder, _ = system
    start = next_start()
    first = drive.drive_messages(duration=0.5, start_ns=start + 5 * NS)
    feeder.send(node, first)
    assert spin_until(feeder.executor, lambda: feeder.count() >= 4 * 50, 20.0)
    spin_for(feeder.executor, 0.2)  # the last one waits max_wait for odometry after it
    before = node.counters.snapshot()
    feeder.clear()
    # The same drive again, 5 s earlier (a looped bag), with 3 joint_states the stack never
    # published (a gap in the stamps, none in the writer's numbers: none lost on the way).
    again = drive.drive_messages(duration=0.5, start_ns=start)
    joint_stamps = [stamp for topic, _, stamp, _ in again if topic == '/joint_states']
    lost = set(joint_stamps[10:13])
    feeder.send(node, [m for m in again if not (m[0] == '/joint_states' and m[2] in lost)])
    assert spin_until(feeder.executor, lambda: feeder.count() >= 4 * 47, 20.0)
    spin_for(feeder.executor, 0.1)
    after = node.counters
    assert (after.time_jumps - before.time_jumps,
            after.missed_joint_states - before.missed_joint_states) == (1, 0)
    expected = offline_outputs(tmp_path, again, node.config)
    for key, values in expected.items():
        got = [live_values(msg, key[1]) for msg in feeder.outputs[key]]
        assert got == [v for v in values if v[0] not in lost], key


def test_joint_states_lost_in_a_full_input_queue_are_counted_exactly(system):
    # 150 joint_states while the node does not run (a stalled process), stamped at no
    # steady rate (send times of a busy stack): its best-effort queue keeps the last 100
    # (INPUT_DEPTH); the 50 it never saw are counted from the writer's numbers.
    node, feeder, _ = system
    before = node.counters.snapshot()
    stamp = next_start()
    messages = drive.drive_messages(duration=1.5, start_ns=stamp)
    joint_states = [m for topic, _, _, m in messages if topic == '/joint_states']
    assert len(joint_states) == 150
    for index, message in enumerate(joint_states):
        stamp += (3 + 29 * index % 23) * 1_000_000  # 3 to 25 ms apart
        message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp, NS)
        feeder.publishers['/joint_states'].publish(serialize(message))
    time.sleep(0.5)  # in the node's reader queue, none taken
    assert spin_until(feeder.executor,
                      lambda: node.counters.joint_states - before.joint_states == 100)
    spin_for(feeder.executor, 0.7)  # no IMU: each waits out max_wait, none answered
    after = node.counters
    assert (after.joint_states - before.joint_states,
            after.missed_joint_states - before.missed_joint_states) == (100, 50)


def test_a_looped_bag_restarts_the_stateful_steps_too(system, tmp_path):
    # The lever arm's w', the attitude filter and the observer step by the time since the
    # message before: after a jump back that is negative, so unless they start afresh they
    # stand still (a step of dt <= 0 changes nothing) until the new time passes the old.
    # The loop must be answered as tire_force_estimate answers a bag of the loop alone.
    node, feeder, probe = system
    result = probe.set_atomically(
        imu__x=0.5, imu__z=0.3, attitude_source='filter', lateral_velocity_source='observer',
        vehicle__front_cornering_stiffness=90000.0, vehicle__rear_cornering_stiffness=80000.0)
    assert result.successful, result.reason
    try:
        start = next_start()
        feeder.send(node, drive.drive_messages(duration=0.5, start_ns=start + 5 * NS))
        assert spin_until(feeder.executor, lambda: feeder.count() >= 4 * 50, 20.0)
        spin_for(feeder.executor, 0.2)  # the last one waits max_wait for odometry after it
        jumps = node.counters.time_jumps
        feeder.clear()
        again = drive.drive_messages(duration=1.0, start_ns=start)
        feeder.send(node, again)
        assert spin_until(feeder.executor, lambda: feeder.count() >= 4 * 100, 20.0)
        spin_for(feeder.executor, 0.1)
        assert node.counters.time_jumps == jumps + 1
        expected = offline_outputs(tmp_path, again, node.config)
        for key, values in expected.items():
            assert [live_values(msg, key[1]) for msg in feeder.outputs[key]] == values, key
    finally:
        result = probe.set_atomically(
            imu__x=0.0, imu__z=0.0, attitude_source='auto', lateral_velocity_source='odom',
            vehicle__front_cornering_stiffness=0.0, vehicle__rear_cornering_stiffness=0.0)
        assert result.successful, result.reason
