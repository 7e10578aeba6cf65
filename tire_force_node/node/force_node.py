"""
The tire-force node: per-wheel slip and load in, ``WrenchStamped`` tire forces out.

For each wheel W of the parameter ``wheels``, relative to the node's namespace:

* in ``W/slip`` (``geometry_msgs/Vector3Stamped``): x = slip ratio, y = slip angle (rad),
  z = camber (rad);
* in ``W/load`` (``geometry_msgs/WrenchStamped``): wrench.force.z = normal load Fz (N);
* in ``W/velocity`` (``geometry_msgs/TwistStamped``, optional): twist.linear.x = wheel-plane
  speed (m/s); the parameter ``speed`` for a slip with no velocity within
  ``velocity_timeout`` of it;
* out ``W/force`` (``geometry_msgs/WrenchStamped``): one message per accepted slip message
  with a fresh load, stamped with the slip's stamp, frame ``W.frame_id``, force (Fx, Fy, Fz)
  in N and torque (0, 0, Mz) in N*m; with ``publish_all_models`` also ``W/force/<model>``.

Inputs are taken and outputs sent as serialized bytes (:mod:`tire_force_node.messages.cdr`, read
and written by :mod:`tire_force_node.messages.conversion`): rclpy's message objects cost more than
the rest of a message's handling. ``/diagnostics`` gets one status per wheel at 1 Hz,
with the peers that cannot exchange messages with the wheel's topics, one wheel checked
per period in turn (:mod:`tire_force_node.node.endpoint_check`, which is why the endpoints
have no rclpy QoS event handlers). The node knows no model's equations: it is generic
over :data:`tire_force_node.models.MODEL_CLASSES` (see
:mod:`tire_force_node.node.parameters`). Parameter sets are validated as a whole in the
on-set callback, which builds the new immutable :class:`NodeState`; it replaces the old
one in the post-set callback, once rclpy has accepted the set. Messages and parameter
services run in one SingleThreadedExecutor, so a message sees either the old or the new
state. A wheel's or axle's override of a model parameter (``rear_left.mf61.tir_file``) gives
that wheel its own model object; a batch calls each object once, on its wheels' slips.

A slip is paired with the load and speed of its own stamp
(:mod:`tire_force_node.messages.pairing`); when the executor takes it before a load or
speed of its stamp that is due, it is held until that arrives, a newer one arrives, or
``load_timeout`` has passed on the steady clock (the loads waiting in the middleware are
taken before that is decided). A held slip whose own load or speed was lost on the way
is dropped and counted (``unpaired``), never answered with another cycle's. Gaps in the
writer's numbers of a wheel's slips (else in their stamps) count those never seen
(``missed_slips``); a slip older than the wheel's previous one is a time jump back (a
looped bag, a simulator reset): the wheel forgets its old time's inputs (``time_jumps``).

Accepted slips are queued with the state of their arrival and answered in batches (one
vectorized model call per batch, :mod:`tire_force_node.node.batch`): when the batch holds
``batch_size`` slips (at most one per wheel), when a wheel's next slip comes, before a
parameter change is applied, or BATCH_WAIT_S after the first queued slip, whichever comes
first.
"""

from __future__ import annotations

from functools import partial
import math
import sys
import time
from typing import Any, Dict, List, Optional, Sequence, Set, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistStamped, Vector3Stamped, WrenchStamped
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher

from tire_force_node.common.text import one_line
from tire_force_node.messages import conversion
from tire_force_node.models import TireModel
from tire_force_node.node import batch
from tire_force_node.node.diagnostics import Throttle, wheel_status, WheelCounters
from tire_force_node.node.graph_watch import GraphWatch
from tire_force_node.node.pair_parameter_service import force_node_services
from tire_force_node.node.parameters import (check_wheels, NodeState, ParameterTable,
                                             setting_descriptor, SETTINGS)
from tire_force_node.node.raw_endpoints import (NO_PUBLISHER_EVENTS, NO_SUBSCRIPTION_EVENTS,
                                                qos_profile, read_input, take_waiting)
from tire_force_node.node.runtime_overrides import set_with_new_overrides
from tire_force_node.node.serve import serve
from tire_force_node.node.wheel_state import HeldSlip, QueuedSlip, Wheel

NODE_NAME = 'tire_force_node'
DIAGNOSTICS_PERIOD_S = 1.0
#: Longest wait of a queued slip for the other wheels' slips of its cycle, s.
BATCH_WAIT_S = 0.001
#: How often held slips are checked against their deadline (load_timeout), s.
HELD_CHECK_S = 0.0025
#: Most slips a wheel holds for their loads; the oldest is decided when one more comes.
HELD_MAX = 4
#: Shortest time between two log lines about the same problem of the same wheel, s.
LOG_THROTTLE_S = 5.0


class TireForceNode(Node):
    """Compute per-wheel tire forces with the model chosen by the ``model`` parameter."""

    def __init__(self, node_name: str = NODE_NAME, subscribe_inputs: bool = True,
                 **kwargs: Any) -> None:
        """
        Declare the parameters, build every model and create the topics.

        ``subscribe_inputs=False`` (the pipeline, :mod:`tire_force_node.node.pipeline`):
        no input topics; cycles come through :meth:`answer_cycles`.

        Raises ``ValueError`` or an rclpy ``ParameterException`` when a parameter given at
        start (params file, ``-p``) is invalid; the text names the parameter.
        """
        services = kwargs.pop('start_parameter_services', True)
        super().__init__(node_name, start_parameter_services=False, **kwargs)
        # Slips waiting for their batch: at most one per wheel, answered when there are
        # batch_size of them, or BATCH_WAIT_S after the first, whichever is first.
        self._queue: List[QueuedSlip] = []
        self._queued_wheels: Set[str] = set()
        self._flush_armed = False
        self._declaring = True
        self._table: Optional[ParameterTable] = None
        self._prepared: Optional[Tuple[Dict[str, Any], NodeState]] = None
        self._throttle = Throttle(LOG_THROTTLE_S)
        # Registered before any declaration, so values from a params file are validated.
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        wheels = self.declare_parameter('wheels', SETTINGS['wheels'].default,
                                        setting_descriptor(SETTINGS['wheels'])).value
        self._table = ParameterTable(wheels)
        self.declare_parameters('', [d for d in self._table.declarations()
                                     if d[0] != 'wheels'])
        # A wheel's or axle's override exists only where one is given (-p, params file).
        overrides = [name for name in sorted(self._parameter_overrides)
                     if self._table.override(name) is not None]
        self.declare_parameters('', [(name, self._parameter_overrides[name].value,
                                      self._table.override_descriptor(name))
                                     for name in overrides])
        values = {name: self.get_parameter(name).value
                  for name in list(self._table.defaults()) + overrides}
        self._state = self._table.build(values)
        self._declaring = False
        self._warn_unmatched_overrides()
        if services:  # rclpy's, knowing the estimator's names (ros2 param load of the pair)
            self._parameter_service = force_node_services(self, wheels,
                                                          self._set_new_overrides)

        self._clock = self.get_clock()
        input_qos = qos_profile(values['input_reliability'], values['input_depth'])
        self._output_qos = qos_profile(values['output_reliability'], values['output_depth'])
        self._wheels: List[Wheel] = []
        # One-shot (reset when armed, cancelled when fired or flushed), on the steady clock
        # so that it also runs when simulated time stands still.
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._flush_timer = self.create_timer(BATCH_WAIT_S, self._on_flush_timer,
                                              clock=steady, autostart=False)
        # Runs while a slip is held for its load (periodic, cancelled when none is).
        self._held_timer = self.create_timer(HELD_CHECK_S, self._on_held_timer,
                                             clock=steady, autostart=False)
        self._held_armed = False
        for name in self._table.wheels:
            wheel = Wheel(name)
            wheel.force = self._output_publisher(f'{name}/force')
            self._wheels.append(wheel)
            if not subscribe_inputs:
                continue
            # Loads before slips: when both are queued the executor takes the load first.
            wheel.subscriptions = [
                self.create_subscription(msg_type, f'{name}/{topic}', partial(callback, wheel),
                                         input_qos, raw=True,
                                         event_callbacks=NO_SUBSCRIPTION_EVENTS)
                for msg_type, topic, callback in (
                    (WrenchStamped, 'load', self._on_load),
                    (TwistStamped, 'velocity', self._on_velocity),
                    (Vector3Stamped, 'slip', self._on_slip))]
        self._wheel_named = {wheel.name: wheel for wheel in self._wheels}
        self._sync_model_publishers()
        self._diagnostics = self.create_publisher(DiagnosticArray, '/diagnostics', 10,
                                                  event_callbacks=NO_PUBLISHER_EVENTS)
        self._graph = GraphWatch(self)
        self._reported_at = self._clock.now().nanoseconds
        self.create_timer(DIAGNOSTICS_PERIOD_S, self._publish_diagnostics)
        self.get_logger().info(
            f'model {self._state.active}, wheels {", ".join(self._table.wheels)}')

    @property
    def state(self) -> NodeState:
        """Return the parameter state messages are computed with now."""
        return self._state

    # Parameters -------------------------------------------------------------------------

    def _warn_unmatched_overrides(self) -> None:
        """Log each start value (``-p``, params file) that no declared parameter took."""
        # rclpy holds the overrides addressed to this node (its name or /**) and ignores
        # those no declaration asks for, so a misspelt name would silently run on defaults.
        # Warn rather than fail: a /** section may hold parameters of other nodes too.
        for name in sorted(self._parameter_overrides):
            if not self.has_parameter(name):
                self.get_logger().warning(
                    f'parameter override {name!r} matches no parameter of this node: '
                    'ignored (see tire_force_node --help)')

    def _declarable(self, name: str) -> Optional[ParameterDescriptor]:
        """Return the descriptor of an override not declared yet (set at runtime), or None."""
        if self.has_parameter(name) or self._table.override(name) is None:
            return None
        return self._table.override_descriptor(name)

    def _set_new_overrides(self, parameters: List[Parameter]) -> Optional[SetParametersResult]:
        return set_with_new_overrides(self, self._table, self._state, self._declarable,
                                      parameters)

    def _validate_parameters(self, parameters: List[Parameter]) -> SetParametersResult:
        """
        On-set callback: check a set as a whole and prepare its new state.

        Any exception refuses the set with a one-line, bounded reason: none escapes rclpy's
        service callback (which would end the node).
        """
        try:
            if self._declaring:
                # One value at a time while declaring; the full build follows.
                for parameter in parameters:
                    if parameter.name == 'wheels':
                        check_wheels(parameter.value)
                    elif self._table is not None and self._table.manages(parameter.name):
                        self._table.check_value(parameter.name, parameter.value)
                return SetParametersResult(successful=True)
            changes = {p.name: p.value for p in parameters if self._table.manages(p.name)}
            if changes:
                self._prepared = (changes, self._table.update(self._state, changes))
            return SetParametersResult(successful=True)
        except Exception as error:  # whatever the validation raises refuses the set
            self._restore_time_source(parameters)
            reason = str(error) if isinstance(error, ValueError) else \
                f'{type(error).__name__}: {error}'
            return SetParametersResult(successful=False, reason=one_line(reason))

    def _restore_time_source(self, parameters: List[Parameter]) -> None:
        # rclpy's TimeSource applies use_sim_time in its own on-set callback, which runs
        # before this one; undo that when this callback rejects the set it came in.
        if not self._declaring and any(p.name == 'use_sim_time' for p in parameters):
            self._time_source.ros_time_is_active = self.get_parameter('use_sim_time').value

    def _apply_parameters(self, parameters: List[Parameter]) -> None:
        """Post-set callback: the set was accepted; swap in the state built for it."""
        if self._declaring:
            return
        changes = {p.name: p.value for p in parameters if self._table.manages(p.name)}
        if not changes:
            return
        prepared, self._prepared = self._prepared, None
        if prepared is None or prepared[0] != changes:
            # Not prepared by the on-set callback for this very set: build it now.
            prepared = (changes, self._table.update(self._state, changes))
        self._flush()  # queued slips came before the change: answer them as they were
        old, self._state = self._state, prepared[1]
        if old.active != self._state.active:
            self.get_logger().info(f'model: {old.active} -> {self._state.active}')
        if old.publish_all_models != self._state.publish_all_models:
            self._sync_model_publishers()

    def _sync_model_publishers(self) -> None:
        """Create or remove the ``W/force/<model>`` publishers after publish_all_models."""
        for wheel in self._wheels:
            if self._state.publish_all_models and not wheel.per_model:
                wheel.per_model = {model: self._output_publisher(f'{wheel.name}/force/{model}')
                                   for model in self._state.models}
            elif not self._state.publish_all_models:
                for publisher in wheel.per_model.values():
                    wheel.endpoints.pop(publisher, None)
                    self.destroy_publisher(publisher)
                wheel.per_model = {}

    def _output_publisher(self, topic: str) -> Publisher:
        return self.create_publisher(WrenchStamped, topic, self._output_qos,
                                     event_callbacks=NO_PUBLISHER_EVENTS)

    # Inputs -----------------------------------------------------------------------------

    def _on_load(self, wheel: Wheel, data: bytes) -> None:
        wheel.counters.load += 1
        try:
            stamp, normal_load = read_input(data, conversion.load_from_cdr, WrenchStamped,
                                            conversion.load_from_msg)
        except conversion.InputError as error:
            self._problem(wheel, 'rejected_load', f'{wheel.name}/load rejected: {error}')
            return
        if wheel.inputs.set_load(stamp, self._clock.now().nanoseconds, normal_load):
            self._time_jump(wheel, stamp, 'load')
        self._release_if_complete(wheel)

    def _on_velocity(self, wheel: Wheel, data: bytes) -> None:
        wheel.counters.velocity += 1
        try:
            stamp, speed = read_input(data, conversion.speed_from_cdr, TwistStamped,
                                      conversion.speed_from_msg)
        except conversion.InputError as error:
            self._problem(wheel, 'rejected_velocity',
                          f'{wheel.name}/velocity rejected: {error}')
            return
        if wheel.inputs.set_speed(stamp, self._clock.now().nanoseconds, speed):
            self._time_jump(wheel, stamp, 'velocity')
        self._release_if_complete(wheel)

    def _on_slip(self, wheel: Wheel, data: bytes, info: Dict[str, Any]) -> None:
        counters = wheel.counters
        counters.slip += 1
        sequence = info.get('publication_sequence_number') or 0
        try:
            slip = read_input(data, conversion.slip_from_cdr, Vector3Stamped,
                              conversion.slip_from_msg)
        except conversion.InputError as error:
            wheel.slip_stamps.see(0, sequence)  # received: no gap in the numbers
            self._problem(wheel, 'rejected_slip', f'{wheel.name}/slip rejected: {error}')
            return
        if wheel.slip_stamps.see(slip.stamp_ns, sequence):
            self._time_jump(wheel, slip.stamp_ns, 'slip')
        counters.missed_slips = wheel.slip_stamps.missed
        state = self._state
        arrival_ns = self._clock.now().nanoseconds
        previous, wheel.previous_slip_ns = wheel.previous_slip_ns, slip.stamp_ns
        if wheel.held or wheel.inputs.due(slip.stamp_ns, previous, state.load_timeout_ns,
                                          state.velocity_timeout_ns):
            # The state is taken now: a parameter set while it waits does not apply to it.
            wheel.held.append(HeldSlip(slip, arrival_ns, state, previous,
                                       time.monotonic() + state.values['load_timeout']))
            if len(wheel.held) > HELD_MAX:
                self._release(wheel)  # the oldest: decided with what has come
            self._release_if_complete(wheel)
            if wheel.held and not self._held_armed:
                self._held_armed = True
                self._held_timer.reset()
            return
        self._pair(wheel, slip, arrival_ns, state)

    def _time_jump(self, wheel: Wheel, stamp_ns: int, topic: str) -> None:
        """Forget what the wheel holds from before a backwards jump of time to ``stamp_ns``."""
        decided = len(wheel.held)
        while wheel.held:  # decided with the inputs of their own time, before those go
            self._release(wheel)
        wheel.inputs.forget_after(stamp_ns)
        if topic != 'slip':
            wheel.previous_slip_ns = 0
            return  # counted once, at the wheel's slip: the cycle's own clock
        self._problem(wheel, 'time_jumps', f'{wheel.name}/{topic} at {_stamp_text(stamp_ns)} '
                      'is older than the one before: time jumped back; inputs of the old '
                      f'time forgotten ({decided} held slip(s) decided first)')

    def answer_cycles(self, cycles: Sequence[Tuple[int, Sequence[Tuple[
            str, float, float, float, float, float]]]]) -> None:
        """
        Answer cycles [(stamp ns, inputs)] handed over in-process (the pipeline) now.

        Inputs per wheel (name, slip ratio, slip angle rad, camber rad, normal load N, speed
        m/s): what W/slip, W/load, W/velocity carry, answered with the state of now.
        """
        state = self._state
        for stamp_ns, inputs in cycles:
            for name, kappa, alpha, camber, normal_load, speed in inputs:
                wheel = self._wheel_named[name]
                counters = wheel.counters
                counters.slip += 1
                counters.load += 1
                counters.velocity += 1
                if not all(math.isfinite(v) for v in (kappa, alpha, camber, normal_load,
                                                      speed)):
                    self._problem(wheel, 'rejected_slip', f'{name} at {_stamp_text(stamp_ns)}'
                                  ': an input is not finite: no output')
                    continue
                counters.airborne += normal_load <= 0.0
                wheel.speed_source = wheel.velocity_topic
                self._queue.append(QueuedSlip(wheel, state, stamp_ns, batch.Sample(
                    kappa, alpha, normal_load, speed, camber)))
                self._queued_wheels.add(name)
        self._flush()

    def _release_if_complete(self, wheel: Wheel) -> None:
        """Release the held slips, oldest first, while no load or speed of theirs is awaited."""
        while wheel.held:
            oldest = wheel.held[0]
            if wheel.inputs.due(oldest.slip.stamp_ns, oldest.previous_ns,
                                oldest.state.load_timeout_ns, oldest.state.velocity_timeout_ns):
                return
            self._release(wheel)

    def _release(self, wheel: Wheel) -> None:
        """Pair the wheel's oldest held slip with its own load, or drop it if that was lost."""
        held = wheel.held.pop(0)
        if wheel.inputs.lost(held.slip.stamp_ns, held.previous_ns, held.state.load_timeout_ns,
                             held.state.velocity_timeout_ns):
            self._problem(wheel, 'unpaired', f'{wheel.name}/slip at '
                          f'{_stamp_text(held.slip.stamp_ns)}: its own {wheel.name}/load or '
                          'velocity never came (lost on the way): no output')
            return
        self._pair(wheel, held.slip, held.arrival_ns, held.state)

    def _on_held_timer(self) -> None:
        # Loads already waiting in the middleware are taken first: a wait round yields the
        # timer before the subscriptions, and a load that has come must not be missed.
        for wheel in self._wheels:
            if wheel.held:
                for subscription, callback in zip(wheel.subscriptions[:2],
                                                  (self._on_load, self._on_velocity)):
                    for data in take_waiting(subscription):
                        callback(wheel, data)
        now = time.monotonic()
        for wheel in self._wheels:
            if wheel.held and wheel.held[0].deadline_s <= now:
                self._release(wheel)
                self._release_if_complete(wheel)
        if not any(wheel.held for wheel in self._wheels):
            self._held_armed = False
            self._held_timer.cancel()

    def _pair(self, wheel: Wheel, slip: conversion.SlipInput, arrival_ns: int,
              state: NodeState) -> None:
        """Queue a slip with its load and speed by the pairing rule, or count it stale."""
        counters = wheel.counters
        normal_load = wheel.inputs.fresh_load(slip.stamp_ns, arrival_ns, state.load_timeout_ns)
        if normal_load is None:
            self._problem(wheel, 'stale', f'{wheel.name}/slip at {_stamp_text(slip.stamp_ns)} '
                          f'has no {wheel.name}/load within load_timeout '
                          f'{state.values["load_timeout"]:g} s: no output')
            return
        if normal_load <= 0.0:
            counters.airborne += 1
        speed = wheel.inputs.fresh_speed(slip.stamp_ns, arrival_ns, state.velocity_timeout_ns)
        if speed is not None:
            wheel.speed_source = wheel.velocity_topic
        else:
            speed = state.speed
            if wheel.inputs.speed is not None:
                wheel.speed_source = wheel.velocity_stale
                self._problem(wheel, 'stale_velocity', f'{wheel.name}/slip at '
                              f'{_stamp_text(slip.stamp_ns)} has no {wheel.name}/velocity '
                              f'within velocity_timeout {state.values["velocity_timeout"]:g} '
                              f's: parameter speed {speed:g} m/s used')
        if wheel.name in self._queued_wheels:
            self._flush()  # a wheel's second slip: answer the first one now
        self._queue.append(QueuedSlip(wheel, state, slip.stamp_ns, batch.Sample(
            slip.slip_ratio, slip.slip_angle, normal_load, speed, slip.camber)))
        self._queued_wheels.add(wheel.name)
        if len(self._queued_wheels) >= min(state.batch_size, len(self._wheels)):
            self._flush()  # the batch is full
        elif not self._flush_armed:
            self._flush_armed = True
            self._flush_timer.reset()

    def _on_flush_timer(self) -> None:
        self._flush()

    def _flush(self) -> None:
        """Compute and publish every queued slip, one model call per state and model."""
        if self._flush_armed:
            self._flush_armed = False
            self._flush_timer.cancel()
        queue, self._queue = self._queue, []
        self._queued_wheels.clear()
        start = 0
        while start < len(queue):
            end = start + 1
            while end < len(queue) and queue[end].state is queue[start].state:
                end += 1
            self._answer(queue[start:end])
            start = end

    def _answer(self, items: Sequence['QueuedSlip']) -> None:
        """Publish the outputs of queued slips that share one state."""
        state = items[0].state
        samples = [item.sample for item in items]
        inputs = batch.columns(samples)
        models = [state.model_of(item.wheel.name) for item in items]
        results = batch.evaluate_each(models, samples, inputs)
        clamped = batch.clamped_each(models, samples, inputs)
        for item, model, result, names in zip(items, models, results, clamped):
            wheel = item.wheel
            if isinstance(result, str):
                self._model_error(item, model, result)
                continue
            if names:
                self._problem(wheel, 'clamped', f'{wheel.name}/slip at '
                              f'{_stamp_text(item.stamp_ns)}: {", ".join(names)} clamped to '
                              'the model range')
            wheel.force.publish(self._output(item, state, result))
            wheel.counters.outputs += 1
        if not state.publish_all_models:
            return
        for name in state.models:
            models = [state.wheel_models[item.wheel.name][name] for item in items]
            for item, model, result in zip(items, models,
                                           batch.evaluate_each(models, samples, inputs)):
                publisher = item.wheel.per_model.get(name)
                if isinstance(result, str):
                    self._model_error(item, model, result)
                elif publisher is not None:
                    publisher.publish(self._output(item, state, result))

    def _output(self, item: 'QueuedSlip', state: NodeState, forces: batch.Forces) -> bytes:
        return conversion.wrench_stamped_cdr(
            item.stamp_ns, state.frame_id(item.wheel.name), forces[0], forces[1],
            conversion.published_load(item.sample.normal_load), forces[2])

    def _model_error(self, item: 'QueuedSlip', model: TireModel, reason: str) -> None:
        self._problem(item.wheel, 'model_errors', f'{item.wheel.name}: model {model.NAME} '
                      f'failed at {_stamp_text(item.stamp_ns)} ({reason}): no output')

    def _problem(self, wheel: Wheel, counter: str, text: str) -> None:
        """Count a problem of ``wheel`` under ``counter`` and log it, throttled."""
        setattr(wheel.counters, counter, getattr(wheel.counters, counter) + 1)
        wheel.counters.last_problem = text
        log, suppressed = self._throttle.ready(f'{wheel.name}/{counter}', time.monotonic())
        if log:
            # The key is the wheel and counter: the suppressed lines may have other reasons.
            more = (f' ({suppressed} more {counter.replace("_", " ")}, any reason, since the '
                    'last report)' if suppressed else '')
            self.get_logger().warning(text + more)

    # Diagnostics ------------------------------------------------------------------------

    def _publish_diagnostics(self) -> None:
        self._graph.check_endpoints(self._wheels)
        namesakes = self._graph.namesakes()
        now = self._clock.now()
        period_s = (now.nanoseconds - self._reported_at) / 1e9
        self._reported_at = now.nanoseconds
        state = self._state
        node_name = self.get_fully_qualified_name().lstrip('/')
        array = DiagnosticArray()
        array.header.stamp = now.to_msg()
        for wheel in self._wheels:
            array.status.append(wheel_status(
                f'{node_name}: {wheel.name}', wheel.name, state.frame_id(wheel.name),
                state.active, wheel.speed_source, wheel.counters, wheel.reported, period_s,
                namesakes + wheel.mismatches))
            wheel.reported = wheel.counters.snapshot()
        self._diagnostics.publish(array)

    def destroy_node(self) -> None:
        """Answer the held and queued slips, then destroy the node."""
        for wheel in self._wheels:
            while wheel.held:
                self._release(wheel)
        self._flush()
        super().destroy_node()

    def counters(self, wheel: str) -> WheelCounters:
        """Return a copy of the counters of ``wheel`` (for tests and tools)."""
        return next(w for w in self._wheels if w.name == wheel).counters.snapshot()


def _stamp_text(stamp_ns: int) -> str:
    sec, nanosec = conversion.stamp_fields(stamp_ns)
    return f'stamp {sec}.{nanosec:09d}'


def main(args: Optional[Sequence[str]] = None) -> int:
    """Run the node until SIGINT or SIGTERM; return the exit status (see :func:`serve`)."""
    return serve(list(sys.argv if args is None else args), NODE_NAME, TireForceNode)
