"""
Read the node's topics from a bag into numpy arrays, with the shared message conversion.

Each topic kind (``slip``, ``load``, ``velocity``, ``force``) is read by the function of
``tire_force_node.messages.conversion`` the node uses, so a number here means exactly what it means
live. Two paths give the same arrays:

* the fast path (``fast_decode``) decodes fixed-layout records in bulk with numpy. Which
  message field feeds which number is not written down a second time here: it is found by
  running the conversion function once on a probe message whose every field holds a
  distinct value;
* the fallback deserializes each record with the library's ``deserialize_cdr`` and calls
  the conversion function on it.

Messages the conversion rejects (a NaN or infinite value, a bad stamp) are excluded and
counted, with the reason of the first one, in both paths. Arrays are in header-stamp order.
"""

from __future__ import annotations

from dataclasses import astuple, dataclass, is_dataclass
import itertools
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple

import numpy as np
from rosbags.interfaces import Nodetype
from tire_force_node.bag import topics
from tire_force_node.bag.errors import BagError
from tire_force_node.bag.fast_decode import (decode_block, layout_of, NotFixedLayout,
                                             record_blocks)
from tire_force_node.bag.progress import progress
from tire_force_node.bag.store import BagReader, deserialize, reading, TYPESTORE
from tire_force_node.messages import conversion
from tire_force_node.messages.conversion import InputError, NS_PER_S

STAMP_SEC = 'header.stamp.sec'
STAMP_NANOSEC = 'header.stamp.nanosec'


def _slip(msg: Any) -> Tuple[Any, ...]:
    return astuple(conversion.slip_from_msg(msg))


@dataclass(frozen=True)
class Kind:
    """A topic kind: its message type, the conversion reading it, and its value names."""

    name: str
    msgtype: str
    read: Callable[[Any], Any]
    columns: Tuple[str, ...]

    def values(self, msg: Any) -> Tuple[Any, ...]:
        """Return (stamp ns, value, ...) of ``msg``; raise ``InputError`` if rejected."""
        result = self.read(msg)
        return astuple(result) if is_dataclass(result) else tuple(result)


KINDS: Mapping[str, Kind] = {
    'slip': Kind('slip', topics.VECTOR3_STAMPED, _slip,
                 ('slip_ratio', 'slip_angle', 'camber')),
    'load': Kind('load', topics.WRENCH_STAMPED, conversion.load_from_msg, ('normal_load',)),
    'velocity': Kind('velocity', topics.TWIST_STAMPED, conversion.speed_from_msg, ('speed',)),
    'force': Kind('force', topics.WRENCH_STAMPED, conversion.wrench_from_msg,
                  ('fx', 'fy', 'fz', 'mz')),
}
#: The kind that reads each per-wheel topic.
TOPIC_KINDS: Mapping[str, str] = {'slip': 'slip', 'load': 'load', 'velocity': 'velocity',
                                  'force': 'force', 'measured_force': 'force',
                                  'true_slip': 'slip', 'true_load': 'load'}


@dataclass
class TopicData:
    """One topic's accepted messages: stamps (int ns, sorted) and values by column name."""

    topic: str
    stamp: np.ndarray
    values: Dict[str, np.ndarray]
    total: int
    excluded: int = 0
    reason: Optional[str] = None
    fast: bool = False
    fallback_reason: str = ''

    def __len__(self) -> int:
        """Return the number of accepted messages."""
        return int(self.stamp.size)


def _probe_message(msgtype: str, counter: Any) -> Tuple[Any, Dict[float, str]]:
    """Return a message of ``msgtype`` with distinct leaf values, and {float value: path}."""
    cls = TYPESTORE.types[msgtype]
    kwargs: Dict[str, Any] = {}
    floats: Dict[float, str] = {}
    for name, (nodetype, spec) in TYPESTORE.fielddefs[msgtype][1]:
        if nodetype == Nodetype.NAME:
            kwargs[name], inner = _probe_message(spec, counter)
            floats.update({value: f'{name}.{path}' for value, path in inner.items()})
        elif spec[0] == 'string':
            kwargs[name] = ''
        elif spec[0].startswith('float'):
            kwargs[name] = next(counter) + 0.5
            floats[kwargs[name]] = name
        else:
            kwargs[name] = next(counter)
    return cls(**kwargs), floats


def field_paths(kind: Kind) -> Optional[Tuple[str, ...]]:
    """
    Return the message field read for each of ``kind.columns``, found by probing.

    ``None`` when an output is not a plain copy of one field (then only the fallback is
    safe). The stamp must come from ``header.stamp`` as ``sec * 1e9 + nanosec``.
    """
    probe, floats = _probe_message(kind.msgtype, itertools.count(1))
    try:
        stamp, *outputs = kind.values(probe)
    except InputError:
        return None
    header = probe.header.stamp
    if stamp != header.sec * NS_PER_S + header.nanosec or len(outputs) != len(kind.columns):
        return None
    paths = tuple(floats.get(value) for value in outputs)
    return None if None in paths else paths


_FIELD_PATHS = {name: field_paths(kind) for name, kind in KINDS.items()}


def read_topics(bag: BagReader, wanted: Mapping[str, Kind], fast: bool = True,
                description: str = '') -> Dict[str, TopicData]:
    """
    Read every topic of ``wanted`` ({topic: kind}), in one pass over the bag per path.

    The fast path reads all topics it can; the topics it cannot take are then read by the
    fallback. One progress bar covers both passes.
    """
    for topic, kind in wanted.items():
        bag.require_type(topic, kind.msgtype)
    total = sum(bag.counts.get(topic, 0) for topic in wanted)
    results: Dict[str, TopicData] = {}
    why: Dict[str, str] = {}
    with progress(total, description or f'reading {bag.path.name}') as bar:
        if fast:
            usable = {t: k for t, k in wanted.items() if _FIELD_PATHS[k.name] is not None}
            why.update({t: 'conversion is not a plain field copy' for t in wanted
                        if t not in usable})
            with reading(bag.path):
                decoded = _read_fast(bag, usable, bar.update)
            for topic, outcome in decoded.items():
                if isinstance(outcome, TopicData):
                    results[topic] = outcome
                else:
                    why[topic] = outcome
        else:
            why.update(dict.fromkeys(wanted, 'disabled'))
        rest = {topic: wanted[topic] for topic in wanted if topic not in results}
        if rest:
            # The fallback reads these topics again: the bar runs on from where it is.
            bar.total = bar.n + sum(bag.counts.get(topic, 0) for topic in rest)
            with reading(bag.path):
                results.update(_read_fallback(bag, rest, bar.update))
    for topic, reason in why.items():
        results[topic].fallback_reason = reason
    return {topic: _sorted(results[topic]) for topic in wanted}


class _FastTopic:
    """Arrays being filled by the fast path for one topic."""

    def __init__(self, topic: str, kind: Kind, total: int, exact: bool) -> None:
        self.topic, self.kind, self.total, self.exact = topic, kind, total, exact
        self.paths = _FIELD_PATHS[kind.name]
        self.stamp = np.empty(total, np.int64)
        self.columns = {name: np.empty(total) for name in kind.columns}
        self.filled = self.excluded = self.seen = 0
        self.first_rejected: Optional[bytes] = None
        self.layout = None

    def add(self, block: np.ndarray) -> None:
        """Decode one block of records; raise ``NotFixedLayout`` if it cannot."""
        if self.layout is None:
            self.layout = layout_of(self.kind.msgtype, block[0].tobytes())
        parts = decode_block(block, self.layout, (STAMP_SEC, STAMP_NANOSEC) + self.paths)
        sec = parts[STAMP_SEC].astype(np.int64)
        nanosec = parts[STAMP_NANOSEC].astype(np.int64)
        ok = (sec >= 0) & (nanosec < NS_PER_S)
        for path in self.paths:
            ok &= np.isfinite(parts[path])
        self.seen += len(block)
        if self.seen > self.stamp.size:
            if self.exact:
                raise NotFixedLayout('more records than the bag counts')
            self._grow(max(2 * self.stamp.size, self.seen))
        accepted = int(np.count_nonzero(ok))
        if accepted < len(block) and self.first_rejected is None:
            self.first_rejected = block[int(np.argmin(ok))].tobytes()
        end = self.filled + accepted
        self.stamp[self.filled:end] = (sec * NS_PER_S + nanosec)[ok]
        for name, path in zip(self.kind.columns, self.paths):
            self.columns[name][self.filled:end] = parts[path][ok]
        self.filled, self.excluded = end, self.excluded + len(block) - accepted

    def _grow(self, size: int) -> None:
        """Make room for ``size`` records (metadata.yaml counted fewer)."""
        def grown(array: np.ndarray) -> np.ndarray:
            bigger = np.empty(size, array.dtype)
            bigger[:self.filled] = array[:self.filled]
            return bigger
        self.stamp = grown(self.stamp)
        self.columns = {name: grown(column) for name, column in self.columns.items()}

    def result(self) -> TopicData:
        """Return the decoded topic; raise ``NotFixedLayout`` if records were missed."""
        if self.seen != self.total and self.exact:
            raise NotFixedLayout(f'{self.seen} records read, the bag counts {self.total}')
        self.total = self.seen  # every record was read: this is the count
        reason = None
        if self.first_rejected is not None:
            reason = _rejection(self.kind, deserialize(self.first_rejected,
                                                       self.kind.msgtype))
        return TopicData(self.topic, self.stamp[:self.filled],
                         {n: c[:self.filled] for n, c in self.columns.items()},
                         self.total, self.excluded, reason, fast=True)


def _read_fast(bag: BagReader, wanted: Mapping[str, Kind],
               advance: Callable[[int], Any]) -> Dict[str, Any]:
    """Return {topic: TopicData, or the reason it needs the fallback}."""
    storage, files = bag.storage_readers()
    state = {topic: _FastTopic(topic, kind, bag.counts.get(topic, 0),
                               bag.counts_from_storage) for topic, kind in wanted.items()}
    failed: Dict[str, str] = {}
    for topic, block in record_blocks(storage, files, list(wanted)):
        if topic in failed:
            continue
        try:
            if isinstance(block, NotFixedLayout):
                raise block
            state[topic].add(block)
            advance(len(block))
        except NotFixedLayout as reason:
            failed[topic] = str(reason)
    results: Dict[str, Any] = dict(failed)
    for topic, topic_state in state.items():
        if topic not in failed:
            try:
                results[topic] = topic_state.result()
            except NotFixedLayout as reason:
                results[topic] = str(reason)
    return results


def _rejection(kind: Kind, msg: Any) -> Optional[str]:
    """Return the conversion's reason for rejecting ``msg`` (None if it accepts it)."""
    try:
        kind.values(msg)
    except InputError as error:
        return str(error)
    return None


def _read_fallback(bag: BagReader, wanted: Mapping[str, Kind],
                   advance: Callable[[int], Any]) -> Dict[str, TopicData]:
    """Read ``wanted`` with the library's deserializer and the conversion, message by message."""
    rows: Dict[str, List[Tuple[Any, ...]]] = {topic: [] for topic in wanted}
    excluded = dict.fromkeys(wanted, 0)
    reasons: Dict[str, Optional[str]] = dict.fromkeys(wanted)
    count = dict.fromkeys(wanted, 0)
    for number, (topic, log_time, raw) in enumerate(bag.messages(list(wanted)), 1):
        kind = wanted[topic]
        count[topic] += 1
        if number % 4096 == 0:
            advance(4096)
        with reading(bag.path, topic, (count[topic] - 1, log_time)):
            message = deserialize(raw, kind.msgtype)
        try:
            rows[topic].append(kind.values(message))
        except InputError as error:
            excluded[topic] += 1
            reasons[topic] = reasons[topic] or str(error)
    advance(sum(count.values()) % 4096)
    results = {}
    for topic, kind in wanted.items():
        if count[topic] != bag.counts.get(topic, 0) and bag.counts_from_storage:
            listed = bag.counts.get(topic, 0)
            raise BagError(bag.path, f'read {count[topic]} messages, the bag lists {listed}: '
                           f'{abs(listed - count[topic])} missing or unreadable in the '
                           'storage file (truncated or corrupted)', topic)
        table = np.array(rows[topic], dtype=float).reshape(-1, 1 + len(kind.columns))
        stamp = np.array([row[0] for row in rows[topic]], dtype=np.int64)
        values = {name: table[:, i + 1].copy() for i, name in enumerate(kind.columns)}
        results[topic] = TopicData(topic, stamp, values, count[topic], excluded[topic],
                                   reasons[topic])
    return results


def _sorted(data: TopicData) -> TopicData:
    """Put ``data`` in header-stamp order (stable: equal stamps keep bag order)."""
    stamp = data.stamp
    if stamp.size > 1 and np.any(stamp[1:] < stamp[:-1]):
        order = np.argsort(stamp, kind='stable')
        data.stamp = stamp[order]
        data.values = {name: column[order] for name, column in data.values.items()}
    return data
