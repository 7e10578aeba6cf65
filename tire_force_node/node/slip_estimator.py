"""
The slip estimator node: a car's standard topics in, the force node's per-wheel inputs out.

Subscribes (relative names, remappable) ``joint_states`` (sensor_msgs/JointState),
``imu`` (sensor_msgs/Imu) and ``odom`` (nav_msgs/Odometry), and publishes for each wheel W
of ``wheels`` ``W/load``, ``W/velocity`` and ``W/slip``, in that order, stamped with the
joint_states stamp: exactly the inputs ``tire_force_node`` takes. It also publishes the
forces observed from the car's motion, ``vehicle``, ``front_axle``, ``rear_axle`` and
``W/observed_force``, where their parameters are given
(:mod:`tire_force_node.node.observed_publisher`: the offline tool's equations with a causal
differentiator, and its message fields).

Inputs are aligned by header stamp, not by arrival
(:class:`tire_force_node.estimation.alignment.LiveAligner`): a joint_states message waits
until the IMU and the odometry each have a sample at or after its stamp, or ``max_wait``
on the steady clock, and then takes the sample of its stamp or the interpolation between
the two around it; the estimate is :func:`tire_force_node.estimation.estimate` on that one
row. Both are the offline tool's code, so for a stack that stamps its three topics alike
the outputs equal ``tire_force_estimate``'s. Stale IMU or odometry means no output for that
message; that, missing joints and rejected messages are counted and reported on
``/diagnostics`` (:mod:`tire_force_node.node.estimator_diagnostics`), as are the
joint_states lost on the way (gaps in their writers' publication sequence numbers, else in
their stamps: :mod:`tire_force_node.node.stamp_gaps`).
A joint_states stamp older than the one before is a backwards time jump (a looped bag, a
simulator reset): the messages and samples of the old time are dropped, and the node goes
on with the new.

The executor takes one message per subscription per wait round; the IMU comes at twice
the joint_states rate, so on a busy machine its samples would queue up behind and a
joint_states message would find them "late". Each callback therefore takes every IMU and
odometry sample already waiting (:func:`tire_force_node.node.raw_endpoints.take_waiting`)
before it decides anything; a joint_states callback takes the joint_states waiting too,
and the messages released together are estimated as one block (the offline tool's rows:
the same numbers), so a node that fell behind catches up at less cost per cycle.

Parameters follow the force node's pattern: a set is validated as a whole in the on-set
callback (:func:`tire_force_node.estimation.build_config`), which prepares the new immutable
config; the post-set callback swaps it in. A message uses the config of its arrival. With
``publish_markers`` the node also draws the force node's ``W/force`` as arrows
(:mod:`tire_force_node.node.force_markers`).
"""

from __future__ import annotations

import argparse
from collections import OrderedDict
from functools import partial
import os
import sys
import time
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState
from tire_force_node.estimation import build_config, estimate, EstimatorConfig
from tire_force_node.estimation.alignment import HELD, LiveAligner, Released, SampleBuffer, STALE
from tire_force_node.estimation.body_motion import BodyMotion
from tire_force_node.estimation.estimator import aligned_inputs
from tire_force_node.estimation.joints import JointReader, WheelJoints
from tire_force_node.estimation.parameters import (check_geometry, check_wheels, default_value,
                                                   FRONT_ROLL_SHARE, GLOBALS, specs_for)
from tire_force_node.messages import conversion, vehicle
from tire_force_node.node.config_file import scalar
from tire_force_node.node.diagnostics import Throttle
from tire_force_node.node.estimator_diagnostics import EstimatorCounters, status
from tire_force_node.node.estimator_parameters import descriptor
from tire_force_node.node.force_markers import arrows
from tire_force_node.node.observed_publisher import ObservedPublisher
from tire_force_node.node.pair_parameter_service import estimator_services
from tire_force_node.node.raw_endpoints import (MAX_SENSOR_BYTES, NO_PUBLISHER_EVENTS,
                                                NO_SUBSCRIPTION_EVENTS, qos_profile,
                                                read_input, take_waiting)
from tire_force_node.node.serve import serve
from tire_force_node.node.stamp_gaps import StampGaps
from visualization_msgs.msg import MarkerArray

NODE_NAME = 'tire_slip_estimator'
DIAGNOSTICS_PERIOD_S = 1.0
LOG_THROTTLE_S = 5.0
#: Input history: a second of 200 Hz IMU would not fit 5; a busy executor must not drop.
INPUT_DEPTH = 100
OUTPUT_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
#: Shortest wait timer, s (a deadline already passed fires at once, not in a busy loop).
MIN_WAIT_S = 0.0002
#: How many cycles' steering angles the force arrows can look up by stamp.
STEERING_KEPT = 200
#: One wheel's outputs of a cycle: (wheel, slip ratio, slip angle rad, camber rad, normal
#: load N, wheel-plane speed m/s).
CycleInput = Tuple[str, float, float, float, float, float]


def _ns(seconds: float) -> int:
    return int(round(seconds * conversion.NS_PER_S))


class SlipEstimator(Node):
    """Estimate per-wheel slip, load and speed from joint_states, imu and odom."""

    def __init__(self, node_name: str = NODE_NAME, **kwargs: Any) -> None:
        """
        Declare the parameters and create the topics.

        Raises ``ValueError`` or an rclpy ``ParameterException`` naming the parameter when
        a value given at start (params file, ``-p``) is invalid.
        """
        services = kwargs.pop('start_parameter_services', True)
        super().__init__(node_name, start_parameter_services=False, **kwargs)
        self._declaring = True
        self._prepared: Optional[Tuple[Dict[str, Any], EstimatorConfig]] = None
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        wheels = check_wheels(self.declare_parameter(
            'wheels', GLOBALS['wheels'].default, descriptor(GLOBALS['wheels'])).value)
        self._specs = specs_for(wheels)
        values: Dict[str, Any] = {'wheels': wheels}
        for name, spec in self._specs.items():
            if name == FRONT_ROLL_SHARE:  # its default needs a valid geometry
                check_geometry(values)
            if name != 'wheels':
                values[name] = self.declare_parameter(name, default_value(spec, values),
                                                      descriptor(spec)).value
        self._config = build_config(values)
        self._declaring = False
        for name in sorted(self._parameter_overrides):
            if not self.has_parameter(name):
                self.get_logger().warning(f'parameter override {name!r} matches no parameter '
                                          'of this node: ignored')
        if services:  # rclpy's, knowing the force node's names (ros2 param load of the pair)
            self._parameter_service = estimator_services(self, wheels)
        config = self._config
        self._reader = JointReader(config)
        self._motion = BodyMotion(config)
        self._observed = ObservedPublisher(self, OUTPUT_QOS)
        self._aligner: LiveAligner = LiveAligner(
            SampleBuffer(_ns(config['imu_timeout']), vehicle.IMU_WIDTH),
            SampleBuffer(_ns(config['odom_timeout']), vehicle.ODOM_WIDTH,
                         config['odom_alignment'] == 'latest'),
            config['max_wait'])
        self.counters = EstimatorCounters(airborne=dict.fromkeys(wheels, 0))
        self._throttle = Throttle(LOG_THROTTLE_S)
        self._configure_observed(config)
        self._reported = self.counters.snapshot()
        self._outputs = {wheel: [self.create_publisher(msg_type, f'{wheel}/{kind}', OUTPUT_QOS,
                                                       event_callbacks=NO_PUBLISHER_EVENTS)
                                 for kind, msg_type in (('load', WrenchStamped),
                                                        ('velocity', TwistStamped),
                                                        ('slip', Vector3Stamped))]
                         for wheel in wheels}
        inputs = qos_profile('best_effort', INPUT_DEPTH)
        # Raw bytes, read by the messages room (rclpy's Imu and Odometry objects cost more
        # than the rest of a sample's handling); no QoS event handlers, as the force node's.
        self._sensors = [
            (self.create_subscription(Imu, 'imu', self._on_imu, inputs, raw=True,
                                      event_callbacks=NO_SUBSCRIPTION_EVENTS), self._add_imu),
            (self.create_subscription(Odometry, 'odom', self._on_odom, inputs, raw=True,
                                      event_callbacks=NO_SUBSCRIPTION_EVENTS),
             self._add_odom)]
        self._joint_stamps = StampGaps()
        self._joint_states = self.create_subscription(
            JointState, 'joint_states', self._on_joint_states, inputs,
            event_callbacks=NO_SUBSCRIPTION_EVENTS)
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._wait_timer = self.create_timer(1.0, self._on_wait_timer, clock=self._steady,
                                             autostart=False)
        self._diagnostics = self.create_publisher(DiagnosticArray, '/diagnostics', 10,
                                                  event_callbacks=NO_PUBLISHER_EVENTS)
        self._reported_at = self.get_clock().now().nanoseconds
        self.create_timer(DIAGNOSTICS_PERIOD_S, self._publish_diagnostics)
        self._forces: List[Optional[Tuple[float, float]]] = [None] * len(wheels)
        self._force_stamps: List[int] = [0] * len(wheels)
        self._steering: 'OrderedDict[int, Any]' = OrderedDict()
        #: Called with [(stamp, per-wheel inputs)] of the cycles of a block, before their
        #: W/slip, W/load, W/velocity are published (the pipeline hands them to its force
        #: node: :mod:`tire_force_node.node.pipeline`).
        self.on_cycles: Optional[Callable[[List[Tuple[int, List[CycleInput]]]], None]] = None
        if config['publish_markers']:
            self._markers = self.create_publisher(MarkerArray, 'markers', 10)
            for index, wheel in enumerate(wheels):
                self.create_subscription(WrenchStamped, f'{wheel}/force',
                                         partial(self._on_force, index), OUTPUT_QOS)
            self.create_timer(1.0 / config['marker_rate'], self._publish_markers)
        self.get_logger().info(f'wheels {", ".join(wheels)}; waiting for joint_states, imu '
                               'and odom')

    @property
    def config(self) -> EstimatorConfig:
        """Return the parameter set messages are estimated with now."""
        return self._config

    # Parameters -------------------------------------------------------------------------

    def _validate_parameters(self, parameters: List[Parameter]) -> SetParametersResult:
        """On-set callback: check a set as a whole and prepare its config."""
        try:
            if self._declaring:
                for parameter in parameters:
                    spec = GLOBALS['wheels'] if parameter.name == 'wheels' else \
                        getattr(self, '_specs', {}).get(parameter.name)
                    if spec is not None:
                        spec.check(parameter.value)
                return SetParametersResult(successful=True)
            changes = {p.name: p.value for p in parameters if p.name in self._specs}
            if changes:
                self._prepared = (changes, build_config({**self._config.values, **changes}))
            return SetParametersResult(successful=True)
        except ValueError as error:
            return SetParametersResult(successful=False, reason=str(error))

    def _apply_parameters(self, parameters: List[Parameter]) -> None:
        """Post-set callback: the set was accepted; swap in the config built for it."""
        if self._declaring:
            return
        changes = {p.name: p.value for p in parameters if p.name in self._specs}
        if not changes:
            return
        prepared, self._prepared = self._prepared, None
        if prepared is None or prepared[0] != changes:
            prepared = (changes, build_config({**self._config.values, **changes}))
        config = self._config = prepared[1]
        self._reader = JointReader(config)
        self._motion = BodyMotion(config)  # a new set starts the observers afresh
        self._configure_observed(config)
        self._aligner.imu.timeout_ns = _ns(config['imu_timeout'])
        self._aligner.odom.timeout_ns = _ns(config['odom_timeout'])
        self._aligner.odom.causal = config['odom_alignment'] == 'latest'
        self._aligner.max_wait_s = config['max_wait']

    def _configure_observed(self, config: EstimatorConfig) -> None:
        """Start the observed forces of ``config``; say once what its parameters leave out."""
        text = self._observed.configure(config)
        if text and text != self.counters.unobserved:
            self.get_logger().warning(f'observed forces: {text}')
        self.counters.unobserved = text

    # Inputs -----------------------------------------------------------------------------

    def _problem(self, counter: str, text: str) -> None:
        """Count a problem under ``counter`` and log it, throttled."""
        setattr(self.counters, counter, getattr(self.counters, counter) + 1)
        self.counters.last_problem = text
        log, suppressed = self._throttle.ready(counter, time.monotonic())
        if log:
            more = f' ({suppressed} more since the last report)' if suppressed else ''
            self.get_logger().warning(text + more)

    def _add_sensor(self, topic: str, buffer: SampleBuffer, read: Any, data: bytes) -> None:
        setattr(self.counters, topic, getattr(self.counters, topic) + 1)
        try:
            stamp, row = read_input(data, *read, max_bytes=MAX_SENSOR_BYTES)
        except conversion.InputError as error:
            self._problem('rejected', f'{topic} rejected: {error}')
            return
        buffer.add(stamp, row)

    def _add_imu(self, data: bytes) -> None:
        self._add_sensor('imu', self._aligner.imu,
                         (vehicle.imu_from_cdr, Imu, vehicle.imu_from_msg), data)

    def _add_odom(self, data: bytes) -> None:
        self._add_sensor('odom', self._aligner.odom,
                         (vehicle.odom_from_cdr, Odometry, vehicle.odom_from_msg), data)

    def _take_sensors(self) -> None:
        """Take every IMU and odometry sample waiting (see the module's docstring)."""
        for subscription, add in self._sensors:
            for msg in take_waiting(subscription):
                add(msg)

    def _on_imu(self, data: bytes) -> None:
        self._add_imu(data)
        self._take_sensors()
        self._release()

    def _on_odom(self, data: bytes) -> None:
        self._add_odom(data)
        self._take_sensors()
        self._release()

    def _on_joint_states(self, msg: JointState, info: Dict[str, Any]) -> None:
        self._take_sensors()
        self._add_joint_states(msg, info)
        # Behind (a stall, a busy machine), the messages waiting are taken now and answered
        # as one block (one estimate, one force evaluation): a backlog costs less per cycle
        # than the cycles that made it, and the node catches up.
        for waiting, waiting_info in take_waiting(self._joint_states, INPUT_DEPTH, info=True):
            self._add_joint_states(waiting, waiting_info)
        self._take_sensors()
        self._release()

    def _add_joint_states(self, msg: JointState, info: Dict[str, Any]) -> None:
        """Check one joint_states message and queue it for its IMU and odometry."""
        self.counters.joint_states += 1
        sequence = info.get('publication_sequence_number') or 0
        try:
            stamp, names, velocity, position = vehicle.joint_state_from_msg(msg)
        except conversion.InputError as error:
            self._joint_stamps.see(0, sequence)  # received: no gap in the numbers
            self._problem('rejected', f'joint_states rejected: {error}')
            return
        if self._joint_stamps.see(stamp, sequence):
            dropped = self._aligner.forget_after(stamp)
            self._steering.clear()
            # Its steps of state (w', attitude filter, observer) start afresh: stepped by a
            # negative time they would stand still until the new time passed the old.
            self._motion = BodyMotion(self._motion.config)
            self._problem('time_jumps', f'joint_states at {_stamp_text(stamp)} is older than '
                          'the one before: time jumped back; inputs of the old time dropped '
                          f'({dropped} waiting joint_states)')
        self.counters.missed_joint_states = self._joint_stamps.missed
        joints = self._reader.read(names, velocity, position)
        effort = self._reader.efforts(names, msg.effort)
        self._aligner.push(stamp, self._now_s(), (self._config, joints, effort))

    def _now_s(self) -> float:
        return self._steady.now().nanoseconds / conversion.NS_PER_S

    def _on_wait_timer(self) -> None:
        self._wait_timer.cancel()
        self._release()

    def _release(self) -> None:
        """Answer every joint_states message that is decided; time the next one's wait."""
        now = self._now_s()
        self._answer(self._aligner.release(now))
        deadline = self._aligner.next_deadline()
        if deadline is not None:
            self._wait_timer.timer_period_ns = _ns(max(deadline - now, MIN_WAIT_S))
            self._wait_timer.reset()

    def _answer(self, items: Sequence[Released]) -> None:
        """Answer released messages in stamp order: a run of one config as one block."""
        block: List[Released] = []
        for item in items:
            config = item.payload[0]
            if not self._has_output(item):
                continue
            if block and block[0].payload[0] is not config:
                self._publish(block)
                block = []
            block.append(item)
        if block:
            self._publish(block)

    def _has_output(self, item: Released) -> bool:
        """Count and say a released message's problems; False: it gets no output."""
        config, joints, _ = item.payload
        at = _stamp_text(item.stamp_ns)
        if item.waited_out:
            self._problem('waited_out', f'joint_states at {at} waited max_wait '
                          f'{config["max_wait"]:g} s for IMU and odometry at or after its stamp')
        stale = [name for name, outcome in (('imu', item.imu_outcome),
                                            ('odom', item.odom_outcome)) if outcome == STALE]
        for name in stale:
            self._problem(f'stale_{name}', f'joint_states at {at}: no {name} within '
                          f'{name}_timeout {config[name + "_timeout"]:g} s: no output')
        if stale:
            return False
        if HELD in (item.imu_outcome, item.odom_outcome):
            self.counters.held += 1
        if joints.missing:
            self._problem('missing_joints', f'joint_states at {at}: missing '
                          f'{", ".join(joints.missing)}: no output for its wheel')
        return True

    def _publish(self, items: Sequence[Released]) -> None:
        """Estimate and publish messages of one config (in stamp order) as one block."""
        config = items[0].payload[0]
        if self._motion.config is not config:  # a message of the set before the last one
            self._motion = BodyMotion(config)
            self._configure_observed(config)
        joints: List[WheelJoints] = [item.payload[1] for item in items]
        stamps = [item.stamp_ns for item in items]
        # Rows of N instants, as the offline tool's: the same steps, the same numbers.
        inputs = aligned_inputs(self._motion, np.array(stamps, dtype=np.int64),
                                np.stack([j.velocity for j in joints]),
                                np.stack([j.steering for j in joints]),
                                np.stack([item.imu for item in items]),
                                np.stack([item.odom for item in items]))
        result = estimate(config, inputs)
        cycles = []
        for row, (stamp, wheels) in enumerate(zip(stamps, joints)):
            cycles.append((stamp, [
                (wheel, float(result.slip_ratio[row, w]), float(result.slip_angle[row, w]),
                 float(result.camber[row, w]), float(result.normal_load[row, w]),
                 float(result.speed[row, w]))
                for w, wheel in enumerate(config.wheels) if wheels.usable[w]]))
            for w, wheel in enumerate(config.wheels):
                if wheels.usable[w] and result.airborne[row, w]:
                    self.counters.airborne[wheel] += 1
        self.counters.cycles += len(items)
        # The pipeline's forces go out first: a controller waits for W/force, not W/slip.
        if self.on_cycles is not None:
            self.on_cycles(cycles)
        for row, (stamp, cycle) in enumerate(cycles):
            for wheel, kappa, alpha, camber, normal_load, speed in cycle:
                load, velocity, slip = self._outputs[wheel]
                # Serialized here (the messages conversion's bytes): rclpy objects cost more.
                load.publish(conversion.load_cdr(stamp, wheel, normal_load))
                velocity.publish(conversion.speed_cdr(stamp, wheel, speed))
                slip.publish(conversion.slip_cdr(stamp, wheel, kappa, alpha, camber))
            self._observed.publish(stamp, inputs.row(row), items[row].payload[2],
                                   result.normal_load[row:row + 1], joints[row].usable)
            self._steering[stamp] = joints[row].steering
        while len(self._steering) > STEERING_KEPT:
            self._steering.popitem(last=False)

    # Force arrows -------------------------------------------------------------------------

    def _on_force(self, index: int, msg: WrenchStamped) -> None:
        self._forces[index] = (msg.wrench.force.x, msg.wrench.force.y)
        self._force_stamps[index] = conversion.stamp_ns(msg.header)

    def _publish_markers(self) -> None:
        config = self._config
        latest = next(reversed(self._steering.values()), None)
        steering = [float(self._steering.get(stamp, latest)[i]) if latest is not None else 0.0
                    for i, stamp in enumerate(self._force_stamps)]
        self._markers.publish(arrows(
            config['marker_frame'], self.get_clock().now().to_msg(),
            list(zip(config.x.tolist(), config.y.tolist())), self._forces, steering,
            config['marker_scale']))

    # Diagnostics --------------------------------------------------------------------------

    def _publish_diagnostics(self) -> None:
        now = self.get_clock().now()
        period_s = (now.nanoseconds - self._reported_at) / 1e9
        self._reported_at = now.nanoseconds
        array = DiagnosticArray()
        array.header.stamp = now.to_msg()
        array.status.append(status(self.get_fully_qualified_name().lstrip('/'),
                                   self._config.wheels, self.counters, self._reported,
                                   period_s))
        self._reported = self.counters.snapshot()
        self._diagnostics.publish(array)


def _stamp_text(stamp_ns: int) -> str:
    sec, nanosec = conversion.stamp_fields(stamp_ns)
    return f'stamp {sec}.{nanosec:09d}'


DESCRIPTION = """\
The slip estimator: a car's standard topics in, tire_force_node's per-wheel inputs out.

Topics, relative to the node's namespace (remap with -r joint_states:=/my/joints):
  in  joint_states   sensor_msgs/JointState: W.joint velocities (rad/s), W.steering_joint
                     positions (rad)
  in  imu            sensor_msgs/Imu: linear_acceleration = specific force (REP 145),
                     angular_velocity = body rates, orientation when provided
  in  odom           nav_msgs/Odometry: twist in the child frame (vx, vy, yaw rate),
                     the pose's roll and pitch
  out W/load         geometry_msgs/WrenchStamped, wrench.force.z = normal load (N)
  out W/velocity     geometry_msgs/TwistStamped, twist.linear.x = wheel-plane speed (m/s)
  out W/slip         geometry_msgs/Vector3Stamped: slip ratio, slip angle (rad), camber (rad)
  out vehicle/observed_force, front_axle/observed_force, rear_axle/observed_force,
      W/observed_force
                     geometry_msgs/WrenchStamped: forces observed from the motion
                     (docs/estimation.md), where their parameters are given
  out markers        visualization_msgs/MarkerArray of W/force arrows (publish_markers)
  out /diagnostics   diagnostic_msgs/DiagnosticArray at 1 Hz
Outputs carry the joint_states stamp; IMU and odometry are taken at that stamp."""


def _parser() -> argparse.ArgumentParser:
    lines = ['Parameters (default, unit):']
    for name, spec in specs_for().items():
        if spec.default is not None:
            lines.append(f'  {name} = {scalar(spec.default)}'
                         + (f' ({spec.unit})' if spec.unit else ''))
    result = argparse.ArgumentParser(
        prog=NODE_NAME, add_help=False, allow_abbrev=False,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        usage=f'{NODE_NAME} [-h] [--ros-args ROS_ARGUMENTS... [--]]',
        description=DESCRIPTION + '\n\n' + '\n'.join(lines),
        epilog='Every parameter with its meaning, unit and range: config/vehicle_pair.yaml '
               'and docs/estimation.md.')
    result.add_argument('-h', '--help', action='store_true', help='show this help and exit')
    return result


def main(args: Optional[Sequence[str]] = None) -> int:
    """Run the node until SIGINT or SIGTERM; return the exit status (1: bad parameters)."""
    # The force node pairs each slip with the load sent before it: publish synchronously,
    # so that W/load reaches it before W/slip (as tire_force_replay does).
    os.environ.setdefault('RMW_FASTRTPS_PUBLICATION_MODE', 'SYNCHRONOUS')
    return serve(list(sys.argv if args is None else args), NODE_NAME, SlipEstimator, _parser)
