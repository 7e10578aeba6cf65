"""
A JointState topic read in bulk: its stamps and (N, J) positions, velocities and efforts.

A car's ``/joint_states`` carries the same joint names, in the same order, in every
message. Then every record has the bytes of the first one everywhere but in its stamp and
its float64 values, each value sits at the same byte offset in every record, and a column
of N values is one strided numpy view (the record blocks of ``fast_decode``) instead of N
calls of the library's deserializer. :func:`joint_columns` checks exactly that (every
other byte equal to the first record's: the frame_id, the names, the array lengths, the
padding) and returns ``None`` otherwise (names that change, arrays of other lengths, a
compressed bag, big-endian CDR): the caller then reads the topic message by message.

The first record is read by the library's deserializer and the shared conversion
(``vehicle.joint_state_from_msg``); the stamps of the others by the same rule
(``conversion.stamp_from_fields`` and a zero stamp rejected), each rejected one confirmed
by the conversion itself.
"""

from __future__ import annotations

from dataclasses import dataclass
import struct
from typing import List, Optional, Tuple

import numpy as np
from tire_force_node.bag.fast_decode import NotFixedLayout, record_blocks
from tire_force_node.bag.store import BagReader, deserialize, READ_ERRORS, reading
from tire_force_node.messages import conversion, vehicle
from tire_force_node.messages.cdr import CDR_LE_HEADER
from tire_force_node.messages.conversion import NS_PER_S

#: The float64 sequences of a JointState, in their order in the message.
ARRAYS = ('position', 'velocity', 'effort')


@dataclass
class JointColumns:
    """
    A JointState topic's accepted messages, in the bag's (log-time) order.

    ``stamp`` (N,) int64 ns; ``names`` the joint names of every message; ``position``,
    ``velocity``, ``effort`` (N, its length) as in the messages (rad, rad/s, N m).
    """

    stamp: np.ndarray
    names: Tuple[str, ...]
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


def _offsets(record: bytes) -> Tuple[List[Tuple[int, int]], int]:
    """
    Return the (byte offset, length) of each of ``ARRAYS`` in a JointState record.

    And the offset just past the stamp's nanosec word. Raises ``NotFixedLayout`` for a
    record that is not little-endian CDR or is shorter than its sequences say.
    """
    if bytes(record[:4]) != CDR_LE_HEADER:
        raise NotFixedLayout('not little-endian plain CDR')

    def word(pos: int) -> int:
        if 4 + pos + 4 > len(record):
            raise NotFixedLayout('record shorter than its sequences')
        return struct.unpack_from('<I', record, 4 + pos)[0]

    pos = 8 + 4 + word(8)  # sec, nanosec, the frame_id's length word and bytes
    pos = (pos + 3) // 4 * 4
    count = word(pos)
    pos += 4
    for _ in range(count):  # the names: each a length word, its bytes
        pos = (pos + 3) // 4 * 4
        pos += 4 + word(pos)
    arrays = []
    for _ in ARRAYS:
        pos = (pos + 3) // 4 * 4
        length = word(pos)
        pos += 4
        if length:
            pos = (pos + 7) // 8 * 8
        arrays.append((4 + pos, length))
        pos += 8 * length
    if 4 + pos > len(record):
        raise NotFixedLayout('record shorter than its sequences')
    return arrays, 4 + 8


def joint_columns(bag: BagReader, topic: str) -> Optional[JointColumns]:
    """Return the JointState ``topic`` of ``bag`` in bulk, or None (see the module)."""
    storage, files = bag.storage_readers()
    reader: Optional[_Blocks] = None
    with reading(bag.path, topic):
        for _, block in record_blocks(storage, files, [topic]):
            if isinstance(block, NotFixedLayout) or not len(block):
                return None
            if reader is None:
                reader = _Blocks.of(bag, topic, block[0].tobytes())
            if reader is None or not reader.add(block):
                return None
    if reader is None or (bag.counts_from_storage
                          and reader.count != bag.counts.get(topic, 0)):
        return None  # no record, or records missed: the message path says which
    return reader.result()


class _Blocks:
    """The columns of a JointState topic's record blocks, checked against its first record."""

    def __init__(self, bag: BagReader, topic: str, first: bytes, names: Tuple[str, ...],
                 arrays: List[Tuple[int, int]], stamp_end: int) -> None:
        self.bag, self.topic, self.names, self.arrays = bag, topic, names, arrays
        varying = np.zeros(len(first), bool)
        varying[4:stamp_end] = True
        for offset, length in arrays:
            varying[offset:offset + 8 * length] = True
        self.fixed = ~varying
        self.first = np.frombuffer(first, np.uint8)[self.fixed]
        self.parts: List[Tuple[np.ndarray, ...]] = []
        self.count = 0

    @classmethod
    def of(cls, bag: BagReader, topic: str, first: bytes) -> Optional['_Blocks']:
        """Return the reader of records like ``first``, or None if it cannot be read so."""
        try:
            arrays, stamp_end = _offsets(first)
            msg = deserialize(first, bag.topics[topic])
            names = tuple(vehicle.joint_state_from_msg(msg)[1])
        except (NotFixedLayout, conversion.InputError, *READ_ERRORS):
            return None  # the message path reads it, or names what is wrong with it
        reader = cls(bag, topic, first, names, arrays, stamp_end)
        record = np.frombuffer(first, np.uint8)[np.newaxis]
        columns = reader._columns(record)
        for column, got in zip(columns[2:], (msg.position, msg.velocity, msg.effort)):
            if not np.array_equal(column[0], np.asarray(got, float), equal_nan=True):
                return None  # the offsets are not where the library reads: never guess
        return reader

    def _columns(self, records: np.ndarray) -> Tuple[np.ndarray, ...]:
        """Return (sec, nanosec, position, velocity, effort) of ``records``."""
        step = records.strides[0]
        sec = np.ndarray((len(records),), '<i4', records, 4, (step,)).astype(np.int64)
        nanosec = np.ndarray((len(records),), '<u4', records, 8, (step,)).astype(np.int64)
        return (sec, nanosec) + tuple(
            np.ndarray((len(records), length), '<f8', records, offset, (step, 8)).astype(float)
            for offset, length in self.arrays)

    def add(self, records: np.ndarray) -> bool:
        """Take one block of records; False if one differs from the first but in its values."""
        if records.shape[1] != self.fixed.size or not np.array_equal(
                records[:, self.fixed], np.broadcast_to(self.first, (len(records),
                                                                     self.first.size))):
            return False
        sec, nanosec, *values = self._columns(records)
        stamp = sec * NS_PER_S + nanosec
        ok = (sec >= 0) & (nanosec < NS_PER_S) & (stamp != 0)
        for index in np.flatnonzero(~ok):
            try:  # the conversion's own word on each rejected one
                vehicle.joint_state_from_msg(deserialize(records[index].tobytes(),
                                                         self.bag.topics[self.topic]))
            except conversion.InputError:
                continue
            return False
        self.parts.append((stamp[ok],) + tuple(v[ok] for v in values))
        self.count += len(records)
        return True

    def result(self) -> JointColumns:
        """Return the accepted messages of every block taken."""
        joined = [np.concatenate(part) for part in zip(*self.parts)]
        return JointColumns(joined[0], self.names, *joined[1:])
