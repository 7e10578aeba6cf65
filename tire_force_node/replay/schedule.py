"""
What a replay sends and what it expects back: a bag's inputs grouped by stamp, by the node's rules.

Pure Python over the bag (no rclpy): the node's input topics read in sending order (loads
and speeds before the slips of a stamp), each slip's answer predicted with the node's own
pairing rule (:mod:`tire_force_node.messages.pairing`), the ``--switch`` times, and the
active-model records the replay writes.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
import json
import math
from typing import Any, Dict, List, Optional, Sequence, Tuple

from tire_force_node.bag import topics
from tire_force_node.bag.errors import ToolError
from tire_force_node.bag.progress import progress
from tire_force_node.bag.store import (BagReader, BagWriter, copy_topics, deserialize, reading,
                                       serialize, STRING_CLASS)
from tire_force_node.messages import conversion
from tire_force_node.messages.pairing import lost_in_order, WheelInputs
from tire_force_node.models import MODEL_NAMES

#: Sending order of the inputs of one stamp: the node must hold the load before the slip.
KIND_ORDER = {'load': 0, 'velocity': 1, 'slip': 2}


@dataclass
class Input:
    """One input message to send: where, its bag log time, bytes, and what it carries."""

    topic: str
    wheel: str
    kind: str
    log_time: int
    stamp: int
    raw: bytes
    value: Any = None   # conversion result, None when the node will not answer it
    stale: bool = False  # a valid slip the node will find without a fresh load
    load: float = math.nan  # Fz (N) the node must publish for a slip: the load it pairs


@dataclass
class Group:
    """The inputs of one header stamp, in sending order."""

    stamp: int
    inputs: List[Input] = field(default_factory=list)


def read_inputs(bag: BagReader, namespace: str, wheels: Sequence[str]) -> List[Group]:
    """Return the bag's inputs for ``wheels`` grouped by stamp, in sending order."""
    expected = topics.expected_topics(namespace, wheels, ['slip', 'load'])
    bag.require(expected, "the node's input topics",
                "--namespace; the wheels are the node's parameter wheels")
    wanted: Dict[str, Tuple[str, str]] = {}
    for wheel in wheels:
        for kind in topics.INPUTS:
            topic = topics.wheel_topic(namespace, wheel, kind)
            if topic in bag.topics:
                bag.require_type(topic, topics.TOPIC_TYPES[kind])
                wanted[topic] = (wheel, kind)
    readers = {'slip': conversion.slip_from_msg, 'load': conversion.load_from_msg,
               'velocity': conversion.speed_from_msg}
    inputs = []
    total = sum(bag.counts.get(topic, 0) for topic in wanted)
    index = dict.fromkeys(wanted, -1)
    with progress(total, f'reading {bag.path.name}') as bar:
        for topic, log_time, raw in bag.messages(list(wanted)):
            wheel, kind = wanted[topic]
            index[topic] += 1
            with reading(bag.path, topic, (index[topic], log_time)):
                message = deserialize(raw, topics.TOPIC_TYPES[kind])
            stamp = message.header.stamp.sec * conversion.NS_PER_S + \
                message.header.stamp.nanosec
            try:
                value = readers[kind](message)
            except conversion.InputError:
                value = None
            inputs.append(Input(topic, wheel, kind, log_time, stamp, bytes(raw), value))
            bar.update()
    order = {wheel: i for i, wheel in enumerate(wheels)}
    inputs.sort(key=lambda m: (m.stamp, KIND_ORDER[m.kind], order[m.wheel]))
    groups: List[Group] = []
    for item in inputs:
        if not groups or groups[-1].stamp != item.stamp:
            groups.append(Group(item.stamp))
        groups[-1].inputs.append(item)
    return groups


def expected_answers(groups: Sequence[Group], load_timeout_s: float,
                     velocity_timeout_s: float) -> None:
    """
    Mark the slips the node will answer and the Fz of each, by the node's pairing rule.

    As the node does (:mod:`tire_force_node.messages.pairing`): a slip gets the load of its
    own stamp, else the latest within ``load_timeout``; but a slip whose own load or speed
    was due and never came (:func:`~tire_force_node.messages.pairing.lost_in_order`, the
    rule the node and the offline pairing use, over each wheel's whole streams) gets no
    answer.
    """
    timeout_ns = int(round(load_timeout_s * conversion.NS_PER_S))
    state: Dict[str, WheelInputs] = {}
    streams: Dict[Tuple[str, str], List[int]] = {}
    for group in groups:
        for item in group.inputs:
            if item.value is not None:
                streams.setdefault((item.wheel, item.kind), []).append(item.stamp)
    lost = set()
    for wheel in {wheel for wheel, _ in streams}:
        slips = sorted(streams.get((wheel, 'slip'), []))
        lost |= {(wheel, stamp) for stamp, dropped in zip(slips, lost_in_order(
            slips, sorted(streams.get((wheel, 'load'), [])),
            sorted(streams.get((wheel, 'velocity'), [])), timeout_ns,
            int(round(velocity_timeout_s * conversion.NS_PER_S)))) if dropped}
    for group in groups:
        for item in group.inputs:
            wheel = state.setdefault(item.wheel, WheelInputs())
            if item.value is None:
                continue
            if item.kind == 'load':
                wheel.set_load(item.stamp, 0, item.value[1])
            elif item.kind == 'velocity':
                wheel.set_speed(item.stamp, 0, item.value[1])
            elif item.kind == 'slip':
                load = wheel.fresh_load(item.stamp, 0, timeout_ns)
                if load is None or (item.wheel, item.stamp) in lost:
                    item.value, item.stale = None, True  # the node stays silent
                else:
                    item.load = conversion.published_load(load)


def copy_other_topics(bag: BagReader, writer: BagWriter, namespace: str,
                      wheels: Sequence[str]) -> int:
    """
    Copy the topics of ``bag`` the replay neither sends nor records anew; return the count.

    So OUT keeps, say, ``W/measured_force`` beside the node's outputs. An older ``W/force``
    or model record in the input is left out: OUT has this run's.
    """
    own = {topics.wheel_topic(namespace, w, k) for w in wheels
           for k in topics.INPUTS + ('force',)} | {topics.MODEL_RECORD_TOPIC}
    return copy_topics(bag, writer, sorted(own))


def switch_spec(text: str) -> Tuple[float, str]:
    """Return (T s, model) of a ``--switch T:MODEL`` text (an argparse type function)."""
    when, sep, model = text.partition(':')
    try:
        at = float(when)
    except ValueError:
        at = math.nan
    if not sep or not (math.isfinite(at) and at >= 0.0):
        raise argparse.ArgumentTypeError(f'expected T:MODEL with T a finite number >= 0 s '
                                         f'(bag time from the first stamp), got {text!r}')
    if model not in MODEL_NAMES:
        raise argparse.ArgumentTypeError(f'unknown model {model!r} in {text!r}; valid: '
                                         f'{", ".join(MODEL_NAMES)}')
    return at, model


def switches_within(switches: Sequence[Tuple[float, str]],
                    duration_s: float) -> List[Tuple[float, str]]:
    """Return ``switches`` sorted by T; raise ``ToolError`` for one after the bag's end."""
    for at, model in switches:
        if at > duration_s:
            raise ToolError(f'--switch {at:g}:{model}: T is after the last input of the bag '
                            f'({duration_s:.3f} s from the first stamp)')
    return sorted(switches)


def record_message(model: str, parameters: Dict[str, Any], speed: float,
                   load_timeout: float, velocity_timeout: float, from_stamp: int,
                   overrides: Optional[Dict[str, Any]] = None,
                   wheels: Sequence[str] = ()) -> bytes:
    """
    Return the CDR bytes of an active-model record (std_msgs/String of JSON).

    ``overrides``: the node's wheel and axle overrides of the model's parameters, by ROS
    name, recorded with the node's ``wheels`` (they say which wheels an axle's hold).
    """
    item = {'from_stamp_ns': int(from_stamp), 'model': model, 'parameters': parameters,
            'speed': speed, 'load_timeout': load_timeout,
            'velocity_timeout': velocity_timeout}
    if overrides:
        item.update(overrides=overrides, wheels=list(wheels))
    text = json.dumps(item, sort_keys=True)
    return serialize(STRING_CLASS(data=text))
