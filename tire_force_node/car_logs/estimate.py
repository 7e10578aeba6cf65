"""
``tire_force_estimate``: a bag with a car's standard topics gets the node's per-wheel inputs.

Reads ``/joint_states`` (sensor_msgs/JointState), ``/imu`` (sensor_msgs/Imu) and ``/odom``
(nav_msgs/Odometry) from any rosbag2 storage, estimates per wheel W the slip ratio, slip
angle, camber, load and wheel-plane speed at every joint_states stamp with the estimator's
parameters (``--params-file``, the ``tire_slip_estimator`` section of a ROS params YAML), and
writes OUT with ``W/slip``, ``W/load`` and ``W/velocity`` added (stamped with the
joint_states stamp, logged at its log time) and every other topic copied. The IMU and
odometry values of a stamp are found by the node's rule
(:mod:`tire_force_node.estimation.alignment`), the numbers by the node's call
(:func:`tire_force_node.estimation.estimate`) and the messages by the node's conversion,
so OUT holds what the live ``tire_slip_estimator`` publishes for the same inputs.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from pathlib import Path
import sys
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
from tire_force_node.bag import topics
from tire_force_node.bag.errors import (BagError, fail, interrupted, sigterm_as_interrupt,
                                        ToolError, warn)
from tire_force_node.bag.options import bag_to_bag_parser, namespace, node_name
from tire_force_node.bag.progress import progress
from tire_force_node.bag.store import (atomic_directory, BagReader, BagWriter, check_output_dir,
                                       copy_topics, deserialize, MESSAGES, reading, serialize)
from tire_force_node.common.param_file import ParamsFileError
from tire_force_node.estimation import estimate, EstimatorConfig
from tire_force_node.estimation.alignment import align, OUTCOMES, sorted_stream, STALE
from tire_force_node.estimation.body_motion import BodyMotion
from tire_force_node.estimation.estimator import aligned_inputs, Estimates, Inputs
from tire_force_node.estimation.joints import JointReader
from tire_force_node.estimation.observed_forces import observe_motion, ObservedForces
from tire_force_node.estimation.params_file import config_from_params_file, NODE_NAME
from tire_force_node.messages import conversion, vehicle
from tire_force_node.messages.observed import KIND, observed_wrenches

TOOL = 'tire_force_estimate'
#: The per-wheel topics written, in the order the force node wants them for one stamp.
OUTPUTS = ('load', 'velocity', 'slip')


@dataclass
class Stream:
    """One sensor topic's accepted samples and its rejected messages."""

    topic: str
    stamps: List[int] = field(default_factory=list)
    rows: List[Tuple[float, ...]] = field(default_factory=list)
    rejected: int = 0
    first_problem: str = ''

    def reject(self, error: Exception) -> None:
        """Count a message the conversion refused; keep the reason of the first."""
        self.rejected += 1
        self.first_problem = self.first_problem or str(error)


@dataclass
class JointStates:
    """The joint_states messages: log times, stamps and the per-wheel joint values."""

    stream: Stream
    log_times: List[int] = field(default_factory=list)
    velocity: List[np.ndarray] = field(default_factory=list)
    steering: List[np.ndarray] = field(default_factory=list)
    usable: List[np.ndarray] = field(default_factory=list)
    effort: List[np.ndarray] = field(default_factory=list)
    missing: Dict[str, int] = field(default_factory=dict)


@dataclass
class Summary:
    """What the run did, for the closing line."""

    stamps: int = 0
    estimated: int = 0
    wheel_outputs: int = 0
    airborne: int = 0
    stale: Dict[str, int] = field(default_factory=dict)
    outcomes: Dict[str, Dict[str, int]] = field(default_factory=dict)
    copied: int = 0


def read_inputs(bag: BagReader, names: Dict[str, str], config: EstimatorConfig
                ) -> Tuple[JointStates, Stream, Stream]:
    """Return the joint states, IMU and odometry streams of ``bag`` (topics ``names``)."""
    types = {'joint_states': vehicle.JOINT_STATE, 'imu': vehicle.IMU, 'odom': vehicle.ODOMETRY}
    bag.require({names[kind]: types[kind] for kind in types}, 'the standard vehicle topics')
    joints = JointStates(Stream(names['joint_states']))
    imu, odom = Stream(names['imu']), Stream(names['odom'])
    readers: Dict[str, Tuple[Stream, Callable[[Any], Any]]] = {
        imu.topic: (imu, vehicle.imu_from_msg), odom.topic: (odom, vehicle.odom_from_msg)}
    reader = JointReader(config)
    total = sum(bag.counts.get(names[kind], 0) for kind in types)
    with progress(total, f'reading {bag.path.name}') as bar:
        for topic, log_time, raw in bag.messages(list(names.values())):
            with reading(bag.path, topic):
                msg = deserialize(raw, bag.topics[topic])
            bar.update()
            if topic == joints.stream.topic:
                _add_joint_state(joints, reader, log_time, msg)
                continue
            stream, read = readers[topic]
            try:
                stamp, row = read(msg)
            except conversion.InputError as error:
                stream.reject(error)
                continue
            stream.stamps.append(stamp)
            stream.rows.append(row)
    return joints, imu, odom


def _add_joint_state(joints: JointStates, reader: JointReader, log_time: int,
                     msg: Any) -> None:
    try:
        stamp, names, velocity, position = vehicle.joint_state_from_msg(msg)
    except conversion.InputError as error:
        joints.stream.reject(error)
        return
    values = reader.read(names, velocity, position)
    for text in values.missing:
        joints.missing[text] = joints.missing.get(text, 0) + 1
    joints.stream.stamps.append(stamp)
    joints.log_times.append(log_time)
    joints.velocity.append(values.velocity)
    joints.steering.append(values.steering)
    joints.usable.append(values.usable)
    joints.effort.append(reader.efforts(names, msg.effort))


def _aligned(stream: Stream, query: np.ndarray, width: int, timeout_s: float,
             summary: Summary, kind: str, causal: bool = False
             ) -> Tuple[np.ndarray, np.ndarray]:
    """Return the stream's rows at ``query`` and which are usable; count the outcomes."""
    stamps, rows, _ = sorted_stream(np.array(stream.stamps, dtype=np.int64),
                                    np.array(stream.rows, dtype=float).reshape(-1, width))
    values, outcome = align(query, stamps, rows, int(round(timeout_s * conversion.NS_PER_S)),
                            causal)
    summary.outcomes[kind] = {name: int(np.count_nonzero(outcome == code))
                              for code, name in enumerate(OUTCOMES)}
    return values, outcome != STALE


def estimate_all(config: EstimatorConfig, joints: JointStates, imu: Stream, odom: Stream,
                 summary: Summary) -> Tuple[np.ndarray, Optional[Estimates], np.ndarray,
                                            Optional[Inputs]]:
    """
    Return (indices of the joint_states estimated, their estimates, usable wheels there).

    A stamp is estimated when both the IMU and the odometry have values for it by the
    alignment rule; a wheel of it is published when its joints were all in the message.
    """
    query = np.array(joints.stream.stamps, dtype=np.int64)
    summary.stamps = len(query)
    imu_rows, imu_ok = _aligned(imu, query, vehicle.IMU_WIDTH, config['imu_timeout'],
                                summary, 'imu')
    odom_rows, odom_ok = _aligned(odom, query, vehicle.ODOM_WIDTH,
                                  config['odom_timeout'], summary, 'odom',
                                  config['odom_alignment'] == 'latest')
    summary.stale = {'imu': int(np.count_nonzero(~imu_ok)),
                     'odom': int(np.count_nonzero(~odom_ok))}
    usable_stamps = np.flatnonzero(imu_ok & odom_ok)
    # In stamp order, as the node releases them: the body motion's state steps in it.
    chosen = usable_stamps[np.argsort(query[usable_stamps], kind='stable')]
    summary.estimated = len(chosen)
    if not len(chosen):
        return chosen, None, np.zeros((0, len(config.wheels)), bool), None
    inputs = aligned_inputs(BodyMotion(config), query[chosen],
                            np.array(joints.velocity)[chosen],
                            np.array(joints.steering)[chosen], imu_rows[chosen],
                            odom_rows[chosen])
    usable = np.array(joints.usable)[chosen]
    result = estimate(config, inputs)
    summary.wheel_outputs = int(np.count_nonzero(usable))
    summary.airborne = int(np.count_nonzero(result.airborne & usable))
    return chosen, result, usable, inputs


def observe_all(config: EstimatorConfig, joints: JointStates, chosen: np.ndarray,
                result: Estimates, inputs: Inputs, usable: np.ndarray) -> ObservedForces:
    """Return the forces observed from the motion at the estimated stamps (zero lag)."""
    stamps = np.array(joints.stream.stamps, dtype=np.int64)[chosen]
    return observe_motion(config, (stamps - stamps[0]) / conversion.NS_PER_S, inputs,
                          np.array(joints.effort).reshape(-1, len(config.wheels))[chosen],
                          result.normal_load, causal=False, usable=usable)


def write_observed(writer: BagWriter, ns: str, config: EstimatorConfig, joints: JointStates,
                   chosen: np.ndarray, observed: ObservedForces) -> None:
    """
    Write ``vehicle``, ``AXLE`` and ``W/observed_force`` (WrenchStamped) of every stamp.

    Their fields: :mod:`tire_force_node.messages.observed` (the node's, too). Only the
    stamps with an observed value are written.
    """
    frame = config['marker_frame']
    for row, index in enumerate(chosen):
        stamp, log_time = joints.stream.stamps[index], joints.log_times[index]
        for name, frame_id, values in observed_wrenches(frame, config.wheels,
                                                        *observed.at(row)):
            writer.write(topics.wheel_topic(ns, name, KIND), log_time,
                         conversion.wrench_stamped_cdr(stamp, frame_id, *values))


def write_outputs(writer: BagWriter, ns: str, config: EstimatorConfig, joints: JointStates,
                  chosen: np.ndarray, result: Estimates, usable: np.ndarray) -> None:
    """Write every usable wheel's load, velocity and slip of the estimated stamps."""
    wheels = config.wheels
    with progress(len(chosen), 'writing estimates', unit='stamp') as bar:
        for row, index in enumerate(chosen):
            stamp, log_time = joints.stream.stamps[index], joints.log_times[index]
            for w, wheel in enumerate(wheels):
                if not usable[row, w]:
                    continue
                messages = {
                    'load': conversion.build_load_msg(MESSAGES, stamp, wheel,
                                                      result.normal_load[row, w]),
                    'velocity': conversion.build_speed_msg(MESSAGES, stamp, wheel,
                                                           result.speed[row, w]),
                    'slip': conversion.build_slip_msg(
                        MESSAGES, stamp, wheel, result.slip_ratio[row, w],
                        result.slip_angle[row, w], result.camber[row, w])}
                for kind in OUTPUTS:
                    writer.write(topics.wheel_topic(ns, wheel, kind), log_time,
                                 serialize(messages[kind]))
            bar.update()


def observed_topics(ns: str, config: EstimatorConfig,
                    observed: Optional[ObservedForces]) -> List[str]:
    """Return the observed-force topics that ``observed`` has values for."""
    if observed is None:
        return []
    names = []
    if np.isfinite(observed.longitudinal).any():
        names.append(topics.wheel_topic(ns, 'vehicle', 'observed_force'))
    names += [topics.wheel_topic(ns, axle, 'observed_force')
              for axle, values in zip(topics.AXLES, (observed.front, observed.rear))
              if np.isfinite(values).any()]
    names += [topics.wheel_topic(ns, wheel, 'observed_force')
              for w, wheel in enumerate(config.wheels)
              if np.isfinite(observed.wheel_fx[:, w]).any()]
    return names


def run(args: argparse.Namespace) -> Summary:
    """Estimate the bag ``args.input`` into ``args.out``; return what was done."""
    check_output_dir(args.out, args.overwrite, 'metadata.yaml', 'a bag')
    try:
        config, ignored = config_from_params_file(args.params_file, args.node_name)
    except ParamsFileError as error:
        raise ToolError(str(error)) from None
    if ignored:
        warn(TOOL, f'{args.params_file}: ignored key(s) that are no parameter of '
             f'{args.node_name}: {", ".join(ignored)}')
    names = {'joint_states': args.joint_states, 'imu': args.imu, 'odom': args.odom}
    summary = Summary()
    with BagReader(args.input) as bag:
        joints, imu, odom = read_inputs(bag, names, config)
        for stream in (joints.stream, imu, odom):
            if stream.rejected:
                warn(TOOL, f'{args.input}: topic {stream.topic}: {stream.rejected} message(s) '
                     f'rejected; first: {stream.first_problem}')
        for text, count in joints.missing.items():
            warn(TOOL, f'{args.input}: topic {joints.stream.topic}: joint {text} missing '
                 f'from {count} message(s): no output for its wheel there')
        if not joints.stream.stamps:
            raise BagError(args.input, 'has no usable message', joints.stream.topic)
        chosen, result, usable, inputs = estimate_all(config, joints, imu, odom, summary)
        observed = observe_all(config, joints, chosen, result, inputs, usable) \
            if result is not None else None
        own = [topics.wheel_topic(args.namespace, w, k) for w in config.wheels
               for k in OUTPUTS] + observed_topics(args.namespace, config, observed)
        replaced = [topic for topic in own if topic in bag.topics]
        if replaced:
            warn(TOOL, f'{args.input}: replacing the recorded {", ".join(replaced)}')
        with atomic_directory(args.out) as staging, \
                BagWriter(staging, args.storage) as writer:
            for topic in own:
                writer.add_topic(topic, topics.TOPIC_TYPES[topic.rsplit('/', 1)[1]])
            summary.copied = copy_topics(bag, writer, own)
            if result is not None:
                write_outputs(writer, args.namespace, config, joints, chosen, result, usable)
                write_observed(writer, args.namespace, config, joints, chosen, observed)
    return summary


def parse_args(argv: Optional[Sequence[str]]) -> argparse.Namespace:
    """Parse the command line."""
    parser = bag_to_bag_parser(TOOL, __doc__, 'bag with the standard topics',
                               'bag to write: IN with W/slip, W/load, W/velocity added')
    parser.add_argument('--params-file', type=Path, required=True,
                        help="ROS params YAML with the estimator's parameters (its "
                        f'{NODE_NAME} or /** section), e.g. config/vehicle_pair.yaml')
    parser.add_argument('--node-name', type=node_name, default=NODE_NAME,
                        help=f'node whose section of the file to read (default {NODE_NAME})')
    parser.add_argument('--joint-states', default='/joint_states',
                        help='JointState topic (default /joint_states)')
    parser.add_argument('--imu', default='/imu', help='Imu topic (default /imu)')
    parser.add_argument('--odom', default='/odom', help='Odometry topic (default /odom)')
    parser.add_argument('--namespace', type=namespace, default='',
                        help='namespace of the W/* topics written (default: none)')
    return parser.parse_args(argv)


def report(args: argparse.Namespace, summary: Summary) -> str:
    """Return the closing line: stamps estimated, skipped and why, alignment outcomes."""
    ways = '; '.join(
        f'{kind} ' + ', '.join(f'{count} {name}' for name, count in outcomes.items() if count)
        for kind, outcomes in summary.outcomes.items())
    skipped = summary.stamps - summary.estimated
    why = ', '.join(f'{count} with stale {kind}' for kind, count in summary.stale.items()
                    if count)
    return (f'{args.out}: {summary.estimated} of {summary.stamps} joint_states stamps '
            f'estimated ({summary.wheel_outputs} wheel outputs, {summary.airborne} airborne)'
            + (f', {skipped} skipped ({why})' if skipped else '')
            + f'; aligned: {ways}; {summary.copied} messages of other topics copied')


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the tool; return the process exit code."""
    args = parse_args(argv)
    try:
        with sigterm_as_interrupt():
            summary = run(args)
    except (BagError, ToolError, OSError) as error:
        return fail(TOOL, error)
    except KeyboardInterrupt:  # the staged bag is removed on the way out
        return interrupted(TOOL)
    print(report(args, summary))
    return 0


if __name__ == '__main__':
    sys.exit(main())
