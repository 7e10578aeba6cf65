"""
Where the pipeline's joint_states go under load: taken, lost in the queue, counted.

Starts ``tire_force_pipeline`` in ``/loss`` and feeds it a car's inputs (joint_states at
``--rate`` Hz, IMU at twice that, odometry at 50 Hz) from this process, three ways in turn:

- ``quiet``: nothing else done;
- ``stalls``: the pipeline stopped (SIGSTOP) for ``--stall`` s every ``--every`` s, as a
  busy machine leaves a process unscheduled: what its input queues hold while it cannot run;
- ``starved``: the pipeline at nice 19 beside two busy loops at nice 15 (a loaded machine,
  which costs the other processes little: nice 15 has 1/28 of nice 0's weight).

Each phase ends with a second of quiet inputs (a message lost after the last one received
cannot be counted). Per phase it prints the joint_states sent, those the pipeline took (its
``joint_states`` counter), the cycles answered (W/force of front_left), those it counted as
never seen (``missed_joint_states`` on /diagnostics), and its CPU per joint_states sent. Taken +
missed = sent means every lost one was counted.

    ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_DOMAIN_ID=106 \
        .venv/bin/python bench/bench_input_loss.py --duration 10
"""

import argparse
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState
from tire_force_node.common.share import executable

NAMESPACE = '/loss'
JOINTS = [f'{w}_wheel_joint' for w in ('front_left', 'front_right', 'rear_left', 'rear_right')
          ] + ['front_left_steering_joint', 'front_right_steering_joint']
RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
TICKS = os.sysconf('SC_CLK_TCK')


def cpu_s(pid: int) -> float:
    """Return the user + system CPU time of process ``pid``, s."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS


class Feeder(Node):
    """Publishes the inputs, counts the forces, keeps the estimator's latest diagnostics."""

    def __init__(self) -> None:
        super().__init__('input_loss_feeder')
        self.joints = self.create_publisher(JointState, f'{NAMESPACE}/joint_states', RELIABLE)
        self.imu = self.create_publisher(Imu, f'{NAMESPACE}/imu', RELIABLE)
        self.odom = self.create_publisher(Odometry, f'{NAMESPACE}/odom', RELIABLE)
        self.forces = 0
        self.values = {}
        self.slip_stamps = []
        self.create_subscription(Vector3Stamped, f'{NAMESPACE}/front_left/slip',
                                 self._on_slip, RELIABLE)
        self.create_subscription(WrenchStamped, f'{NAMESPACE}/front_left/force',
                                 self._on_force, RELIABLE)
        self.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics, 100)

    def _on_slip(self, msg: Vector3Stamped) -> None:
        self.slip_stamps.append(msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)

    def _on_force(self, _msg: WrenchStamped) -> None:
        self.forces += 1

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.name.endswith('loss/tire_slip_estimator'):
                self.values = {v.key: v.value for v in status.values}


def stamp(msg, now_ns: int) -> None:
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(now_ns, 1_000_000_000)


def feed(feeder: Feeder, executor, rate: float, duration: float, start_ns: int,
         during=None) -> int:
    """Publish ``duration`` s of inputs; call ``during(t)`` each tick; return ticks sent."""
    joints = JointState(name=JOINTS, velocity=[50.0] * 4 + [0.0, 0.0],
                        position=[0.0] * 4 + [0.05, 0.05])
    imu, odom = Imu(), Odometry()
    imu.linear_acceleration.z = 9.81
    odom.twist.twist.linear.x = 15.0
    period_ns = int(round(1e9 / rate))
    odom_every = max(1, int(round(rate / 50.0)))
    begin = time.monotonic()
    ticks = int(round(duration * rate))
    for tick in range(ticks):
        wake = begin + tick / rate
        while time.monotonic() < wake:
            executor.spin_once(timeout_sec=max(0.0, wake - time.monotonic()))
        now = start_ns + tick * period_ns
        for half in (0, 1):  # IMU at twice the rate
            stamp(imu, now - period_ns // 2 + half * period_ns // 2)
            feeder.imu.publish(imu)
        if tick % odom_every == 0:
            stamp(odom, now)
            feeder.odom.publish(odom)
        stamp(joints, now)
        feeder.joints.publish(joints)
        if during is not None:
            during(time.monotonic() - begin)
    return ticks


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--rate', type=float, default=100.0)
    parser.add_argument('--duration', type=float, default=10.0)
    parser.add_argument('--stall', type=float, default=0.5)
    parser.add_argument('--every', type=float, default=2.0)
    parser.add_argument('--phases', default='quiet,stalls,starved')
    parser.add_argument('--dump', help='write the stamps of the cycles answered here')
    args = parser.parse_args()
    pipeline = subprocess.Popen([str(executable('tire_force_pipeline')), '--ros-args', '-r',
                                 f'__ns:={NAMESPACE}'], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
    rclpy.init()
    feeder = Feeder()
    executor = SingleThreadedExecutor()
    executor.add_node(feeder)
    hogs = []
    try:
        deadline = time.monotonic() + 30.0
        while (feeder.joints.get_subscription_count() < 1 or not feeder.values) and \
                time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        start_ns = time.time_ns()
        for phase in args.phases.split(','):
            before = dict(feeder.values)
            forces, cpu = feeder.forces, cpu_s(pipeline.pid)
            stopped = [False]

            def stall(t):
                stop = (t % args.every) >= args.every - args.stall
                if stop != stopped[0]:
                    os.kill(pipeline.pid, signal.SIGSTOP if stop else signal.SIGCONT)
                    stopped[0] = stop
            during = stall if phase == 'stalls' else None
            if phase == 'starved':
                os.setpriority(os.PRIO_PROCESS, pipeline.pid, 19)
                hogs = [subprocess.Popen(['nice', '-n', '15', sys.executable, '-c',
                                          'while True: pass']) for _ in range(2)]
            sent = feed(feeder, executor, args.rate, args.duration, start_ns, during)
            os.kill(pipeline.pid, signal.SIGCONT)
            for hog in hogs:
                hog.kill()
                hog.wait()
            hogs = []
            start_ns += int(round(sent * 1e9 / args.rate))
            time.sleep(1.0)  # a second of quiet inputs after: the gaps before them closed
            tail = feed(feeder, executor, args.rate, 1.0, start_ns)
            start_ns += int(round(tail * 1e9 / args.rate))
            sent += tail
            end = time.monotonic() + 3.0  # its queues drained, a diagnostics period passed
            while time.monotonic() < end:
                executor.spin_once(timeout_sec=0.1)
            now = feeder.values

            def grown(key):
                return int(now.get(key, 0)) - int(before.get(key, 0))
            taken = grown('joint_states_messages')
            print(f'{phase:8s}: sent {sent}, taken {taken} ({100.0 * taken / sent:.1f} %), '
                  f'missed_joint_states +{grown("missed_joint_states")}, '
                  f'taken + missed {taken + grown("missed_joint_states")}, cycles '
                  f'{grown("cycles")}, forces {feeder.forces - forces}, waited_out '
                  f'+{grown("waited_out")}, stale_imu +{grown("stale_imu")}; CPU '
                  f'{1e6 * (cpu_s(pipeline.pid) - cpu) / sent:.0f} us per joint_states',
                  flush=True)
        if args.dump:
            Path(args.dump).write_text('\n'.join(map(str, feeder.slip_stamps)) + '\n')
    finally:
        for hog in hogs:
            hog.kill()
        os.kill(pipeline.pid, signal.SIGCONT)
        pipeline.send_signal(signal.SIGINT)
        pipeline.wait(timeout=10)
        feeder.destroy_node()
        rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
