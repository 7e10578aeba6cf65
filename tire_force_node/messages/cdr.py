"""
Plain CDR (XCDR1) reading and writing of the node's stamped messages, without ROS.

The node takes its inputs and sends its outputs as serialized bytes: building and
reading rclpy message objects (six nested Python objects for a ``WrenchStamped``) costs
more than the rest of a message's handling. Every message the node uses is a
``std_msgs/Header`` followed by float64 fields, so one rule lays them all out:

* bytes 0-3: encapsulation, ``00 01`` little-endian or ``00 00`` big-endian plain CDR,
  then two option bytes;
* data (offsets from byte 4): int32 ``stamp.sec``, uint32 ``stamp.nanosec``, uint32
  string length n (with its NUL), n bytes ``frame_id``; then padding to a multiple of 8,
  then the float64 fields in declaration order.

Any other encapsulation (XCDR2, parameter lists) raises ``UnsupportedEncoding``: the
caller deserializes such a message with its middleware instead. Bytes that do not hold
the message raise ``MalformedMessage``.
"""

from __future__ import annotations

import struct
from typing import Dict, Tuple

#: Encapsulation of what :meth:`StampedWriter.write` writes: little-endian plain CDR.
CDR_LE_HEADER = b'\x00\x01\x00\x00'
#: struct byte order of each plain CDR representation (the first two encapsulation bytes).
_BYTE_ORDER = {b'\x00\x01': '<', b'\x00\x00': '>'}
_HEAD = {kind: struct.Struct(order + 'iII') for kind, order in _BYTE_ORDER.items()}
_ENCAPSULATION = 4
_HEAD_SIZE = 12  # sec, nanosec, string length
_MAX_FRAMES = 64
#: Longest frame_id read, bytes with its NUL: a TF frame name is short, and a message with a
#: longer one is refused before its string is looked at.
MAX_FRAME_ID_BYTES = 256


class UnsupportedEncoding(ValueError):
    """The bytes are a representation other than plain CDR (e.g. XCDR2)."""


class MalformedMessage(ValueError):
    """The bytes are too short for the message or hold an impossible string length."""


def read_stamped(data: bytes, first: int, count: int) -> Tuple[int, int, Tuple[float, ...]]:
    """
    Return (stamp.sec, stamp.nanosec, floats) of a header-then-float64 message.

    ``floats`` are the ``count`` float64 fields from field index ``first`` on (0 = the
    first field after the header): ``WrenchStamped`` force.z is ``first`` 2, count 1.
    """
    kind = bytes(data[:2])
    head = _HEAD.get(kind)
    if head is None:
        raise UnsupportedEncoding(f'encapsulation {bytes(data[:4]).hex()} is not plain CDR')
    if len(data) < _ENCAPSULATION + _HEAD_SIZE:
        raise MalformedMessage(f'{len(data)} bytes: too short for a std_msgs/Header')
    sec, nanosec, length = head.unpack_from(data, _ENCAPSULATION)
    if length > MAX_FRAME_ID_BYTES:
        raise MalformedMessage(f'a frame_id of {length} bytes: longer than the '
                               f'{MAX_FRAME_ID_BYTES} bytes allowed')
    start = _fields_offset(length) + 8 * first
    if length == 0 or start + 8 * count > len(data):
        raise MalformedMessage(f'{len(data)} bytes with a frame_id of {length} bytes: '
                               f'too short for {first + count} float64 fields')
    return sec, nanosec, struct.unpack_from(f'{_BYTE_ORDER[kind]}{count}d', data, start)


def read_after_strings(data: bytes, strings: int, count: int
                       ) -> Tuple[int, int, Tuple[float, ...]]:
    """
    Return (stamp.sec, stamp.nanosec, floats) of a header, more strings, then float64.

    ``strings``: the strings after the header's stamp, the frame_id included (2 for
    ``nav_msgs/Odometry``: frame_id and child_frame_id); ``count`` float64 follow them.
    """
    kind = bytes(data[:2])
    if kind not in _BYTE_ORDER:
        raise UnsupportedEncoding(f'encapsulation {bytes(data[:4]).hex()} is not plain CDR')
    order = _BYTE_ORDER[kind]
    if len(data) < _ENCAPSULATION + _HEAD_SIZE:
        raise MalformedMessage(f'{len(data)} bytes: too short for a std_msgs/Header')
    sec, nanosec = struct.unpack_from(order + 'iI', data, _ENCAPSULATION)
    offset = 8  # from the end of the encapsulation: CDR aligns relative to there
    for _ in range(strings):
        offset = (offset + 3) // 4 * 4
        if _ENCAPSULATION + offset + 4 > len(data):
            raise MalformedMessage(f'{len(data)} bytes: too short for its strings')
        (length,) = struct.unpack_from(order + 'I', data, _ENCAPSULATION + offset)
        if length == 0 or length > MAX_FRAME_ID_BYTES:
            raise MalformedMessage(f'a string of {length} bytes (its NUL included): not '
                                   f'within 1 to {MAX_FRAME_ID_BYTES} bytes')
        offset += 4 + length
    start = _ENCAPSULATION + (offset + 7) // 8 * 8
    if start + 8 * count > len(data):
        raise MalformedMessage(f'{len(data)} bytes: too short for {count} float64 fields '
                               'after its strings')
    return sec, nanosec, struct.unpack_from(f'{order}{count}d', data, start)


def _fields_offset(string_length: int) -> int:
    """Return the byte offset of the first float64 after a header with that string."""
    end = _HEAD_SIZE + string_length
    return _ENCAPSULATION + (end + 7) // 8 * 8


class StampedWriter:
    """Write header-then-float64 messages as little-endian plain CDR bytes."""

    def __init__(self, count: int) -> None:
        """Write messages of ``count`` float64 fields after the header."""
        self._count = count
        # Per frame_id: the layout and the bytes from string length to padding.
        self._structs: Dict[str, Tuple[struct.Struct, bytes]] = {}

    def write(self, sec: int, nanosec: int, frame_id: str, *floats: float) -> bytes:
        """Return the bytes of the message with this stamp, frame and float64 fields."""
        cached = self._structs.get(frame_id)
        if cached is None:
            text = frame_id.encode() + b'\x00'
            pad = _fields_offset(len(text)) - _ENCAPSULATION - _HEAD_SIZE - len(text)
            block = struct.pack('<I', len(text)) + text + bytes(pad)
            cached = (struct.Struct(f'<4siI{len(block)}s{self._count}d'), block)
            if len(self._structs) >= _MAX_FRAMES:
                self._structs.clear()  # frame_ids changed by parameter many times
            self._structs[frame_id] = cached
        layout, block = cached
        return layout.pack(CDR_LE_HEADER, sec, nanosec, block, *floats)
