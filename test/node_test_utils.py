"""Helpers of the node tests: input messages, a probe node, bounded spinning, cleanup."""

import contextlib
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistStamped, Vector3Stamped, WrenchStamped
import pytest
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.srv import GetParameters, SetParameters, SetParametersAtomically
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from tire_force_node.common.share import executable

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'tire_force_node.yaml'
EXECUTABLE = executable('tire_force_node')
WHEELS = ('front_left', 'front_right', 'rear_left', 'rear_right')
NS = 1_000_000_000
#: Generous bound for DDS discovery and service answers on a loaded 2-core machine, s.
DISCOVERY_S = 20.0


def slip_msg(stamp_ns, kappa, alpha, camber=0.0, sec=None):
    """Return a slip Vector3Stamped; ``sec`` overrides the stamp's seconds (negative)."""
    msg = Vector3Stamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, NS)
    if sec is not None:
        msg.header.stamp.sec = sec
    msg.vector.x, msg.vector.y, msg.vector.z = float(kappa), float(alpha), float(camber)
    return msg


def load_msg(stamp_ns, fz):
    """Return a load WrenchStamped with wrench.force.z = fz (N)."""
    msg = WrenchStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, NS)
    msg.wrench.force.z = float(fz)
    msg.wrench.force.x = 123.0  # ignored by the node
    return msg


def velocity_msg(stamp_ns, speed):
    """Return a TwistStamped with twist.linear.x = speed (m/s)."""
    msg = TwistStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, NS)
    msg.twist.linear.x = float(speed)
    return msg


def spin_until(executor, predicate, timeout_s=DISCOVERY_S):
    """Spin until ``predicate()`` is true or ``timeout_s`` passed; return the predicate."""
    deadline = time.monotonic() + timeout_s
    while not predicate() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.02)
    return predicate()


def spin_for(executor, duration_s):
    """Spin for ``duration_s`` seconds."""
    deadline = time.monotonic() + duration_s
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.02)


class Probe:
    """
    A separate node that talks to a tire_force_node like a user would.

    Publishes the inputs of every wheel (reliable), records every ``W/force`` and
    ``/diagnostics`` message, and calls the node's parameter services.
    """

    def __init__(self, executor, context=None, namespace='', target='/tire_force_node',
                 wheels=WHEELS, outputs=None, extra_outputs=()):
        """
        Create the probe node in ``namespace`` for the node named ``target``.

        ``outputs``: the force topics to record and wait for (default: ``W/force`` of every
        wheel); ``extra_outputs``: model names whose ``W/force/<model>`` are recorded too.
        """
        self.node = Node('probe', namespace=namespace, context=context)
        self.executor = executor
        executor.add_node(self.node)
        reliable = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        self.slip, self.load, self.velocity, self.forces = {}, {}, {}, {}
        self._force_subs = []
        for wheel in wheels:
            self.slip[wheel] = self.node.create_publisher(Vector3Stamped, f'{wheel}/slip',
                                                          reliable)
            self.load[wheel] = self.node.create_publisher(WrenchStamped, f'{wheel}/load',
                                                          reliable)
            self.velocity[wheel] = self.node.create_publisher(TwistStamped,
                                                              f'{wheel}/velocity', reliable)
            for model in extra_outputs:
                self.subscribe(f'{wheel}/force/{model}')
        for topic in [f'{w}/force' for w in wheels] if outputs is None else outputs:
            self._force_subs.append(self.subscribe(topic))
        self.diagnostics = []
        self._diagnostics_sub = self.node.create_subscription(
            DiagnosticArray, '/diagnostics', self.diagnostics.append, 10)
        self.set_client = self.node.create_client(SetParameters, f'{target}/set_parameters')
        self.atomic_client = self.node.create_client(
            SetParametersAtomically, f'{target}/set_parameters_atomically')
        self.get_client = self.node.create_client(GetParameters, f'{target}/get_parameters')

    def subscribe(self, topic):
        """Record every WrenchStamped on ``topic`` in ``self.forces[topic]``; return the sub."""
        self.forces[topic] = []
        return self.node.create_subscription(
            WrenchStamped, topic, self.forces[topic].append,
            QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))

    def wait_connected(self, wheels=WHEELS):
        """Wait until the node's subscriptions, publishers and services are all matched."""
        def connected():
            return (all(self.slip[w].get_subscription_count() > 0
                        and self.load[w].get_subscription_count() > 0
                        and self.velocity[w].get_subscription_count() > 0 for w in wheels)
                    and all(s.get_publisher_count() > 0 for s in self._force_subs)
                    and self.set_client.service_is_ready()
                    and self.atomic_client.service_is_ready()
                    and self.get_client.service_is_ready())
        assert spin_until(self.executor, connected), 'tire_force_node not discovered'

    def clear(self):
        """Forget the recorded outputs and diagnostics."""
        for messages in self.forces.values():
            messages.clear()
        self.diagnostics.clear()

    def send(self, wheel, stamp_ns, kappa, alpha, fz, camber=0.0):
        """Publish a load and then a slip message for ``wheel`` with one stamp."""
        self.load[wheel].publish(load_msg(stamp_ns, fz))
        self.slip[wheel].publish(slip_msg(stamp_ns, kappa, alpha, camber))

    def wait_outputs(self, topic, count, timeout_s=10.0):
        """Spin until ``topic`` has at least ``count`` outputs; return them."""
        spin_until(self.executor, lambda: len(self.forces[topic]) >= count, timeout_s)
        return self.forces[topic]

    def call(self, client, request):
        """Call a service and return the response (bounded wait)."""
        future = client.call_async(request)
        assert spin_until(self.executor, future.done), f'no answer from {client.srv_name}'
        return future.result()

    def set_parameters(self, **values):
        """Set parameters one by one through SetParameters; return the results."""
        request = SetParameters.Request(parameters=[
            Parameter(_ros_name(k), value=v).to_parameter_msg() for k, v in values.items()])
        return self.call(self.set_client, request).results

    def set_atomically(self, **values):
        """Set parameters together through SetParametersAtomically; return the result."""
        request = SetParametersAtomically.Request(parameters=[
            Parameter(_ros_name(k), value=v).to_parameter_msg() for k, v in values.items()])
        return self.call(self.atomic_client, request).result

    def get(self, *names):
        """Return the values of the parameters ``names`` (through GetParameters)."""
        response = self.call(self.get_client, GetParameters.Request(names=list(names)))
        return [Parameter.from_parameter_msg(ParameterMsg(name=n, value=v)).value
                for n, v in zip(names, response.values)]

    def destroy(self):
        """Remove the probe node from its executor and destroy it."""
        self.executor.remove_node(self.node)
        self.node.destroy_node()


def _ros_name(keyword):
    # Keyword arguments cannot hold dots: dugoff__mu0 stands for dugoff.mu0.
    return keyword.replace('__', '.')


def wrench_tuple(msg):
    """Return (Fx, Fy, Fz, Mz, torque x, torque y) of a WrenchStamped."""
    f, t = msg.wrench.force, msg.wrench.torque
    return f.x, f.y, f.z, t.z, t.x, t.y


def expected_forces(model, kappa, alpha, fz, speed=15.0, camber=0.0):
    """Return (Fx, Fy, Mz) of the library for one sample (N, N, N*m)."""
    return tuple(float(v) for v in model.forces(kappa, alpha, fz, speed, camber))


def assert_output(msg, forces, fz, stamp, frame):
    """Assert one output: (Fx, Fy, Mz) of the library, the Fz used, stamp (ns) and frame."""
    fx, fy, out_fz, mz, tx, ty = wrench_tuple(msg)
    assert (fx, fy, mz) == pytest.approx(forces, rel=1e-12, abs=1e-9)
    assert (out_fz, tx, ty) == (fz, 0.0, 0.0)
    assert msg.header.stamp.sec * NS + msg.header.stamp.nanosec == stamp
    assert msg.header.frame_id == frame


def all_finite(msg):
    """Return whether every number in a force output is finite."""
    return all(math.isfinite(v) for v in wrench_tuple(msg))


def start_node(log_path, *ros_args, env=None):
    """
    Start ``tire_force_node --ros-args ...`` as a separate process.

    Its output goes to the file ``log_path`` (a pipe nobody reads could fill and block it).
    """
    command = [str(EXECUTABLE)] + (['--ros-args', *ros_args] if ros_args else [])
    with open(log_path, 'w') as log:
        return subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, text=True,
                                env=env or dict(os.environ))


@contextlib.contextmanager
def ros_context():
    """Yield an initialized rclpy context of its own; shut it down afterwards."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)


def node_state_from_params_file(params_file):
    """Return the state a TireForceNode starts in from ``params_file`` (its own context)."""
    from tire_force_node.node import TireForceNode  # the node only for the tests using it
    with ros_context() as context:
        node = TireForceNode(context=context,
                             cli_args=['--ros-args', '--params-file', str(params_file)])
        try:
            return node.state  # immutable: it outlives the node
        finally:
            node.destroy_node()


def stop_process(process, sig=signal.SIGINT, timeout_s=10.0):
    """Send ``sig``, wait up to ``timeout_s``, kill if still running; return the exit code."""
    if process.poll() is None:
        process.send_signal(sig)
    try:
        return process.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
        clean_shm()
        return None


def clean_shm():
    """Remove the Fast DDS shared-memory files a killed process leaves behind."""
    fastdds = Path(sys.executable).with_name('fastdds')
    if fastdds.exists():
        subprocess.run([str(fastdds), 'shm', 'clean'], capture_output=True, timeout=60)


def restore_defaults(node, probe):
    """Set every runtime parameter of ``node`` back to its default, in one atomic call."""
    from tire_force_node.node.parameters import ParameterTable  # as in node_and_probe
    defaults = {name: value for name, value in ParameterTable(WHEELS).defaults().items()
                if not node.describe_parameter(name).read_only}
    assert probe.set_atomically(**{n.replace('.', '__'): v
                                   for n, v in defaults.items()}).successful
    spin_for(probe.executor, 0.05)


@contextlib.contextmanager
def node_and_probe(namespace='', parameter_overrides=(), **probe_options):
    """
    Yield (a TireForceNode in ``namespace``, a connected Probe) in a context of their own.

    ``parameter_overrides``: the node's start values (rclpy ``Parameter`` objects).
    """
    from tire_force_node.node import TireForceNode  # the node only for the tests using it
    with ros_context() as context:
        executor = SingleThreadedExecutor(context=context)
        node = TireForceNode(context=context, namespace=namespace,
                             parameter_overrides=list(parameter_overrides))
        executor.add_node(node)
        probe = Probe(executor, context=context, namespace=namespace,
                      target=f'{namespace}/tire_force_node', **probe_options)
        try:
            probe.wait_connected()
            yield node, probe
        finally:
            probe.destroy()
            executor.remove_node(node)
            node.destroy_node()
            executor.shutdown()


def node_fixtures(**options):
    """
    Return the ``system`` and ``running`` fixtures of a module that tests one in-process node.

    ``system`` (module scope): the node and probe of :func:`node_and_probe` with ``options``;
    ``running`` (each test): the same pair with the probe cleared, and every runtime
    parameter back to its default afterwards. Use: ``system, running = node_fixtures(...)``.
    """
    @pytest.fixture(scope='module')
    def system():
        with node_and_probe(**options) as pair:
            yield pair

    @pytest.fixture
    def running(system):
        node, probe = system
        probe.clear()
        yield node, probe
        restore_defaults(node, probe)

    return system, running
