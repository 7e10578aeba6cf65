"""
``tire_force_replay``: play a bag's input topics into a live tire_force_node and record it.

The inputs (``W/load``, ``W/velocity``, ``W/slip`` of every wheel of the node) are sent in
header-stamp order, loads and speeds before the slips of the same stamp, as the bag's own
CDR bytes. The tool starts the node (``--params-file``) or talks to a running one
(``--attach``). ``--rate R`` paces the sending at R times the recorded timing; ``--rate 0``
(the default) sends as fast as the node answers. Either way a wheel sends its next stamp
only once the node answered its last slip, so nothing overflows the node's input queues
and each slip meets the load sent with it. ``--switch
T:MODEL`` sets the node's ``model`` parameter through its SetParameters service once every
slip before bag time T (s from the first stamp) is answered.

OUT gets the inputs sent, the node's ``W/force`` outputs (logged at the log time of the slip
each answers), the bag's other topics (e.g. ``W/measured_force``) as they were, and
``/tire_force_replay/active_model``: the node's model and its parameters (with its
wheels' and axles' overrides of them)
(JSON, read back through GetParameters) from each stamp on, which ``tire_force_compare``
follows. The tool predicts with the node's own rules which slips get an answer (valid
values, a fresh load) and prints the slips sent, answered, expected and lost. Its parts:
:mod:`schedule` (what is sent and expected) and :mod:`player` (the node and the ROS
graph: the only rclpy of the offline tools).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
import os
from pathlib import Path
import sys
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

from rcl_interfaces.srv import GetParameters
import rclpy
from rclpy.signals import SignalHandlerOptions
from tire_force_node.bag import topics
from tire_force_node.bag.errors import (BagError, fail, interrupted, sigterm_as_interrupt,
                                        ToolError, warn)
from tire_force_node.bag.options import bag_to_bag_parser, finite, namespace, node_name
from tire_force_node.bag.progress import progress
from tire_force_node.bag.store import (atomic_directory, BagReader, BagWriter, check_output_dir,
                                       deserialize)
from tire_force_node.messages import conversion
from tire_force_node.replay.player import (GRAPH_SETTLE_S, NAMESAKE_SETTLE_S, NAMESAKE_WAIT_S,
                                           NodeProcess, Player, refuse_namesake, watch_namesakes)
from tire_force_node.replay.schedule import (copy_other_topics, expected_answers, Group, Input,
                                             KIND_ORDER, read_inputs, record_message, switch_spec,
                                             switches_within)

TOOL = 'tire_force_replay'
#: Exit code when the replay finished but expected answers never came.
EXIT_LOST = 3


@dataclass
class Stats:
    """Counts of the replay."""

    sent: Dict[str, int] = field(default_factory=lambda: dict.fromkeys(KIND_ORDER, 0))
    expected: int = 0
    answered: int = 0
    lost: int = 0
    #: Answers whose Fz is not that of the load the pairing rule gives their slip.
    other_load: int = 0
    unexpected: int = 0
    behind_s: float = 0.0
    copied: int = 0


class Replay:
    """
    One replay of a bag through a node into an output bag, with per-wheel flow control.

    A wheel sends the inputs of its next stamp only once the node has answered its last
    slip (or that answer timed out and is counted lost). The node takes each wheel's
    inputs in order, so every slip meets exactly the load and speed sent before it, and its
    input queues never hold more than one stamp. A slip the node will find stale has no
    answer to wait for: a parameter-service round trip stands in for it (the executor
    serves ready subscriptions before services), so the next load cannot overtake it.
    A slip the node rejects (NaN, bad stamp) needs no wait: no load changes that.
    """

    def __init__(self, args: argparse.Namespace, player: Player, writer: BagWriter,
                 stats: Stats) -> None:
        """Hold the run's state."""
        self.args, self.player, self.writer, self.stats = args, player, writer, stats
        self.pending: Dict[Tuple[str, int], List[Input]] = {}
        self.deadline: Dict[str, float] = {}
        self.barriers: Dict[str, Any] = {}

    def collect(self) -> None:
        """Write the outputs received so far, matched to the slips they answer."""
        received, self.player.received = self.player.received, []
        for wheel, raw in received:
            message = deserialize(raw, topics.WRENCH_STAMPED)
            stamp = message.header.stamp.sec * conversion.NS_PER_S + \
                message.header.stamp.nanosec
            waiting = self.pending.get((wheel, stamp))
            if waiting:
                slip = waiting.pop(0)
                log_time = slip.log_time
                self.stats.answered += 1
                if message.wrench.force.z != slip.load:
                    self.stats.other_load += 1
                if not waiting:
                    del self.pending[(wheel, stamp)]
            else:
                self.stats.unexpected += 1
                log_time = stamp
            self.writer.write(topics.wheel_topic(self.args.namespace, wheel, 'force'),
                              log_time, bytes(raw))

    def waiting(self, wheel: str) -> bool:
        """Say whether ``wheel`` waits for an answer; count a timed-out one lost."""
        keys = [key for key in self.pending if key[0] == wheel]
        barrier = self.barriers.get(wheel)
        if (keys or barrier is not None) and time.monotonic() > self.deadline[wheel]:
            for key in keys:
                self.stats.lost += len(self.pending.pop(key))
            self.barriers.pop(wheel, None)
            return False
        if barrier is not None and barrier.done():
            del self.barriers[wheel]
            barrier = None
        return bool(keys) or barrier is not None

    def send(self, wheel: str, inputs: Sequence[Input]) -> None:
        """Publish one wheel's inputs of one stamp and note the answers expected."""
        for item in inputs:
            self.player.publishers[(item.wheel, item.kind)].publish(item.raw)
            self.writer.write(item.topic, item.log_time, item.raw)
            self.stats.sent[item.kind] += 1
            if item.kind == 'slip' and item.value is not None:
                self.pending.setdefault((wheel, item.stamp), []).append(item)
                self.stats.expected += 1
            elif item.stale:
                self.barriers[wheel] = self.player.get_client.call_async(
                    GetParameters.Request(names=['model']))
        self.deadline[wheel] = time.monotonic() + self.args.timeout

    def drain(self, node: Optional[NodeProcess]) -> None:
        """Spin until no wheel waits for an answer."""
        self.collect()
        while any(self.waiting(wheel) for wheel in {key[0] for key in self.pending}
                  | set(self.barriers)):
            if node is not None:
                node.check_alive()
            self.player.spin()
            self.collect()


def _check_arguments(args: argparse.Namespace) -> None:
    """Check the options that argparse cannot, before anything starts."""
    check_output_dir(args.out, args.overwrite, 'metadata.yaml', 'a bag')
    if args.attach and args.params_file is not None:
        raise ToolError('--attach talks to a running node: --params-file does not apply')
    if args.params_file is not None and not args.params_file.is_file():
        raise ToolError(f'{args.params_file}: no such parameter file')


def run(args: argparse.Namespace) -> Stats:
    """Run the replay described by ``args``; return its counts."""
    _check_arguments(args)
    namespace = args.namespace
    with BagReader(args.input) as bag:
        if not topics.wheels_in(list(bag.topics), namespace):
            bag.require(topics.expected_topics(namespace, topics.DEFAULT_WHEELS,
                                               ['slip', 'load']), "the node's input topics",
                        "--namespace; the wheels are the node's parameter wheels")
        context = rclpy.Context()
        rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
        node = player = None
        try:
            player = Player(context, args.node_name, namespace)
            if not args.attach:
                refuse_namesake(player, min(NAMESAKE_WAIT_S, args.discovery_timeout))
                node = NodeProcess(args.params_file, args.node_name, namespace)
            player.wait_for(player.services_ready, args.discovery_timeout,
                            'parameter services', node)
            if node is not None:
                watch_namesakes(player, NAMESAKE_SETTLE_S, node)
            elif player.namesakes() > 1:
                raise ToolError(f'{player.namesakes()} nodes named {player.target} are '
                                'running: stop one, or use --node-name')
            settings = player.get(['wheels', 'model', 'speed', 'load_timeout',
                                   'velocity_timeout'], args.timeout)
            wheels = list(settings['wheels'])
            groups = read_inputs(bag, namespace, wheels)
            kinds = [k for k in topics.INPUTS if any(
                topics.wheel_topic(namespace, w, k) in bag.topics for w in wheels)]
            player.open_topics(wheels, kinds)
            player.wait_for(player.topics_matched, args.discovery_timeout,
                            'input subscriptions and force publishers', node)
            # Discovery of every other peer takes a moment more than the node's topics.
            player.wait_for(lambda: player.publishers_known(wheels) and time.monotonic()
                            > player.created + GRAPH_SETTLE_S, args.discovery_timeout,
                            'names of the force publishers', node)
            player.check_force_publishers(wheels)
            return _play(args, player, node, groups, settings, bag, wheels)
        finally:
            # Nested, so that a Ctrl-C in one step of the clean-up still runs the next.
            try:
                if player is not None:
                    player.destroy()
            finally:
                try:
                    if node is not None:
                        node.stop()
                finally:
                    rclpy.try_shutdown(context=context)


def _play(args: argparse.Namespace, player: Player, node: Optional[NodeProcess],
          groups: List[Group], settings: Dict[str, Any], bag: BagReader,
          wheels: Sequence[str]) -> Stats:
    """Send every wheel's inputs in stamp order, switching models on the way; write OUT."""
    if not groups:
        raise BagError(bag.path, 'has no input messages for the wheels '
                       f'{", ".join(wheels)}')
    expected_answers(groups, settings['load_timeout'], settings['velocity_timeout'])
    first = groups[0].stamp
    duration = (groups[-1].stamp - first) / conversion.NS_PER_S
    switches = switches_within(args.switch, duration)
    stats = Stats()
    model = settings['model']
    streams = {wheel: [(g.stamp, [i for i in g.inputs if i.wheel == wheel]) for g in groups]
               for wheel in wheels}
    streams = {wheel: [entry for entry in stream if entry[1]]
               for wheel, stream in streams.items()}
    with atomic_directory(args.out) as staging, BagWriter(staging, args.storage) as writer:
        sent = {item.topic for group in groups for item in group.inputs}
        for topic in (topics.wheel_topic(args.namespace, w, k) for w in wheels
                      for k in topics.INPUTS):
            if topic in sent:
                writer.add_topic(topic, bag.topics[topic])
        for wheel in wheels:
            writer.add_topic(topics.wheel_topic(args.namespace, wheel, 'force'),
                             topics.WRENCH_STAMPED)
        writer.add_topic(topics.MODEL_RECORD_TOPIC, topics.STRING)
        stats.copied = copy_other_topics(bag, writer, args.namespace, wheels)

        def record(from_stamp: int, log_time: int) -> None:
            parameters = player.model_parameters(model, args.timeout)
            overrides = player.model_overrides(model, wheels, args.timeout)
            writer.write(topics.MODEL_RECORD_TOPIC, log_time, record_message(
                model, parameters, settings['speed'], settings['load_timeout'],
                settings['velocity_timeout'], from_stamp, overrides, wheels))

        replay = Replay(args, player, writer, stats)
        record(first, groups[0].inputs[0].log_time)
        boundaries = [(first + int(round(at * conversion.NS_PER_S)), name)
                      for at, name in switches]
        cursor = dict.fromkeys(wheels, 0)
        started = time.monotonic()
        total = sum(len(g.inputs) for g in groups)
        with progress(total, f'replaying {args.input.name}') as bar:
            while True:
                limit = boundaries[0][0] if boundaries else None
                ready = [w for w in wheels if cursor[w] < len(streams[w])
                         and (limit is None or streams[w][cursor[w]][0] < limit)]
                if not ready:
                    replay.drain(node)
                    if not boundaries:
                        break
                    at, model = boundaries.pop(0)
                    player.set_model(model, args.timeout)
                    later = [streams[w][cursor[w]] for w in wheels if cursor[w] < len(streams[w])]
                    log_time = min((e[1][0].log_time for e in later), default=0)
                    record(at, log_time)
                    continue
                progressed = False
                for wheel in ready:
                    stamp, inputs = streams[wheel][cursor[wheel]]
                    due = started + (stamp - first) / conversion.NS_PER_S / args.rate \
                        if args.rate > 0 else 0.0
                    if time.monotonic() < due or replay.waiting(wheel):
                        continue
                    if args.rate > 0:
                        stats.behind_s = max(stats.behind_s, time.monotonic() - due)
                    replay.send(wheel, inputs)
                    cursor[wheel] += 1
                    bar.update(len(inputs))
                    progressed = True
                if not progressed:
                    if node is not None:
                        node.check_alive()
                    player.spin()
                replay.collect()
        # Answers that came after their timeout arrive here; they are recorded too.
        end = time.monotonic() + 0.2
        while time.monotonic() < end:
            player.spin(0.02)
        replay.collect()
        # Again before OUT is kept: a publisher the graph showed only during the replay.
        player.check_force_publishers(wheels)
    return stats


def parse_args(argv: Optional[Sequence[str]]) -> argparse.Namespace:
    """Parse the command line."""
    parser = bag_to_bag_parser(TOOL, __doc__, 'bag to play',
                               'bag to write: inputs sent, node outputs, active model')
    parser.add_argument('--params-file', type=Path,
                        help='parameter file for the node the tool starts (default: the '
                        "node's defaults)")
    parser.add_argument('--attach', action='store_true',
                        help='use an already running node instead of starting one')
    parser.add_argument('--node-name', type=node_name, default='tire_force_node',
                        help='name of the node (default tire_force_node)')
    parser.add_argument('--namespace', type=namespace, default='',
                        help="namespace of the node and of the bag's topics (default: none)")
    parser.add_argument('--rate', type=finite(0.0, ''), default=0.0,
                        help='pace: factor of the recorded timing (1.0 = as recorded); 0 '
                        '(default) = as fast as the node answers')
    parser.add_argument('--switch', action='append', default=[], metavar='T:MODEL',
                        type=switch_spec,
                        help="set the node's model to MODEL at bag time T s (from the first "
                        'stamp); repeatable')
    parser.add_argument('--timeout', type=finite(0.0, 's', strict=True), default=5.0,
                        help='wait for an answer or a service reply, s (default 5)')
    parser.add_argument('--discovery-timeout', type=finite(0.0, 's', strict=True),
                        default=30.0,
                        help='wait for the node to appear, s (default 30)')
    return parser.parse_args(argv)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the tool; return the process exit code."""
    args = parse_args(argv)
    # Fast DDS publishes asynchronously by default, so a wheel's load and slip of one
    # stamp, on two topics, could arrive in either order; the node then holds the slip
    # for its load. Synchronous publishing makes that wait rare.
    os.environ.setdefault('RMW_FASTRTPS_PUBLICATION_MODE', 'SYNCHRONOUS')
    if 'ROS_DOMAIN_ID' not in os.environ:
        warn(TOOL, 'ROS_DOMAIN_ID is not set: using domain 0, shared with other ROS users')
    try:
        with sigterm_as_interrupt():
            stats = run(args)
    except (BagError, ToolError, OSError) as error:
        return fail(TOOL, error)
    except KeyboardInterrupt:  # run() has stopped the node and removed a partial OUT
        return interrupted(TOOL)
    sent = ', '.join(f'{count} {kind}' for kind, count in stats.sent.items() if count)
    print(f'{args.out}: sent {sent}; slips answered {stats.answered} of {stats.expected} '
          f'expected ({stats.sent["slip"] - stats.expected} not answerable: invalid, stale or '
          f'unpaired), lost {stats.lost}; {stats.copied} messages of other topics copied; '
          f'{stats.other_load} slips met a load of another stamp')
    if stats.unexpected:
        warn(TOOL, f'{stats.unexpected} outputs answered no slip that was sent')
    if args.rate > 0 and stats.behind_s > 0.05:
        warn(TOOL, f'fell behind the recorded timing by up to {stats.behind_s:.2f} s')
    if stats.other_load:
        warn(TOOL, f'{stats.other_load} slips were answered with a load other than the one '
             'of their own stamp (or, without one, the latest before them)')
    if stats.lost:
        warn(TOOL, f'{stats.lost} expected answers never came within {args.timeout:g} s')
    return EXIT_LOST if stats.lost or stats.other_load else 0


if __name__ == '__main__':
    sys.exit(main())
