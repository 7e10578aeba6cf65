"""
The pair live: tire_slip_estimator and tire_force_node as processes over localhost DDS.

Fed a recorded drive (steady turn, then braking in it) on /joint_states, /imu and /odom,
the pair's W/force must be the offline path's: tire_force_estimate on the same bag, then
the force node's model from the same params file called directly.
"""

import contextlib
from pathlib import Path
import subprocess
import time

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from node_test_utils import NS, ros_context, spin_until, stop_process
import numpy as np
import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState
from tire_force_node.bag import decode
from tire_force_node.bag.store import BagReader, serialize
from tire_force_node.common.launch_arguments import any_namespace_params
from tire_force_node.common.param_file import model_from_params_file
from tire_force_node.common.share import executable
import vehicle_bag_utils as drive
from visualization_msgs.msg import MarkerArray

pytestmark = pytest.mark.ros
PAIR = Path(drive.__file__).resolve().parents[1] / 'config' / 'vehicle_pair.yaml'
NAMESPACE = '/pair'
RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
DURATION_S = 2.0


def offline_forces(tmp_path, bag, params=PAIR):
    """Return {(wheel, stamp): (Fx, Fy, Fz, Mz)} by tire_force_estimate and the library."""
    out = tmp_path / f'estimated_{Path(bag).name}'
    result = subprocess.run([str(executable('tire_force_estimate')), str(bag), str(out),
                             '--params-file', str(params)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    _, model = model_from_params_file(params, 'tire_force_node')
    forces = {}
    with BagReader(out) as reader:
        for wheel in drive.WHEELS:
            data = decode.read_topics(reader, {f'/{wheel}/{kind}': decode.KINDS[kind]
                                               for kind in ('slip', 'load', 'velocity')})
            slip, load, speed = (data[f'/{wheel}/{kind}']
                                 for kind in ('slip', 'load', 'velocity'))
            assert np.array_equal(slip.stamp, load.stamp)
            fx, fy, mz = model.forces(slip.values['slip_ratio'], slip.values['slip_angle'],
                                      load.values['normal_load'], speed.values['speed'],
                                      slip.values['camber'])
            for i, stamp in enumerate(slip.stamp):
                forces[(wheel, int(stamp))] = (fx[i], fy[i], load.values['normal_load'][i],
                                               mz[i])
    return forces


PAIR_PROCESSES = ('tire_slip_estimator', 'tire_force_node')
PIPELINE = ('tire_force_pipeline',)


class LivePair:
    """The pair's processes in NAMESPACE and a recorder node that feeds and records them."""

    def __init__(self, tmp_path, processes, source=PAIR):
        """Start ``processes`` with the params file ``source``; connect the recorder."""
        self.logs = {name: tmp_path / f'{name}.log' for name in processes}
        # The force node's inputs reliable: under load (another suite beside) a run of the
        # best-effort link from the estimator got 795 of 800 forces, slips or loads lost on
        # the way, which best effort may do; the pairing is what this test checks.
        text = Path(source).read_text()
        assert '    input_reliability: best_effort\n' in text
        source = tmp_path / f'reliable_{Path(source).name}'
        source.write_text(text.replace('    input_reliability: best_effort\n',
                                       '    input_reliability: reliable\n'))
        # As the launch file does: the file's sections for nodes in NAMESPACE.
        params = any_namespace_params(str(source), str(tmp_path))
        self._stack = contextlib.ExitStack()
        self.running = []
        for name, log in self.logs.items():
            with open(log, 'w') as out:
                self.running.append(subprocess.Popen(
                    [str(executable(name)), '--ros-args', '--params-file', params,
                     '-r', f'__ns:={NAMESPACE}'],
                    stdout=out, stderr=subprocess.STDOUT))
        context = self._stack.enter_context(ros_context())
        self.executor = SingleThreadedExecutor(context=context)
        self.node = Node('recorder', namespace=NAMESPACE, context=context)
        self.executor.add_node(self.node)
        self.publishers = {topic: self.node.create_publisher(cls, topic[1:], RELIABLE)
                           for topic, cls in (('/joint_states', JointState), ('/imu', Imu),
                                              ('/odom', Odometry))}
        self.received = []
        self.answered = {}
        self._subscriptions = [self.node.create_subscription(
            WrenchStamped, f'{wheel}/force', lambda msg, w=wheel: self._record(w, msg),
            RELIABLE) for wheel in drive.WHEELS]
        self.markers = []
        self.node.create_subscription(MarkerArray, 'markers', self.markers.append, 10)
        self.clients = {name: self.node.create_client(
            SetParameters, f'{NAMESPACE}/{name}/set_parameters')
            for name in ('tire_slip_estimator', 'tire_force_node')}

    def __enter__(self):
        """Wait until the pair is discovered both ways."""
        assert spin_until(self.executor, lambda: all(
            p.get_subscription_count() > 0 for p in self.publishers.values()) and all(
            s.get_publisher_count() > 0 for s in self._subscriptions) and all(
            c.service_is_ready() for c in self.clients.values()), 30.0), \
            'the pair was not discovered: ' + next(iter(self.logs.values())).read_text()
        time.sleep(1.0)  # discovery the other way round (the pair's own topics)
        return self

    def __exit__(self, *exc):
        """Destroy the recorder, stop the processes."""
        try:
            self.executor.remove_node(self.node)
            self.node.destroy_node()
            self.executor.shutdown()
            self._stack.close()
        finally:
            for process in self.running:
                stop_process(process)

    def _record(self, wheel, msg):
        self.received.append((wheel, msg))
        stamp = msg.header.stamp.sec * NS + msg.header.stamp.nanosec
        self.answered[stamp] = self.answered.get(stamp, 0) + 1

    def feed(self, messages, expected):
        """
        Publish ``messages`` at their recorded timing; wait for ``expected`` more forces.

        Each stamp's IMU and odometry before its joint_states, and a joint_states message
        only once the pair has answered the one before it: so the estimator releases one
        cycle at a time and the force node has taken a cycle's slip before the next cycle's
        load comes, however loaded the machine (it answers a slip with the latest load).
        The estimator's own alignment under any arrival order, and its two-cycle bursts
        with 50 Hz odometry, are test_estimator_node's.
        """
        target = len(self.received) + expected
        order = {'/imu': 0, '/odom': 1, '/joint_states': 2}
        joint_stamps = [m[2] for m in messages if m[0] == '/joint_states']
        first = min(m[2] for m in messages)
        start = time.monotonic()
        for topic, _, stamp, message in sorted(messages, key=lambda m: (m[2], order[m[0]])):
            due = start + (stamp - first) / NS
            while time.monotonic() < due:
                self.executor.spin_once(timeout_sec=max(0.0, due - time.monotonic()))
            if topic == '/joint_states':
                index = joint_stamps.index(stamp)
                if index >= 1:
                    before = joint_stamps[index - 1]
                    spin_until(self.executor, lambda: self.answered.get(before, 0) >= 4,
                               10.0)
            self.publishers[topic].publish(serialize(message))
        if not spin_until(self.executor, lambda: len(self.received) >= target, 30.0):
            unanswered = [index for index, stamp in enumerate(joint_stamps)
                          if self.answered.get(stamp, 0) < 4]
            raise AssertionError(
                f'{len(self.received) - target + expected} of {expected} forces; joint_states '
                f'not answered by all 4 wheels: {unanswered[:10]} of {len(joint_stamps)}; '
                + '; '.join(f'{name}: {log.read_text()[-1500:]}'
                            for name, log in self.logs.items()))

    def set_parameters(self, name, **values):
        """Set parameters of node ``name`` through its SetParameters service (ros2 param set)."""
        request = SetParameters.Request(parameters=[
            Parameter(key.replace('__', '.'), value=value).to_parameter_msg()
            for key, value in values.items()])
        future = self.clients[name].call_async(request)
        assert spin_until(self.executor, future.done, 10.0), f'{name}: no answer'
        for result in future.result().results:
            assert result.successful, result.reason

    def forces(self):
        """Return {(wheel, stamp): (Fx, Fy, Fz, Mz)} of every W/force received."""
        live = {}
        for wheel, msg in self.received:
            stamp = msg.header.stamp.sec * NS + msg.header.stamp.nanosec
            f, t = msg.wrench.force, msg.wrench.torque
            live[(wheel, stamp)] = (f.x, f.y, f.z, t.z)
        return live


def assert_bit_for_bit(live, expected, what):
    """Assert that ``live`` holds exactly the forces ``expected``, to the last bit."""
    assert set(live) == set(expected)
    largest = max(abs(a - b) for key in expected for a, b in zip(live[key], expected[key]))
    print(f'{what} against the offline path: {len(live)} forces, '
          f'largest difference {largest:.3g} N')
    bad = sorted((key, live[key], expected[key]) for key in expected
                 if live[key] != tuple(expected[key]))
    assert not bad, bad[:5]  # bit for bit


@pytest.mark.parametrize('processes', [PAIR_PROCESSES, PIPELINE], ids=['pair', 'pipeline'])
@pytest.mark.parametrize('odom_every', [2, 4], ids=['odom_100Hz', 'odom_50Hz'])
def test_live_pair_gives_the_offline_forces(tmp_path, odom_every, processes):
    messages = drive.drive_messages(duration=DURATION_S, odom_every=odom_every)
    bag = drive.write_messages(tmp_path / 'drive', 'sqlite3', messages)
    expected = offline_forces(tmp_path, bag)
    assert len(expected) == 4 * 200
    with LivePair(tmp_path, processes) as pair:
        pair.feed(messages, len(expected))
    assert_bit_for_bit(pair.forces(), expected, f'live {"+".join(processes)}')


def edited(path, *changes):
    """Write the pair's file with ``changes`` (old line, new line) to ``path``; return it."""
    text = PAIR.read_text()
    for old, new in changes:
        assert f'    {old}\n' in text, old
        text = text.replace(f'    {old}\n', f'    {new}\n')
    path.write_text(text)
    return path


@pytest.mark.parametrize('processes', [PAIR_PROCESSES, PIPELINE], ids=['pair', 'pipeline'])
def test_ros2_param_set_on_either_part_changes_the_forces_as_the_file_would(
        tmp_path, processes):
    # One drive, then the same drive 10 s later after `ros2 param set` of the model on the
    # force part and of a radius on the estimator part: each segment is the offline path
    # with the file it ran under, so the pipeline switches as the two processes do.
    first = drive.drive_messages(duration=0.5, odom_every=2)
    later = drive.drive_messages(duration=0.5, odom_every=2, start_ns=drive.T0 + 10 * NS)
    expected_first = offline_forces(tmp_path, drive.write_messages(
        tmp_path / 'first', 'sqlite3', first))
    expected_later = offline_forces(tmp_path, drive.write_messages(
        tmp_path / 'later', 'sqlite3', later), edited(
            tmp_path / 'changed.yaml', ('model: magic_formula', 'model: dugoff'),
            ('front_left.radius: 0.3', 'front_left.radius: 0.31')))
    assert len(expected_first) == len(expected_later) == 4 * 50
    markers = edited(tmp_path / 'markers.yaml', ('publish_markers: false',
                                                 'publish_markers: true'),
                     ('marker_rate: 10.0', 'marker_rate: 50.0'))
    with LivePair(tmp_path, processes, markers) as pair:
        pair.feed(first, len(expected_first))
        live_first = pair.forces()
        pair.set_parameters('tire_force_node', model='dugoff')
        pair.set_parameters('tire_slip_estimator', front_left__radius=0.31)
        pair.feed(later, len(expected_later))
        last = dict(pair.received)  # each wheel's last force
        assert spin_until(pair.executor, lambda: pair.markers and len(
            pair.markers[-1].markers) == 4 and marker_force(pair.markers[-1], 'rear_left')
            == pytest.approx(force_of(last['rear_left'])), 5.0), 'no arrows of the forces'
        arrows = pair.markers[-1]
    assert_bit_for_bit(live_first, expected_first, f'{"+".join(processes)} before the sets')
    live_later = {key: value for key, value in pair.forces().items() if key in expected_later}
    assert_bit_for_bit(live_later, expected_later, f'{"+".join(processes)} after the sets')
    # A rear wheel is not steered: its arrow is marker_scale * (Fx, Fy) from its contact point.
    for wheel in ('rear_left', 'rear_right'):
        assert marker_force(arrows, wheel) == pytest.approx(force_of(last[wheel]))


def force_of(msg):
    """Return (Fx, Fy) of a W/force message."""
    return (msg.wrench.force.x, msg.wrench.force.y)


def marker_force(markers, wheel, scale=0.0002):
    """Return (Fx, Fy) that ``wheel``'s arrow of a MarkerArray draws (unsteered wheel)."""
    arrow = markers.markers[drive.WHEELS.index(wheel)]
    start, end = arrow.points
    return ((end.x - start.x) / scale, (end.y - start.y) / scale)


@pytest.mark.parametrize('argument, message', [
    ('vehicle.cg_to_front_axle:=5.0', 'vehicle.cg_to_front_axle: 5 m is behind the rear axle'),
    ('vehicle.mass:=1600', 'vehicle.mass'),
    ('front_left.joint_sign:=0', 'front_left.joint_sign'),
])
def test_bad_start_parameters_end_the_estimator_with_one_reason(argument, message):
    result = subprocess.run([str(executable('tire_slip_estimator')), '--ros-args', '-p',
                             argument], capture_output=True, text=True, timeout=60)
    assert result.returncode == 1
    assert 'invalid parameters' in result.stderr and message in result.stderr
