"""
Promises of the estimation room that a plausible slip would break unnoticed (issue 25).

The fade of κ and α below ``min_speed`` is on the wheel centre's speed |v_i|, not its
forward speed (docs/estimation.md); the node's ``max_wait`` set at runtime is the wait that
follows. Expected values are computed here by hand from the docs' equations.
"""

import math
import time

from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
from node_test_utils import NS, Probe, ros_context, spin_for, spin_until
import numpy as np
from process_timing import OwnClock
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState
from tire_force_node.bag.store import serialize
from tire_force_node.estimation import build_config, estimate, Inputs
from tire_force_node.estimation.alignment import HELD, LiveAligner, SampleBuffer
from tire_force_node.node.slip_estimator import SlipEstimator
import vehicle_bag_utils as drive

G = 9.81


def one(vx, vy, yaw_rate, circumferential):
    """Return Inputs of one instant of the demo car (R 0.3 m), unsteered, level."""
    return Inputs(joint_velocity=np.array([circumferential], float) / 0.3,
                  steering=np.zeros((1, 4)), vx=np.array([vx], float),
                  vy=np.array([vy], float), yaw_rate=np.array([yaw_rate], float),
                  specific_force=np.array([[0.0, 0.0, G]]))


def smoothstep(s):
    return s * s * (3.0 - 2.0 * s)


# The fade is on |v|, not on the forward speed ----------------------------------------

def test_a_wheel_sliding_sideways_keeps_its_slips_though_its_forward_speed_is_low():
    car = build_config({})  # min_speed 1.0 m/s
    # Every wheel centre at (0.3, 2.0) m/s: |v| = 2.02 m/s, above min_speed, so no fade,
    # though v_x = 0.3 m/s is below it. Rolling at 0.5 m/s: kappa = (0.5 - 0.3) / 1.0.
    out = estimate(car, one(0.3, 2.0, 0.0, (0.5,) * 4))
    np.testing.assert_allclose(out.slip_ratio[0], 0.2, rtol=1e-12)
    np.testing.assert_allclose(out.slip_angle[0], math.atan2(2.0, 0.3), rtol=1e-12)
    np.testing.assert_allclose(out.speed[0], 0.3, rtol=1e-12)
    # Below min_speed in total, (0.3, 0.4): |v| = 0.5, the smoothstep of 0.5 is 0.5 (the
    # forward speed's would be 0.216). Rolling at 0.4 m/s: kappa 0.1 before the fade.
    out = estimate(car, one(0.3, 0.4, 0.0, (0.4,) * 4))
    np.testing.assert_allclose(out.slip_ratio[0], 0.1 * 0.5, rtol=1e-12)
    np.testing.assert_allclose(out.slip_angle[0], math.atan2(0.4, 0.3) * 0.5, rtol=1e-12)


def test_a_car_yawing_at_low_speed_fades_each_wheel_on_its_own_total_speed():
    car = build_config({})
    # 0.2 m/s forward, turning on the spot at 1 rad/s. Wheel centres (x, y): FL (1.2, 0.8),
    # FR (1.2, -0.8), RL (-1.5, 0.8), RR (-1.5, -0.8); v_i = (vx - r*y_i, vy + r*x_i):
    # FL (-0.6, 1.2), FR (1.0, 1.2), RL (-0.6, -1.5), RR (1.0, -1.5). The left wheels move
    # backwards at 0.6 m/s, below min_speed, yet at 1.34 and 1.62 m/s in total: no fade.
    rolling = (-0.5, 1.1, -0.7, 0.9)  # omega * R, m/s
    out = estimate(car, one(0.2, 0.0, 1.0, rolling))
    np.testing.assert_allclose(out.speed[0], [-0.6, 1.0, -0.6, 1.0], rtol=1e-12)
    # kappa = (omega R - v_x) / max(|v_x|, 1.0): (0.1, 0.1, -0.1, -0.1).
    np.testing.assert_allclose(out.slip_ratio[0], [0.1, 0.1, -0.1, -0.1], rtol=1e-9)
    np.testing.assert_allclose(out.slip_angle[0], [
        math.atan2(1.2, 0.6), math.atan2(1.2, 1.0), math.atan2(-1.5, 0.6),
        math.atan2(-1.5, 1.0)], rtol=1e-12)
    # Slower, 0.25 rad/s about the CG alone: FL v = (-0.2, 0.3), |v| = 0.3606; RR
    # (0.2, -0.375), |v| = 0.425; each wheel's own smoothstep, not its forward speed's.
    out = estimate(car, one(0.0, 0.0, 0.25, (0.0,) * 4))
    total = np.hypot([-0.2, 0.2, -0.2, 0.2], [0.3, 0.3, -0.375, -0.375])
    np.testing.assert_allclose(out.slip_angle[0], smoothstep(total) * np.arctan2(
        [0.3, 0.3, -0.375, -0.375], 0.2), rtol=1e-12)
    np.testing.assert_allclose(out.slip_ratio[0], smoothstep(total) * np.array(
        [0.2, -0.2, 0.2, -0.2]) / 1.0, rtol=1e-12)


# A runtime max_wait is the wait that follows -----------------------------------------

def test_a_waiting_message_keeps_the_max_wait_of_its_arrival():
    # As every parameter: a message uses the values of its arrival, max_wait included.
    ms = 1_000_000
    aligner = LiveAligner(SampleBuffer(100 * ms, 1), SampleBuffer(100 * ms, 1), max_wait_s=1.0)
    aligner.imu.add(0, (1.0,))
    aligner.odom.add(0, (2.0,))
    aligner.push(10 * ms, 5.0, 'long')
    aligner.max_wait_s = 0.05  # set while it waits
    assert aligner.release(5.5) == [] and aligner.next_deadline() == pytest.approx(6.0)
    aligner.push(20 * ms, 5.6, 'short')
    # In stamp order; the second one's own deadline (5.65 s) passed while the first waited.
    first, second = aligner.release(6.0)
    assert first.payload == 'long' and first.waited_out and first.odom_outcome == HELD
    assert second.payload == 'short' and second.waited_out
    aligner.push(30 * ms, 7.0, 'new')
    assert aligner.next_deadline() == pytest.approx(7.05)


RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
NAMESPACE = '/max_wait'


def send_waiting_stamp(publishers, start_ns):
    """
    Publish two joint_states stamps: one covered at once, one that has to wait.

    joint_states at start and start + 10 ms, IMU every 5 ms up to the second one, odometry
    only at start: the second stamp has no odometry at or after it, so it waits max_wait,
    and is then decided with the odometry at start (held, 10 ms old, within odom_timeout).
    """
    for topic, _, _, message in drive.drive_messages(duration=0.015, start_ns=start_ns):
        publishers[topic].publish(serialize(message))


@pytest.mark.ros
def test_a_max_wait_set_at_runtime_is_the_time_a_message_then_waits():
    with ros_context() as context:
        executor = SingleThreadedExecutor(context=context)
        node = SlipEstimator(context=context, namespace=NAMESPACE)
        executor.add_node(node)
        feeder = Node('feeder', namespace=NAMESPACE, context=context)
        executor.add_node(feeder)
        publishers = {topic: feeder.create_publisher(kind, topic.lstrip('/'), RELIABLE)
                      for topic, kind in (('/joint_states', JointState), ('/imu', Imu),
                                          ('/odom', Odometry))}
        slips = []
        output = feeder.create_subscription(Vector3Stamped, 'front_left/slip', slips.append,
                                            RELIABLE)
        probe = Probe(executor, context=context, namespace=NAMESPACE,
                      target=f'{NAMESPACE}/tire_slip_estimator', wheels=(), outputs=[])
        try:
            assert spin_until(executor, lambda: all(
                p.get_subscription_count() > 0 for p in publishers.values())
                and output.get_publisher_count() > 0 and probe.set_client.service_is_ready()
                and probe.get_client.service_is_ready()), 'estimator not discovered'
            assert node.config['max_wait'] == 0.05  # the default
            # Longer than the default: the second stamp is still waiting after 0.6 s, and
            # is answered no sooner than 1 s after it was sent.
            (result,) = probe.set_parameters(max_wait=1.0)
            assert result.successful, result.reason
            assert probe.get('max_wait') == [1.0]
            waited_out = node.counters.waited_out
            sent = time.monotonic()
            send_waiting_stamp(publishers, 100 * NS)
            assert spin_until(executor, lambda: len(slips) >= 1), 'the covered stamp'
            spin_for(executor, sent + 0.6 - time.monotonic())
            assert len(slips) == 1, 'answered before the max_wait set at runtime'
            assert spin_until(executor, lambda: len(slips) >= 2, 10.0)
            assert time.monotonic() - sent >= 1.0
            assert node.counters.waited_out == waited_out + 1
            assert 'waited max_wait 1 s' in node.counters.last_problem
            stamps = [m.header.stamp.sec * NS + m.header.stamp.nanosec for m in slips]
            assert stamps == [100 * NS, 100 * NS + 10_000_000]
            # Shorter again: answered well before the 1 s of the previous value.
            (result,) = probe.set_parameters(max_wait=0.05)
            assert result.successful, result.reason
            slips.clear()
            # Timed on this thread's own clock (the node, its messages and timer are all
            # in this thread): another suite on the same cores cannot stretch it to 0.9 s.
            clock = OwnClock()
            send_waiting_stamp(publishers, 110 * NS)
            assert spin_until(executor, lambda: len(slips) >= 2, 10.0)
            assert clock.seconds() < 0.9, 'waited the previous max_wait'
            assert node.counters.waited_out == waited_out + 2
        finally:
            probe.destroy()
            for other in (feeder, node):
                executor.remove_node(other)
                other.destroy_node()
            executor.shutdown()
