"""
Benchmark the pipeline and the pair (estimator + force node) against the force node alone.

The three targets run throughout, as the installed console scripts:

* ``pipeline`` (namespace /bench/pipeline): ``tire_force_pipeline``, both nodes in one
  process, fed as the pair is;
* ``pair`` (namespace /bench/pair): the estimator fed ``joint_states`` (4 wheel and 2
  steering joints) and ``imu`` at RATE Hz (default 100) and ``odom`` at ODOM_RATE Hz
  (default: RATE; each odometry message stamped as the joint_states it goes with),
  turning them into W/slip, W/load, W/velocity for the force node beside it;
* ``node`` (namespace /bench/node): today's force node fed W/load, W/velocity and W/slip of
  four wheels directly at RATE Hz.

A publisher process sends to one target at a time, in segments interleaved ABCCBA
(pipeline, pair, node, node, pair, pipeline, ...), so a change of the machine's load
falls on all alike, after WARM_UP_S of unmeasured traffic to each (best-effort inputs lose
messages until the middleware's discovery has settled). The
stamp of every message is its send time on the system clock; this process records each
W/force and reports per target: cycles sent and answered (all four wheels), latency from
the publish of a cycle's first message to its last W/force (median, p99), and the CPU of
the target's processes (user + system from /proc, over its segments only) per cycle; then
the ratios pipeline / node and pair / node.

    .venv/bin/python bench/bench_pair.py                  # docs/benchmarks.md figures
    .venv/bin/python bench/bench_pair.py --duration 4 --blocks 1
    .venv/bin/python bench/bench_pair.py --rate 500 --odom-rate 50 --duration 20
    .venv/bin/python bench/bench_pair.py --estimator-param lateral_velocity_source:=observer \
        --estimator-param vehicle.front_cornering_stiffness:=88700.0 ...

DDS stays on this machine (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST); the domain is
ROS_DOMAIN_ID if set, else one derived from this process id.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import queue
import signal
import statistics
import struct
import subprocess
import sys
import threading
import time
from typing import Dict, List, Optional, Sequence

from geometry_msgs.msg import TwistStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from pacing import paced
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Imu, JointState
from tire_force_node.common.share import executable
from tire_force_node.messages.cdr import read_stamped

WHEELS = ('front_left', 'front_right', 'rear_left', 'rear_right')
NAMESPACES = {'pipeline': '/bench/pipeline', 'pair': '/bench/pair', 'node': '/bench/node',
              'baseline': '/bench/baseline'}
#: The targets run unless --targets says otherwise ('baseline' needs --baseline).
DEFAULT_TARGETS = ('pipeline', 'pair', 'node')
#: The targets fed the estimator's inputs.
ESTIMATED = ('pipeline', 'pair', 'baseline')
BLOCK = ('pipeline', 'pair', 'baseline', 'node', 'node', 'baseline', 'pair', 'pipeline')
RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
#: A little-endian CDR header's stamp (after the 4 encapsulation bytes): sec, nanosec.
STAMP = struct.Struct('<iI')
CLOCK_TICKS = os.sysconf('SC_CLK_TCK')
#: Seconds of traffic to each target before the measured segments.
WARM_UP_S = 2.0
JOINTS = [f'{w}_wheel_joint' for w in WHEELS] + [
    'front_left_steering_joint', 'front_right_steering_joint']


def cpu_seconds(pid: int) -> float:
    """Return the user + system CPU time of process ``pid``, s."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def _stamped(data: bytearray, now_ns: int) -> bytes:
    """Return serialized message ``data`` stamped ``now_ns`` (its header's sec, nanosec)."""
    # Serialized once, stamped in place: the benchmark's publisher and listener run on the
    # same two cores as the targets, and rclpy message objects cost them most of a core.
    STAMP.pack_into(data, 4, *divmod(now_ns, 1_000_000_000))
    return bytes(data)


def run_publisher(rate: float, odom_rate: float, imu_rate: Optional[float],
                  segments: Sequence[str], segment_s: float) -> int:
    """Publish each segment's inputs at ``rate`` Hz; print ``start i`` / ``end i sent``."""
    rclpy.init()
    node = Node('bench_pair_publisher')
    estimated = {target: [node.create_publisher(cls, f'{NAMESPACES[target]}/{topic}', RELIABLE)
                          for topic, cls in (('joint_states', JointState), ('imu', Imu),
                                             ('odom', Odometry))]
                 for target in ESTIMATED if target in segments}
    pair = [p for publishers in estimated.values() for p in publishers]
    odom_every = max(1, int(round(rate / odom_rate)))
    imu_every = max(1, int(round(rate / (imu_rate or rate))))
    direct = [node.create_publisher(cls, f'{NAMESPACES["node"]}/{w}/{kind}', RELIABLE)
              for w in WHEELS for kind, cls in (('load', WrenchStamped),
                                                ('velocity', TwistStamped),
                                                ('slip', Vector3Stamped))
              if 'node' in segments]
    while any(p.get_subscription_count() < 1 for p in pair + direct):
        time.sleep(0.05)
    time.sleep(1.0)
    joints = JointState(name=JOINTS, velocity=[50.0] * 4 + [0.0, 0.0],
                        position=[0.0] * 4 + [0.05, 0.05])
    imu, odom = Imu(), Odometry()
    imu.linear_acceleration.z, imu.linear_acceleration.y = 9.81, 2.0
    odom.twist.twist.linear.x, odom.twist.twist.angular.z = 15.0, 0.1
    load, velocity, slip = WrenchStamped(), TwistStamped(), Vector3Stamped()
    load.wrench.force.z, velocity.twist.linear.x, slip.vector.x = 4000.0, 15.0, 0.02
    joints_cdr, imu_cdr, odom_cdr, *direct_cdr = (
        bytearray(serialize_message(msg)) for msg in (joints, imu, odom, load, velocity, slip))
    if joints_cdr[:2] != b'\x00\x01':
        raise SystemExit('rclpy serialized big-endian CDR: STAMP is little-endian')
    ticks = int(round(rate * segment_s))

    def send(target: str, ticks: int) -> None:
        for tick, _late in paced(rate, ticks):
            now = time.time_ns()
            if target in estimated:
                joints_out, imu_out, odom_out = estimated[target]
                # Odometry first, as a stack's 50 Hz odometry lands beside a cycle.
                if tick % odom_every == 0:
                    odom_out.publish(_stamped(odom_cdr, now))
                if tick % imu_every == 0:
                    imu_out.publish(_stamped(imu_cdr, now))
                joints_out.publish(_stamped(joints_cdr, now))
            else:
                for i, publisher in enumerate(direct):
                    publisher.publish(_stamped(direct_cdr[i % 3], now))
    # A warm-up of every target, not measured (its stamps are before the first start):
    # best-effort inputs lose messages until the middleware's discovery has settled.
    for target in dict.fromkeys(segments):
        send(target, int(round(rate * WARM_UP_S)))
    time.sleep(0.5)
    for index, target in enumerate(segments):
        print(f'start {index} {time.time_ns()}', flush=True)
        send(target, ticks)
        time.sleep(0.5)  # let the target answer before the next segment
        print(f'end {index} {ticks}', flush=True)
    node.destroy_node()
    rclpy.shutdown()
    return 0


def start_targets(log_dir: Path, targets: Sequence[str], estimator_params: Sequence[str] = (),
                  baseline: Optional[Path] = None) -> Dict[str, List[subprocess.Popen]]:
    """Start the targets (the force node's defaults, the demo-car estimator)."""
    extra = [arg for param in estimator_params for arg in ('-p', param)]

    def start(name: str, namespace: str) -> subprocess.Popen:
        if namespace == NAMESPACES['baseline']:
            # The baseline tree's code with this venv's rclpy: its node modules' main().
            module = {'tire_slip_estimator': 'tire_force_node.node.slip_estimator',
                      'tire_force_node': 'tire_force_node.node'}[name]
            program = [sys.executable, '-c', f'import sys; sys.path.insert(0, {str(baseline)!r}); '
                       f'from {module} import main; sys.exit(main())']
        else:
            program = [str(executable(name))]
        command = program + ['--ros-args', '-r', f'__ns:={namespace}', '--log-level', 'error']
        # The force node's output_depth 1000 (alone, in the pair or in the pipeline): the
        # benchmark's own listener must not lose answers to a writer's short history.
        if name != 'tire_slip_estimator':
            command += ['-p', 'output_depth:=1000']
        if name != 'tire_force_node':  # the estimator's parameters, alone or in the pipeline
            command += extra
        with open(log_dir / f'{namespace.strip("/").replace("/", "_")}_{name}.log', 'w') as log:
            return subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT)
    commands = {'pipeline': [('tire_force_pipeline', NAMESPACES['pipeline'])],
                'pair': [('tire_slip_estimator', NAMESPACES['pair']),
                         ('tire_force_node', NAMESPACES['pair'])],
                'node': [('tire_force_node', NAMESPACES['node'])],
                'baseline': [('tire_slip_estimator', NAMESPACES['baseline']),
                             ('tire_force_node', NAMESPACES['baseline'])]}
    return {target: [start(*command) for command in commands[target]] for target in targets}


def measure(rate: float, odom_rate: float, segments: Sequence[str], segment_s: float,
            log_dir: Path, estimator_params: Sequence[str] = (),
            imu_rate: Optional[float] = None, baseline: Optional[Path] = None) -> dict:
    """Run the segments; return per target: cycles sent, answered, CPU s, latencies ns."""
    chosen = [target for target in NAMESPACES if target in segments]
    targets = start_targets(log_dir, chosen, estimator_params, baseline)
    rclpy.init(args=[])  # not this command line: its NAME:=VALUE would read as remaps
    listener = Node('bench_pair_listener')
    executor = SingleThreadedExecutor()
    executor.add_node(listener)
    answers: Dict[str, Dict[int, List[int]]] = {t: {} for t in chosen}

    def record(target: str, data: bytes) -> None:
        sec, nanosec, _ = read_stamped(data, 0, 0)
        answers[target].setdefault(sec * 1_000_000_000 + nanosec, []).append(time.time_ns())
    subscriptions = [listener.create_subscription(
        WrenchStamped, f'{ns}/{w}/force', lambda data, t=target: record(t, data), RELIABLE,
        raw=True) for target, ns in NAMESPACES.items() if target in chosen for w in WHEELS]
    result = {t: {'sent': 0, 'cpu_s': 0.0, 'estimator_cpu_s': 0.0} for t in chosen}
    publisher = subprocess.Popen(
        [sys.executable, __file__, 'publish', '--rate', str(rate), '--odom-rate',
         str(odom_rate), '--segment-duration', str(segment_s), '--segments', *segments]
        + (['--imu-rate', str(imu_rate)] if imu_rate else []), stdout=subprocess.PIPE, text=True)
    try:
        while any(s.get_publisher_count() < 1 for s in subscriptions):
            executor.spin_once(timeout_sec=0.05)
        cpu_at = {}
        lines: 'queue.Queue[str]' = queue.Queue()
        threading.Thread(target=lambda: [lines.put(line) for line in publisher.stdout],
                         daemon=True).start()
        done, measured_from = 0, None
        while done < len(segments):
            executor.spin_once(timeout_sec=0.01)
            while not lines.empty():
                words = lines.get().split()
                target = segments[int(words[1])]
                pids = [p.pid for p in targets[target]]
                if words[0] == 'start':
                    measured_from = measured_from or int(words[2])
                    cpu_at[target] = [cpu_seconds(pid) for pid in pids]
                else:
                    spent = [cpu_seconds(p) - at for p, at in zip(pids, cpu_at[target])]
                    result[target]['cpu_s'] += sum(spent)
                    result[target]['estimator_cpu_s'] += spent[0]  # the estimator's process
                    result[target]['sent'] += int(words[2])
                    done += 1
    finally:
        publisher.wait()
        for processes in targets.values():
            for process in processes:
                process.send_signal(signal.SIGINT)
                process.wait(timeout=10)
        executor.remove_node(listener)
        listener.destroy_node()
        rclpy.shutdown()
    for target, stamps in answers.items():
        complete = {stamp: times for stamp, times in stamps.items()
                    if len(times) >= 4 and stamp >= (measured_from or 0)}
        result[target]['answered'] = len(complete)
        result[target]['latency_ns'] = sorted(max(t) - stamp for stamp, t in complete.items())
    return result


def percentile(values: Sequence[int], fraction: float) -> float:
    """Return the ``fraction`` quantile of sorted ``values``."""
    return values[min(len(values) - 1, int(fraction * len(values)))] if values else float('nan')


def report(rate: float, odom_rate: float, imu_rate: Optional[float], duration: float,
           blocks: int, estimator_params: Sequence[str],
           targets: Sequence[str] = DEFAULT_TARGETS,
           baseline: Optional[Path] = None) -> Dict[str, tuple]:
    """
    Run one interleaved measurement, print its lines; return {target: figures}.

    Figures: (answered, sent, latency median us, p99 us, CPU us per cycle).
    """
    segments = [target for target in BLOCK if target in targets] * blocks
    segment_s = duration / (len(segments) // len(targets))
    log_dir = Path(os.environ.get('TMPDIR', '/tmp'))
    print(f'{rate:g} Hz joint_states, {imu_rate or rate:g} Hz IMU, {odom_rate:g} Hz odometry, '
          '4 wheels, '
          f'{duration:g} s per target in {len(segments)} segments of {segment_s:g} s '
          f'(domain {os.environ["ROS_DOMAIN_ID"]}, load average {os.getloadavg()[0]:.2f})',
          flush=True)
    result = measure(rate, odom_rate, segments, segment_s, log_dir, estimator_params,
                     imu_rate, baseline)
    rows = {}
    for target, r in result.items():
        latency = r['latency_ns']
        rows[target] = (r['answered'], r['sent'],
                        statistics.median(latency) / 1e3 if latency else float('nan'),
                        percentile(latency, 0.99) / 1e3, r['cpu_s'] / max(r['sent'], 1) * 1e6)
        print(f'{target:8s}: {r["answered"]} of {r["sent"]} cycles answered by all 4 wheels; '
              f'latency median {rows[target][2]:.0f} us, p99 {rows[target][3]:.0f} us; CPU '
              f'{rows[target][4]:.0f} us per cycle ({r["cpu_s"]:.2f} s)')
    for target in ESTIMATED if 'node' in rows else ():
        if target not in rows:
            continue
        ratios = ratios_to_node(rows, target)
        print(f'{target} / node: latency median x{ratios[0]:.2f}, p99 x{ratios[1]:.2f}, '
              f'CPU per cycle x{ratios[2]:.2f}', flush=True)
    if 'baseline' in result and 'pair' in result:
        # Issue 20's figure: the estimator process's CPU per cycle against the baseline's.
        per_cycle = {t: result[t]['estimator_cpu_s'] / max(result[t]['sent'], 1) * 1e6
                     for t in ('pair', 'baseline')}
        print(f'estimator process: {per_cycle["pair"]:.0f} us per cycle, baseline '
              f'{per_cycle["baseline"]:.0f} us: x{per_cycle["pair"] / per_cycle["baseline"]:.2f};'
              f' pair / baseline pair CPU per cycle x{rows["pair"][4] / rows["baseline"][4]:.2f}',
              flush=True)
    return rows


def ratios_to_node(rows: Dict[str, tuple], target: str) -> List[float]:
    """Return ``target`` / node for latency median, p99 and CPU per cycle."""
    return [a / b for a, b in zip(rows[target][2:], rows['node'][2:])]


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the benchmark (or, internally, its publisher) and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('mode', nargs='?', default='run', choices=('run', 'publish'))
    parser.add_argument('--rate', type=float, default=100.0,
                        help='joint_states (and every other input) rate, Hz (default 100)')
    parser.add_argument('--odom-rate', type=float,
                        help='odometry rate, Hz (default: --rate); the IMU comes at --rate')
    parser.add_argument('--imu-rate', type=float,
                        help='IMU rate, Hz (default: --rate; sent with every n-th joint_states: '
                        '--rate 1000 --imu-rate 200 sends it every 5th cycle)')
    parser.add_argument('--sweep', action='store_true',
                        help='run 100, 500 and 1000 Hz, each with 50 Hz odometry and with '
                        'odometry at the joint_states rate, and print a markdown table')
    parser.add_argument('--duration', type=float, default=30.0,
                        help='seconds of traffic per target (default 30)')
    parser.add_argument('--blocks', type=int, default=3,
                        help='blocks of 6 segments (pipeline, pair, node, node, pair, '
                        'pipeline); default 3')
    parser.add_argument('--targets',
                        help='comma-separated subset of pipeline,pair,node,baseline (default '
                        'pipeline,pair,node, and baseline with --baseline); e.g. pipeline '
                        'alone for a long loss count')
    parser.add_argument('--baseline', type=Path, metavar='DIR',
                        help="a checkout's root (e.g. `git worktree add /tmp/base dcd18a1`): "
                        'its estimator and force node run as the target baseline, with this '
                        "venv's rclpy")
    parser.add_argument('--estimator-param', action='append', default=[], metavar='NAME:=VALUE',
                        help='an estimator parameter (repeatable), e.g. imu.x:=0.8')
    parser.add_argument('--segments', nargs='*', help=argparse.SUPPRESS)
    parser.add_argument('--segment-duration', type=float, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_DOMAIN_ID', str(20 + os.getpid() % 70))
    if args.mode == 'publish':
        return run_publisher(args.rate, args.odom_rate, args.imu_rate, args.segments,
                             args.segment_duration)
    if not args.sweep:
        targets = ([t for t in args.targets.split(',') if t] if args.targets else
                   list(DEFAULT_TARGETS) + (['baseline'] if args.baseline else []))
        unknown = sorted(set(targets) - set(NAMESPACES))
        if unknown or not targets or ('baseline' in targets) != bool(args.baseline):
            parser.error(f'--targets {",".join(targets)}: choose from {", ".join(NAMESPACES)};'
                         ' baseline with --baseline DIR, and only then')
        report(args.rate, args.odom_rate or args.rate, args.imu_rate, args.duration,
               args.blocks, args.estimator_param, targets, args.baseline)
        return 0
    table = []
    for rate in (100.0, 500.0, 1000.0):
        for odom_rate in (50.0, rate):
            rows = report(rate, odom_rate, None, args.duration, args.blocks,
                          args.estimator_param, DEFAULT_TARGETS)
            table.append((rate, odom_rate, rows))
    print('\n| joint_states / odometry [Hz] | target | answered | latency median [ms] '
          '| p99 [ms] | CPU per cycle [ms] | / node: median, p99, CPU |')
    print('|---|---|---:|---:|---:|---:|---|')
    for rate, odom_rate, rows in table:
        for target, (answered, sent, median, p99, cpu) in rows.items():
            ratio = ('' if target == 'node' else
                     ', '.join(f'{r:.2f}×' for r in ratios_to_node(rows, target)))
            print(f'| {rate:g} / {odom_rate:g} | {target} | {answered} of {sent} | '
                  f'{median / 1e3:.2f} | {p99 / 1e3:.2f} | {cpu / 1e3:.3f} | {ratio} |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
