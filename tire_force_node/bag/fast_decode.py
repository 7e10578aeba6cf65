"""
Bulk decoding of fixed-layout CDR records with numpy, straight from the bag's storage.

A topic has a fixed layout when all its records have the same length, are little-endian
CDR, and every string in them (for the node's topics only ``header.frame_id``) has the
same length. Then each field sits at the same byte offset in every record and a column of
N values is one strided numpy view over N records, instead of N calls of the generic
deserializer. The records are read in blocks, straight from the storage: one SQL query per
topic for sqlite3, and for mcap the chunk's message index (offsets of one channel's
records) and one decompression per chunk.

Anything else (variable-size records, big-endian CDR, arrays or sequences in the message,
a compressed bag, an mcap file without a chunk index, a record that is not where the index
says) raises ``NotFixedLayout``, and the caller decodes the topic with the library's
``deserialize_cdr`` instead. Both give the same numbers (tested).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import islice
from operator import itemgetter
import struct
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from rosbags.interfaces import Nodetype
from rosbags.rosbag2.storage_mcap import decompress
from tire_force_node.bag.store import TYPESTORE
from tire_force_node.messages.cdr import CDR_LE_HEADER

_PRIMITIVES = {
    'bool': '<u1', 'byte': '<u1', 'char': '<u1', 'int8': '<i1', 'uint8': '<u1',
    'int16': '<i2', 'uint16': '<u2', 'int32': '<i4', 'uint32': '<u4',
    'int64': '<i8', 'uint64': '<u8', 'float32': '<f4', 'float64': '<f8',
}
#: Records decoded per block: bounds the temporary memory (block * record size bytes).
BLOCK = 16384
#: Bytes of an mcap message record before its data: opcode, length, channel id,
#: sequence, log time, publish time.
_MCAP_MESSAGE_HEAD = 1 + 8 + 2 + 4 + 8 + 8


class NotFixedLayout(Exception):
    """The topic cannot take the fast path; the text says why (for the caller's log)."""


@dataclass(frozen=True)
class Layout:
    """Where each field sits in a record: {dotted path: (byte offset, numpy dtype)}."""

    msgtype: str
    size: int
    fields: Mapping[str, Tuple[int, str]]
    #: (offset, value) of each string length word, equal in every record of the layout.
    string_lengths: Tuple[Tuple[int, int], ...]


def layout_of(msgtype: str, record: bytes) -> Layout:
    """
    Return the layout of ``msgtype`` taking its string lengths from ``record``.

    Raises ``NotFixedLayout`` for big-endian CDR, arrays, sequences or wide strings.
    """
    if bytes(record[:4]) != CDR_LE_HEADER:
        raise NotFixedLayout(f'not little-endian plain CDR (header {bytes(record[:4])!r})')
    fields: Dict[str, Tuple[int, str]] = {}
    strings: List[Tuple[int, int]] = []
    end = _walk(msgtype, '', 0, bytes(record), fields, strings)
    return Layout(msgtype, 4 + end, fields, tuple(strings))


def _walk(msgtype: str, prefix: str, pos: int, record: bytes,
          fields: Dict[str, Tuple[int, str]], strings: List[Tuple[int, int]]) -> int:
    """Lay out the fields of ``msgtype`` from data offset ``pos``; return the end offset."""
    for name, (nodetype, spec) in TYPESTORE.fielddefs[msgtype][1]:
        path = prefix + name
        if nodetype == Nodetype.NAME:
            pos = _walk(spec, path + '.', pos, record, fields, strings)
        elif nodetype == Nodetype.BASE and spec[0] == 'string':
            pos = _align(pos, 4)
            if 4 + pos + 4 > len(record):
                raise NotFixedLayout('record shorter than its layout')
            (length,) = struct.unpack_from('<I', record, 4 + pos)
            strings.append((4 + pos, length))
            pos += 4 + length
        elif nodetype == Nodetype.BASE and spec[0] in _PRIMITIVES:
            dtype = _PRIMITIVES[spec[0]]
            size = np.dtype(dtype).itemsize
            pos = _align(pos, size)
            fields[path] = (4 + pos, dtype)
            pos += size
        else:
            raise NotFixedLayout(f'field {path} is not a fixed-size value or a string')
    return pos


def _align(pos: int, size: int) -> int:
    return (pos + size - 1) // size * size


def decode_block(records: np.ndarray, layout: Layout,
                 paths: Sequence[str]) -> Dict[str, np.ndarray]:
    """
    Return the columns ``paths`` of ``records`` (an N x record-size uint8 array).

    Raises ``NotFixedLayout`` when a record's encapsulation or string lengths differ from
    the layout's (the values would then not sit where the layout says).
    """
    count, size = records.shape
    if not layout.size <= size <= layout.size + 3:  # CDR may pad the end to 4 bytes
        raise NotFixedLayout(f'records of {size} bytes, the layout has {layout.size}')
    if count == 0:
        return {path: np.empty(0, np.dtype(layout.fields[path][1])) for path in paths}
    if not np.array_equal(records[:, :4], np.broadcast_to(
            np.frombuffer(CDR_LE_HEADER, np.uint8), (count, 4))):
        raise NotFixedLayout('a record is not little-endian plain CDR')
    for offset, length in layout.string_lengths:
        if np.any(_column(records, offset, '<u4') != length):
            raise NotFixedLayout('string lengths (frame_id) differ between records')
    return {path: _column(records, *layout.fields[path]).copy() for path in paths}


def _column(records: np.ndarray, offset: int, dtype: str) -> np.ndarray:
    """Return a strided view of the field at byte ``offset`` of every record."""
    return np.ndarray(shape=(records.shape[0],), dtype=np.dtype(dtype), buffer=records,
                      offset=offset, strides=(records.strides[0],))


Block = Union[np.ndarray, NotFixedLayout]


def record_blocks(kind: Optional[str], files: Sequence[Any],
                  topics: Sequence[str]) -> Iterator[Tuple[str, Block]]:
    """
    Yield (topic, records) for ``topics`` in one pass over the library's file readers.

    ``records`` is an N x record-size uint8 array, or a ``NotFixedLayout`` saying why the
    topic cannot take the fast path (its records differ in size, or the file is not one
    this module reads); such a topic yields nothing more. ``kind`` is the storage id from
    ``BagReader.storage_readers`` (``None`` for compressed bags).
    """
    if kind not in ('sqlite3', 'mcap'):
        for topic in topics:
            yield topic, NotFixedLayout('compressed bag or unknown storage')
        return
    sizes: Dict[str, int] = {}
    failed: set = set()
    read = _sqlite_blocks if kind == 'sqlite3' else _mcap_blocks
    for reader in files:
        for topic, block in read(reader, [t for t in topics if t not in failed]):
            if isinstance(block, np.ndarray):
                size = sizes.setdefault(topic, block.shape[1])
                if block.shape[1] != size:
                    block = NotFixedLayout(f'records of {size} and {block.shape[1]} bytes')
            if isinstance(block, NotFixedLayout):
                failed.add(topic)
            yield topic, block


def _sqlite_blocks(reader: Any, topics: Sequence[str]) -> Iterator[Tuple[str, Block]]:
    """Read the records of ``topics`` from one .db3 file in one query, block by block."""
    ids = {c.id: c.topic for c in reader.connections if c.topic in topics}
    if not ids:
        return
    failed: set = set()
    marks = ','.join('?' * len(ids))
    cursor = reader.dbconn.execute(
        f'SELECT topic_id, data FROM messages WHERE topic_id IN ({marks}) '
        'ORDER BY timestamp', list(ids))
    while True:
        rows = list(islice(cursor, BLOCK))
        if not rows:
            return
        topic_ids = np.fromiter(map(itemgetter(0), rows), np.int64, len(rows))
        blobs = list(map(itemgetter(1), rows))
        del rows
        lengths = np.fromiter(map(len, blobs), np.int64, len(blobs))
        starts = np.cumsum(lengths) - lengths
        buffer = np.frombuffer(b''.join(blobs), np.uint8)
        del blobs
        for topic_id, topic in ids.items():
            if topic in failed:
                continue
            mine = topic_ids == topic_id
            if not mine.any():
                continue
            size = int(lengths[mine][0])
            if np.any(lengths[mine] != size):
                failed.add(topic)
                yield topic, NotFixedLayout('records of different sizes')
                continue
            yield topic, _rows(buffer, starts[mine], size)


def _rows(buffer: np.ndarray, starts: np.ndarray, size: int) -> np.ndarray:
    """Return the ``size``-byte records of ``buffer`` at ``starts`` as an N x size copy."""
    if size == 0 or int(starts.max()) + size > buffer.size:
        raise NotFixedLayout('a record runs past its block')
    return np.lib.stride_tricks.sliding_window_view(buffer, size)[starts]


def _mcap_blocks(reader: Any, topics: Sequence[str]) -> Iterator[Tuple[str, Block]]:
    """Read the records of ``topics`` from one .mcap file, chunk by chunk."""
    channels: Dict[str, List[int]] = {}
    for connection in reader.connections:
        if connection.topic in topics:
            channels.setdefault(connection.topic, []).append(connection.id)
    if not channels:
        return
    # The chunk index and file handle are the library's reader attributes (not a
    # documented API): without them, the library reads the file.
    if not getattr(reader, 'chunks', None) or not hasattr(reader, 'bio'):
        for topic in channels:
            yield topic, NotFixedLayout('mcap file without a chunk index')
        return
    failed: set = set()
    for chunk in reader.chunks:
        present = [topic for topic, ids in channels.items() if topic not in failed
                   and any(chunk.channel_count.get(i) for i in ids)]
        if not present:
            continue
        try:
            records = _mcap_chunk(reader.bio, chunk)
            index = _mcap_index(reader.bio, chunk)
            _check_tiling(records, index)
        except NotFixedLayout as reason:
            failed.update(present)
            yield from ((topic, reason) for topic in present)
            continue
        for topic in present:
            offsets = _merge(index, channels[topic])
            try:
                yield from ((topic, block) for block in _mcap_records(records, offsets,
                                                                      channels[topic]))
            except NotFixedLayout as reason:
                failed.add(topic)
                yield topic, reason


def _mcap_index(bio: Any, chunk: Any) -> Dict[int, np.ndarray]:
    """Return {channel: N x 2 array of (log time, record offset)} of one chunk's index."""
    index = {}
    for channel, position in chunk.message_index_offsets.items():
        bio.seek(position)
        head = bio.read(1 + 8 + 2 + 4)
        if len(head) != 15:
            raise NotFixedLayout('truncated mcap message index')
        opcode, _, channel_id, length = struct.unpack('<BQHI', head)
        if opcode != 0x07 or channel_id != channel or length % 16:
            raise NotFixedLayout('bad mcap message index record')
        body = bio.read(length)
        if len(body) != length:
            raise NotFixedLayout('truncated mcap message index')
        index[channel] = np.frombuffer(body, '<u8').reshape(-1, 2).astype(np.int64)
    return index


def _merge(index: Mapping[int, np.ndarray], channels: Sequence[int]) -> np.ndarray:
    """Return the record offsets of ``channels`` in log-time order (stable)."""
    entries = np.concatenate([index.get(c, np.empty((0, 2), np.int64)) for c in channels])
    return entries[np.argsort(entries[:, 0], kind='stable'), 1]


def _check_tiling(records: np.ndarray, index: Mapping[int, np.ndarray]) -> None:
    """
    Check that the chunk's records tile it exactly and the index lists every message.

    Without a checksum this is what reveals overwritten or shifted bytes: each indexed
    message record must start where the previous record ends, and the bytes between
    them (schemas, channels) must be whole records that are not messages.
    """
    if not index:
        raise NotFixedLayout('chunk without a message index')
    offsets = np.sort(np.concatenate([entries[:, 1] for entries in index.values()]))
    if offsets.size == 0:
        return
    if int(offsets[-1]) + 9 > records.size or int(offsets[0]) < 0:
        raise NotFixedLayout('message index points past the chunk')
    head = np.lib.stride_tricks.sliding_window_view(records, 9)[offsets]
    if np.any(head[:, 0] != 0x05):
        raise NotFixedLayout('a message index entry does not point at a message')
    ends = offsets + 9 + _column(head, 1, '<u8').astype(np.int64)
    starts = np.concatenate(([0], ends))
    stops = np.concatenate((offsets, [records.size]))
    if np.any(stops < starts):
        raise NotFixedLayout('mcap records overlap')
    for gap in np.flatnonzero(stops > starts):
        _walk_records(records, int(starts[gap]), int(stops[gap]))


def _walk_records(records: np.ndarray, start: int, stop: int) -> None:
    """Check that bytes ``start:stop`` of a chunk are whole records, none a message."""
    data = records[start:stop].tobytes()
    position = 0
    while position < len(data):
        if position + 9 > len(data):
            raise NotFixedLayout('a record runs past its neighbour')
        opcode, length = struct.unpack_from('<BQ', data, position)
        if opcode == 0x05:
            raise NotFixedLayout('a message record missing from the index')
        position += 9 + length
    if position != len(data):
        raise NotFixedLayout('a record runs past its neighbour')


def _mcap_records(records: np.ndarray, offsets: np.ndarray,
                  channels: Sequence[int]) -> Iterator[np.ndarray]:
    """Yield the data of the message records at ``offsets`` of one uncompressed chunk."""
    if int(offsets.max()) + _MCAP_MESSAGE_HEAD > records.size:
        raise NotFixedLayout('message index points past the chunk')
    head = np.lib.stride_tricks.sliding_window_view(records, _MCAP_MESSAGE_HEAD)[offsets]
    lengths = _column(head, 1, '<u8')
    if np.any(head[:, 0] != 0x05) or not np.isin(_column(head, 9, '<u2'), channels).all():
        raise NotFixedLayout('a message index entry does not point at a message')
    size = int(lengths[0]) - (_MCAP_MESSAGE_HEAD - 9)
    if np.any(lengths != lengths[0]):
        raise NotFixedLayout('records of different sizes')
    for start in range(0, offsets.size, BLOCK):
        yield _rows(records, offsets[start:start + BLOCK] + _MCAP_MESSAGE_HEAD, size)


def _mcap_chunk(bio: Any, chunk: Any) -> np.ndarray:
    """Return the uncompressed records of ``chunk`` as a uint8 array (size and CRC checked)."""
    bio.seek(chunk.chunk_start_offset + 9 + 24)
    (crc,) = struct.unpack('<I', bio.read(4))
    bio.seek(chunk.chunk_start_offset + 9 + 40 + len(chunk.compression))
    data = bio.read(chunk.compressed_size)
    if len(data) != chunk.compressed_size:
        raise NotFixedLayout('truncated mcap chunk')
    raw = decompress(data, chunk.compression, chunk.uncompressed_size, crc)
    return np.frombuffer(raw, np.uint8)
