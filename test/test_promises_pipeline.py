"""
Promises of the pipeline (tire_force_pipeline) that a plausible slip would break (issue 25).

tire_force_node/node/pipeline.py and docs/node.md: both nodes in one process; ``kwargs``
go to both (``context=``, ``namespace=``, start values); destroying the estimator destroys
the force node too; each cycle's forces are computed in the estimator's callback and go out
before its W/slip, W/load and W/velocity ("a controller waits for W/force"), answered as
those messages would be: the same slip ratio, slip angle, camber, load and speed, counted
on the wheel's slip, load and velocity, airborne at no load, the speed from W/velocity.
A real pipeline over localhost DDS (one context), fed the recorded drive.
"""

from geometry_msgs.msg import WrenchStamped
from node_test_utils import NS, ros_context, spin_for, spin_until
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from test_estimator_node import Feeder, RELIABLE
from tire_force_node.node.pipeline import make_pipeline
import vehicle_bag_utils as drive

pytestmark = pytest.mark.ros
CAMBER = -0.03  # rad, the front left wheel's static camber: MF 6.1 takes it
WINDOW = 5
#: The observed forces in a vehicle frame of another name than the default base_link.
STARTED = {'max_wait': 1.0, 'front_left.camber': CAMBER, 'marker_frame': 'chassis',
           'vehicle.yaw_inertia': 2700.0, 'observed_force.window': WINDOW}
OBSERVED = ('vehicle', 'front_axle', 'rear_axle')


@pytest.fixture(scope='module')
def system():
    with ros_context() as context:
        executor = SingleThreadedExecutor(context=context)
        node = make_pipeline(context=context, parameter_overrides=[
            Parameter(name, value=value) for name, value in STARTED.items()]
            + [Parameter('model', value='mf61')])
        (force,) = node.companions
        for each in (node, force):
            executor.add_node(each)
        feeder = Feeder(executor, context)
        for wheel in drive.WHEELS:  # and the pipeline's forces
            received = feeder.outputs[(wheel, 'force')] = []
            feeder._subs.append(feeder.node.create_subscription(
                WrenchStamped, f'{wheel}/force', received.append, RELIABLE))
        for name in OBSERVED:
            received = feeder.outputs[(name, 'observed_force')] = []
            feeder._subs.append(feeder.node.create_subscription(
                WrenchStamped, f'{name}/observed_force', received.append, RELIABLE))
        try:
            assert spin_until(executor, feeder.connected), 'not discovered'
            yield node, force, feeder
        finally:
            executor.remove_node(feeder.node)
            feeder.node.destroy_node()
            for each in (node, force):
                executor.remove_node(each)
            node.destroy_node()
            executor.shutdown()


def _send(node, feeder, messages):
    """Feed ``messages``; return how many cycles (joint_states), once all are answered."""
    cycles = sum(topic == '/joint_states' for topic, *_ in messages)
    spin_for(feeder.executor, 0.05)  # outputs of an earlier test taken, then forgotten
    feeder.clear()
    feeder.send(node, messages)
    # (The last joint_states waits max_wait for odometry after it.)
    assert spin_until(feeder.executor, lambda: feeder.count('force') >= 4 * cycles, 10.0)
    spin_for(feeder.executor, 0.05)
    assert feeder.count('force') == feeder.count('slip') == 4 * cycles
    return cycles


def _stamp(msg):
    return msg.header.stamp.sec * NS + msg.header.stamp.nanosec


def test_each_cycles_forces_go_out_before_its_slip_load_and_velocity(system, monkeypatch):
    node, force, feeder = system
    published = []
    original = Publisher.publish

    def recording(self, msg):
        published.append(self.topic_name)
        return original(self, msg)
    monkeypatch.setattr(Publisher, 'publish', recording)
    cycles = _send(node, feeder, drive.drive_messages(duration=0.2, start_ns=1000 * NS))
    monkeypatch.setattr(Publisher, 'publish', original)
    # Where each wheel's i-th output of each kind was published: every wheel's and kind's
    # i-th is of the same cycle (every wheel is answered in every cycle).
    at = {}
    for index, topic in enumerate(published):
        wheel, _, kind = topic.lstrip('/').partition('/')
        if wheel in drive.WHEELS and kind in ('force', 'slip', 'load', 'velocity'):
            at.setdefault(kind, {}).setdefault(wheel, []).append(index)
    assert len(at['force']['front_left']) == cycles
    assert all(len(at[k][w]) == cycles for k in at for w in drive.WHEELS)
    for i in range(cycles):
        last_force = max(at['force'][w][i] for w in drive.WHEELS)
        first_input = min(at[k][w][i] for k in ('slip', 'load', 'velocity')
                          for w in drive.WHEELS)
        assert last_force < first_input, f"cycle {i}: W/force after the estimator's"


def test_the_forces_are_the_models_of_the_published_slip_camber_load_and_speed(system):
    node, force, feeder = system
    cycles = _send(node, feeder, drive.drive_messages(duration=0.2, start_ns=1100 * NS))
    assert force.state.active == 'mf61'
    checked = 0
    for wheel in drive.WHEELS:
        slips = {_stamp(m): m.vector for m in feeder.outputs[(wheel, 'slip')]}
        loads = {_stamp(m): m.wrench.force.z for m in feeder.outputs[(wheel, 'load')]}
        speeds = {_stamp(m): m.twist.linear.x for m in feeder.outputs[(wheel, 'velocity')]}
        for msg in feeder.outputs[(wheel, 'force')]:
            stamp = _stamp(msg)
            slip = slips[stamp]
            if wheel == 'front_left':
                assert slip.z == CAMBER
            model = force.state.model_of(wheel)
            fx, fy, mz = (float(v) for v in model.forces(slip.x, slip.y, loads[stamp],
                                                         speeds[stamp], slip.z))
            got = msg.wrench
            assert (got.force.x, got.force.y, got.force.z, got.torque.z) == \
                (fx, fy, loads[stamp], mz), (wheel, stamp)
            checked += 1
    assert checked == 4 * cycles
    # The camber matters to this model: with 0 the front left's Fy would differ.
    model = force.state.model_of('front_left')
    slip = feeder.outputs[('front_left', 'slip')][-1].vector
    load = feeder.outputs[('front_left', 'load')][-1].wrench.force.z
    assert model.forces(slip.x, slip.y, load, 20.0, CAMBER)[1] != \
        model.forces(slip.x, slip.y, load, 20.0, 0.0)[1]


def test_a_handed_cycle_is_counted_on_slip_load_and_velocity_and_airborne_at_no_load(
        system, monkeypatch):
    node, force, feeder = system
    reports = []
    monkeypatch.setattr(force._diagnostics, 'publish', reports.append)

    def report():
        force._publish_diagnostics()
        return {s.hardware_id: {kv.key: kv.value for kv in s.values}
                for s in reports[-1].status}
    before = report()
    force.answer_cycles([(2000 * NS, [('rear_left', 0.02, 0.01, 0.0, 3500.0, 15.0),
                                      ('rear_right', 0.0, 0.0, 0.0, 0.0, 15.0)])])
    after = report()
    for wheel in ('rear_left', 'rear_right'):
        # Taken as that wheel's W/slip, W/load and W/velocity, its speed from the latter.
        for key in ('slip_messages', 'load_messages', 'velocity_messages', 'outputs'):
            assert int(after[wheel][key]) == int(before[wheel][key]) + 1, (wheel, key)
        assert after[wheel]['speed_source'] == f'{wheel}/velocity'
    # No load: the rear right is airborne (its Fz 0), the rear left is not.
    assert int(after['rear_right']['airborne']) == int(before['rear_right']['airborne']) + 1
    assert after['rear_left']['airborne'] == before['rear_left']['airborne']
    # The wheels not in the cycle are not counted.
    assert after['front_left']['slip_messages'] == before['front_left']['slip_messages']


def test_kwargs_reach_both_nodes_and_destroying_the_estimator_destroys_both():
    with ros_context() as context:
        node = make_pipeline(context=context, namespace='/car7', parameter_overrides=[
            Parameter('model', value='dugoff'), Parameter('vehicle.mass', value=1700.0)])
        (force,) = node.companions
        try:
            assert (node.get_namespace(), force.get_namespace()) == ('/car7', '/car7')
            assert force.get_fully_qualified_name() == '/car7/tire_force_node'
            assert force.state.active == 'dugoff'  # the start values reach the force node
            assert node.config['vehicle.mass'] == 1700.0  # and the estimator
        finally:
            node.destroy_node()
        for each in (node, force):
            with pytest.raises(_rclpy.InvalidHandle):
                each.get_name()


def test_the_observed_forces_are_in_the_marker_frame_at_the_joint_states_stamps(system):
    node, force, feeder = system
    # A parameter set starts the observers afresh: the first WINDOW - 1 stamps fill it.
    assert node.set_parameters([Parameter('max_wait', value=1.0)])[0].successful
    messages = drive.drive_messages(duration=0.2, start_ns=1200 * NS)
    _send(node, feeder, messages)
    stamps = [stamp for topic, _, stamp, _ in messages if topic == '/joint_states']
    for name in OBSERVED:
        got = feeder.outputs[(name, 'observed_force')]
        assert [_stamp(msg) for msg in got] == stamps[WINDOW - 1:], name
        assert {msg.header.frame_id for msg in got} == {'chassis'}, name
