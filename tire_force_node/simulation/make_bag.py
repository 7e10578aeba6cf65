"""
``tire_force_make_bag``: write a synthetic bag with the node's input topics.

For each wheel W: ``W/slip`` (Vector3Stamped), ``W/load`` (WrenchStamped), optionally
``W/velocity`` (TwistStamped) and, with ``--measured MODEL``, ``W/measured_force``
(WrenchStamped: that model's forces plus Gaussian noise on Fx and Fy, the ground truth of a
comparison). Every message of one instant has the same header stamp and log time, and the
frame id of its wheel.

``--scenario vehicle`` instead simulates a car (``vehicle_sim``) and writes what a real
stack records, ``/joint_states``, ``/imu`` and ``/odom``, with the truth per wheel
(``vehicle_bag``).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
import sys
from typing import Optional, Sequence

import numpy as np
from tire_force_node.bag import topics
from tire_force_node.bag.errors import fail, interrupted, sigterm_as_interrupt, ToolError
from tire_force_node.bag.options import finite, integer, namespace, ToolParser, wheel_list
from tire_force_node.bag.progress import progress
from tire_force_node.bag.samples import WheelSamples
from tire_force_node.bag.store import (atomic_directory, BagWriter, check_output_dir, MESSAGES,
                                       serialize, STORAGES)
from tire_force_node.messages import conversion
from tire_force_node.messages.conversion import NS_PER_S
from tire_force_node.models import make_model, MODEL_NAMES
from tire_force_node.simulation import scenarios, vehicle_bag, vehicle_sim

TOOL = 'tire_force_make_bag'
VEHICLE = 'vehicle'
VEHICLE_DURATION = 25.0
#: The vehicle scenario records at the IMU's 200 Hz, integrated in 1 ms steps.
VEHICLE_RATE = 200.0
VEHICLE_SUBSTEPS = 5


def measured_forces(series: WheelSamples, model_name: str, noise: float,
                    rng: np.random.Generator) -> np.ndarray:
    """Return an N x 4 array (Fx, Fy, Fz, Mz): ``model_name``'s forces plus noise on Fx, Fy."""
    model = make_model(model_name)
    fx, fy, mz = model.forces(series.slip_ratio, series.slip_angle, series.normal_load,
                              series.speed, series.camber)
    fz = np.maximum(series.normal_load, 0.0)
    noisy = np.column_stack([fx, fy, fz, mz])
    noisy[:, :2] += rng.normal(0.0, noise, (fx.size, 2)) if noise > 0 else 0.0
    return noisy


def write_bag(out: Path, wheel_series: Sequence[WheelSamples], storage: str,
              namespace: str = '', velocity: bool = True, measured: Optional[str] = None,
              noise: float = 0.0, seed: int = 0) -> int:
    """Write the bag ``out`` (which must not exist) and return its number of messages."""
    kinds = ['load'] + (['velocity'] if velocity else []) + ['slip']
    if measured:
        kinds.append('measured_force')
    rng = np.random.default_rng(seed + 1)
    truth = {s.wheel: measured_forces(s, measured, noise, rng) for s in wheel_series} \
        if measured else {}
    total = sum(s.stamp.size for s in wheel_series) * len(kinds)
    with BagWriter(out, storage) as bag, progress(total, f'writing {out.name}') as bar:
        for series in wheel_series:
            for kind in kinds:
                bag.add_topic(topics.wheel_topic(namespace, series.wheel, kind),
                              topics.TOPIC_TYPES[kind])
        for index in range(wheel_series[0].stamp.size):
            for series in wheel_series:
                stamp = int(series.stamp[index])
                for kind in kinds:
                    message = _message(kind, series, index, truth.get(series.wheel))
                    bag.write(topics.wheel_topic(namespace, series.wheel, kind), stamp,
                              serialize(message))
            bar.update(len(kinds) * len(wheel_series))
    return total


def _message(kind: str, series: WheelSamples, index: int,
             truth: Optional[np.ndarray]) -> object:
    """Build one message of ``kind`` for sample ``index`` with the shared conversion."""
    stamp, frame = int(series.stamp[index]), series.wheel
    if kind == 'slip':
        return conversion.build_slip_msg(MESSAGES, stamp, frame, series.slip_ratio[index],
                                         series.slip_angle[index], series.camber[index])
    if kind == 'load':
        return conversion.build_load_msg(MESSAGES, stamp, frame, series.normal_load[index])
    if kind == 'velocity':
        return conversion.build_speed_msg(MESSAGES, stamp, frame, series.speed[index])
    fx, fy, fz, mz = truth[index]
    return conversion.build_wrench_stamped(MESSAGES, stamp, frame, fx, fy, fz, mz)


def parse_args(argv: Optional[Sequence[str]]) -> argparse.Namespace:
    """Parse the command line."""
    parser = ToolParser(prog=TOOL, description=__doc__.strip().split('\n')[0].split(': ', 1)[1])
    parser.add_argument('out', type=Path, help='bag directory to write (must not exist, '
                        'unless --overwrite)')
    parser.add_argument('--scenario', choices=sorted(scenarios.SCENARIOS) + [VEHICLE],
                        default='drive',
                        help="paper: the paper's sweeps at 4000/6000/8000 N; drive: "
                        'braking in a turn with load transfer (default); vehicle: a '
                        'simulated car (accelerate, brake in a turn, slalom) recorded as '
                        '/joint_states, /imu, /odom with the true slip, load and force '
                        'per wheel')
    parser.add_argument('--storage', choices=sorted(STORAGES), default='sqlite3',
                        help='rosbag2 storage (default sqlite3)')
    parser.add_argument('--rate', type=finite(0.0, 'Hz', strict=True), default=None,
                        help='samples per second on every topic, Hz (default 100; not for '
                        'vehicle: 100/200/50 Hz joint_states/imu/odom)')
    parser.add_argument('--duration', type=finite(0.0, 's', strict=True), default=None,
                        help='length of the bag, s (default: paper 30, drive 20, vehicle 25)')
    parser.add_argument('--seed', type=integer(0), default=0,
                        help='seed of the noise, >= 0 (default 0)')
    parser.add_argument('--wheels', type=wheel_list, default=','.join(topics.DEFAULT_WHEELS),
                        help='comma-separated wheel names (default: %(default)s; the drive '
                        'scenario takes four: front left, front right, rear left, rear '
                        'right)')
    parser.add_argument('--namespace', type=namespace, default='',
                        help='topic namespace, e.g. /car (default: none)')
    parser.add_argument('--no-velocity', action='store_true',
                        help='leave out the W/velocity topics')
    parser.add_argument('--measured', metavar='MODEL', choices=MODEL_NAMES,
                        help='add W/measured_force made by MODEL (one of '
                        f'{", ".join(MODEL_NAMES)})')
    parser.add_argument('--noise', type=finite(0.0, ''), default=None,
                        help='paper, drive: standard deviation of the noise on measured Fx '
                        'and Fy, N (default 0); vehicle: scale of its sensor noise, 1 = the '
                        'default levels, 0 = noise-free (default 1)')
    parser.add_argument('--tir-file', metavar='FILE',
                        help="vehicle: the simulated car's tyre, a shipped .tir name or a "
                        f'path (default: {vehicle_sim.BASE_TIR_FILE} with its scaling factors '
                        + ', '.join(f'{k} x{v:g}' for k, v in
                                    vehicle_sim.TRUE_TYRE_SCALING.items())
                        + ', a tyre no compared model is given)')
    parser.add_argument('--rear-tir-file', metavar='FILE',
                        help="vehicle: the rear tyres' .tir file when they differ from the "
                        'front ones (default: the same as --tir-file)')
    parser.add_argument('--odometry', choices=vehicle_bag.ODOMETRY_KINDS, default=None,
                        help='vehicle: what /odom holds: full (the true lateral velocity, '
                        'default) or wheel (wheel odometry: twist.linear.y = 0)')
    parser.add_argument('--no-imu-orientation', action='store_true',
                        help='vehicle: /imu without orientation (orientation_covariance[0] '
                        "= -1); by default it carries the body-mounted IMU's orientation")
    parser.add_argument('--overwrite', action='store_true',
                        help='replace OUT if it is an existing bag')
    return parser.parse_args(argv)


def run(args: argparse.Namespace) -> int:
    """Make the bag described by ``args``; return the number of messages written."""
    if args.scenario == VEHICLE:
        return run_vehicle(args)
    duration = scenarios.DEFAULT_DURATION[args.scenario] if args.duration is None \
        else args.duration
    noise = args.noise or 0.0
    if noise > 0 and not args.measured:
        raise ToolError('--noise applies to the measured topic: give --measured MODEL')
    if args.tir_file is not None or args.rear_tir_file is not None:
        raise ToolError("--tir-file and --rear-tir-file are the vehicle scenario's tyres; "
                        f'for {args.scenario} use --measured')
    if args.odometry is not None or args.no_imu_orientation:
        raise ToolError('--odometry and --no-imu-orientation apply to --scenario vehicle '
                        'only (the other scenarios write no /odom or /imu)')
    try:
        series = scenarios.SCENARIOS[args.scenario](args.wheels, args.rate or 100.0,
                                                    duration, args.seed)
    except ValueError as error:
        raise ToolError(f'--scenario {args.scenario}: {error}') from None
    check_output_dir(args.out, args.overwrite, 'metadata.yaml', 'a bag')
    with atomic_directory(args.out) as staging:
        count = write_bag(staging, series, args.storage, args.namespace,
                          not args.no_velocity, args.measured, noise, args.seed)
    return count


def run_vehicle(args: argparse.Namespace) -> int:
    """Simulate the vehicle scenario's drive and write it; return the message count."""
    for given, option in ((args.measured, '--measured'), (args.rate, '--rate'),
                          (args.no_velocity, '--no-velocity')):
        if given:
            raise ToolError(f'{option} does not apply to --scenario vehicle (its measured '
                            "forces are its own tyre's, --tir-file; its rates are fixed)")
    if len(args.wheels) != 4:
        raise ToolError(f'--scenario vehicle has 4 wheels (front left, front right, rear '
                        f'left, rear right), got {len(args.wheels)}: {", ".join(args.wheels)}')
    duration = VEHICLE_DURATION if args.duration is None else args.duration
    # Whole odometry periods, so the last sample has every topic (nothing to extrapolate).
    every = vehicle_bag.EVERY['odom']
    samples = every * int(math.floor(duration * VEHICLE_RATE / every + 1e-9)) + 1
    if samples < 2 * every + 1:
        raise ToolError(f'--duration {duration:g} s is too short for --scenario vehicle: '
                        f'need at least {2 * every / VEHICLE_RATE:g} s')
    check_output_dir(args.out, args.overwrite, 'metadata.yaml', 'a bag')
    try:
        car = vehicle_sim.Car(tir_file=args.tir_file, rear_tir_file=args.rear_tir_file)
        drive = vehicle_sim.simulate(car, vehicle_sim.Manoeuvre(car), samples,
                                     step=1.0 / VEHICLE_RATE / VEHICLE_SUBSTEPS,
                                     record_every=VEHICLE_SUBSTEPS)
    except ValueError as error:  # a bad --tir-file
        raise ToolError(f'--tir-file: {error}') from None
    with atomic_directory(args.out) as staging:
        count = vehicle_bag.write_vehicle_bag(
            staging, drive, args.storage, scenarios.START_S * NS_PER_S, args.namespace,
            args.wheels, 1.0 if args.noise is None else args.noise, args.seed,
            args.odometry or 'full', not args.no_imu_orientation)
    return count


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the tool; return the process exit code."""
    args = parse_args(argv)
    try:
        with sigterm_as_interrupt():
            count = run(args)
    except (ToolError, OSError) as error:
        return fail(TOOL, error)
    except KeyboardInterrupt:  # the staged bag is removed on the way out
        return interrupted(TOOL)
    print(f'{args.out}: {count} messages, scenario {args.scenario}, storage {args.storage}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
