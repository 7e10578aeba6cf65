"""
Opening, checking and writing rosbag2 bags (sqlite3 and mcap) with the ``rosbags`` library.

Every failure of the library (a missing path, a file that is not a bag, a truncated or
corrupted database or mcap file) becomes a one-line ``BagError`` naming the file and, when
known, the topic. Bags are written into a temporary directory beside the target and renamed
into place when complete, so a reader never sees a half-written bag.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path
import shutil
import struct
import tempfile
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple

import apsw
from rosbags.interfaces import Connection
from rosbags.rosbag2 import Reader, ReaderError, StoragePlugin, Writer, WriterError
from rosbags.serde import SerdeError
from rosbags.typesys import get_typestore, Stores
from tire_force_node.bag.errors import BagError, ToolError
from tire_force_node.bag.progress import progress
from tire_force_node.messages import conversion
import yaml

#: The ROS 2 Jazzy message definitions, used to read and write every bag.
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
_TYPES = TYPESTORE.types
#: Message classes for ``tire_force_node.messages.conversion``, the rosbags flavour.
MESSAGES = conversion.MessageClasses(
    time=_TYPES['builtin_interfaces/msg/Time'], header=_TYPES['std_msgs/msg/Header'],
    vector3=_TYPES['geometry_msgs/msg/Vector3'], wrench=_TYPES['geometry_msgs/msg/Wrench'],
    wrench_stamped=_TYPES['geometry_msgs/msg/WrenchStamped'],
    vector3_stamped=_TYPES['geometry_msgs/msg/Vector3Stamped'],
    twist=_TYPES['geometry_msgs/msg/Twist'],
    twist_stamped=_TYPES['geometry_msgs/msg/TwistStamped'])
STRING_CLASS = _TYPES['std_msgs/msg/String']

#: The safe YAML loader, libyaml's where PyYAML was built with it.
_SAFE_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)

STORAGES = {'sqlite3': StoragePlugin.SQLITE3, 'mcap': StoragePlugin.MCAP}
#: What the library raises on unreadable bag content (ord() of a truncated mcap record
#: raises TypeError; a bad CDR record raises struct.error, IndexError or SerdeError).
READ_ERRORS = (ReaderError, apsw.Error, OSError, EOFError, struct.error, SerdeError,
               IndexError, KeyError, OverflowError, TypeError, ValueError,
               UnicodeDecodeError)


#: Words of the library's errors about a bag's set-up rather than damaged content.
_SETUP_WORDS = ('not supported', 'missing', 'yaml', 'metadata', 'does not exist', 'version',
                'not a ', 'unknown')


@contextlib.contextmanager
def reading(path: Path, topic: Optional[str] = None,
            message: Optional[Tuple[int, int]] = None) -> Iterator[None]:
    """
    Turn the library's errors inside the block into a ``BagError`` for ``path``.

    ``message``: (index in its topic from 0, log time ns) of the one message the block
    reads, named in the error.
    """
    try:
        yield
    except BagError:
        raise
    except READ_ERRORS as error:
        if message is not None:
            index, log_time = message
            raise BagError(path, f'message {index} (log time {log_time} ns) cannot be '
                           f'deserialized: its bytes do not hold the message '
                           f'({type(error).__name__}: {error})', topic) from error
        raise BagError(path, f'cannot read the bag: {describe(error)}', topic) from error


def describe(error: BaseException) -> str:
    """Say in words what a library error while reading a bag means."""
    text = ' '.join(str(error).split())
    if isinstance(error, ReaderError):
        # The library's words say what is wrong; those not about the bag's set-up (a
        # format, a missing file, its metadata) are about damaged content.
        setup = any(word in text.lower() for word in _SETUP_WORDS)
        return text if setup else f'{text} (the file is truncated or corrupted)'
    if isinstance(error, apsw.Error):
        return (f'the SQLite file is truncated or corrupted, or not a database '
                f'({type(error).__name__}: {text})')
    if isinstance(error, OSError):
        return error.strerror or text
    return (f'the file is truncated or corrupted: a record the library cannot decode '
            f'({type(error).__name__}: {text})')


def serialize(message: Any) -> bytes:
    """Return the CDR bytes of a rosbags message object."""
    return bytes(TYPESTORE.serialize_cdr(message, message.__msgtype__))


def deserialize(raw: bytes, msgtype: str) -> Any:
    """Return the rosbags message object of CDR bytes ``raw`` of type ``msgtype``."""
    return TYPESTORE.deserialize_cdr(raw, msgtype)


@dataclass(frozen=True)
class SqliteTopic:
    """A topic of one .db3 file: its row id there, name and message type."""

    id: int  # noqa: A003 (the field name of the library's Connection, which it stands for)
    topic: str
    msgtype: str


class SqliteFile:
    """One .db3 storage file, opened read-only with apsw (the driver rosbags uses)."""

    def __init__(self, path: Path) -> None:
        """Open ``path`` and read its topics table."""
        self.path = path
        self.dbconn = apsw.Connection(f'file:{path}?immutable=1',
                                      flags=apsw.SQLITE_OPEN_READONLY | apsw.SQLITE_OPEN_URI)
        rows = self.dbconn.execute('SELECT id, name, type, serialization_format '
                                   'FROM topics ORDER BY id').fetchall()
        self.formats = {row[3] for row in rows}
        self.connections = [SqliteTopic(row[0], row[1], row[2]) for row in rows]

    def counts(self) -> Dict[str, int]:
        """Return the number of messages of each topic, counted in the file."""
        names = {c.id: c.topic for c in self.connections}
        counts = dict.fromkeys(names.values(), 0)
        for topic_id, count in self.dbconn.execute(
                'SELECT topic_id, count(*) FROM messages GROUP BY topic_id'):
            if topic_id in names:
                counts[names[topic_id]] += count
        return counts

    def messages(self, topics: Sequence[str]) -> Iterator[Tuple[str, int, bytes]]:
        """Yield (topic, log time, bytes) of ``topics`` in log-time order."""
        names = {c.id: c.topic for c in self.connections if c.topic in topics}
        if not names:
            return
        marks = ','.join('?' * len(names))
        for topic_id, timestamp, data in self.dbconn.execute(
                f'SELECT topic_id, timestamp, data FROM messages WHERE topic_id IN ({marks}) '
                'ORDER BY timestamp', list(names)):
            yield names[topic_id], timestamp, data

    def close(self) -> None:
        """Close the database."""
        self.dbconn.close()


def sqlite_plan(path: Path) -> Optional[Tuple[List[Path], Optional[Dict[str, int]]]]:
    """
    Return (.db3 files, message counts from metadata.yaml or None) of an sqlite3 bag.

    ``None`` for anything else (mcap, compressed, an unusual metadata file): the library
    opens those.
    """
    if path.is_file():
        return ([path], None) if path.suffix == '.db3' else None
    try:
        # libyaml's parser where PyYAML has it: the same documents, ~10x faster than the
        # pure-Python one on a metadata file of many topics (a third of a second each open).
        info = yaml.load((path / 'metadata.yaml').read_text(),
                         Loader=_SAFE_LOADER)['rosbag2_bagfile_information']
        if info['storage_identifier'] != 'sqlite3' or int(info['version']) > 9 or \
                str(info.get('compression_mode') or 'none').lower() != 'none':
            return None
        files = [path / Path(name).name for name in info['relative_file_paths']]
        counts: Dict[str, int] = {}
        for entry in info['topics_with_message_count']:
            name = entry['topic_metadata']['name']
            counts[name] = counts.get(name, 0) + int(entry['message_count'])
    except (OSError, yaml.YAMLError, KeyError, TypeError, ValueError):
        return None
    return (files, counts) if files and all(f.is_file() for f in files) else None


class BagReader:
    """
    A rosbag2 bag opened for reading: a directory with ``metadata.yaml``, or a .db3/.mcap file.

    Use as a context manager. ``topics`` maps each topic to its message type; ``counts`` to
    its number of messages. An uncompressed sqlite3 bag is read straight from its .db3 files
    (the library's opening counts every topic's messages with a nested scan, over a second
    per million messages); every other bag through the library's reader.
    """

    def __init__(self, path: Any) -> None:
        """Check that ``path`` exists and looks like a bag; raise ``BagError`` if not."""
        self.path = Path(path)
        if not self.path.exists():
            raise BagError(self.path, 'no such file or directory')
        if self.path.is_dir() and not (self.path / 'metadata.yaml').exists():
            raise BagError(self.path, 'not a rosbag2 bag: the directory has no metadata.yaml')
        if self.path.is_file() and self.path.suffix not in ('.db3', '.mcap'):
            raise BagError(self.path, 'not a rosbag2 bag: expected a bag directory or a '
                           '.db3 or .mcap file')
        self.topics: Dict[str, str] = {}
        self.counts: Dict[str, int] = {}
        #: False when ``counts`` come from metadata.yaml, not from the storage itself: then
        #: a reader that reads every record of a topic trusts its own count.
        self.counts_from_storage = True
        self._library: Optional[Reader] = None
        self._sqlite: List[SqliteFile] = []

    def __enter__(self) -> 'BagReader':
        """Open the bag and read its topic list."""
        try:
            plan = sqlite_plan(self.path)
            if plan is not None:
                self._open_sqlite(*plan)
            if not self._sqlite:
                with reading(self.path):
                    self._list(self.library.connections)
                self._count_library()
        except BaseException:
            self.__exit__()
            raise
        return self

    def _count_library(self) -> None:
        """Count each topic's messages: from an mcap file's own statistics where it has them."""
        kind, files = self.storage_readers()
        counted = [c for f in files for c in f.connections] if kind == 'mcap' \
            else self.library.connections
        # A bag directory's counts come from its metadata.yaml, except for mcap files.
        self.counts_from_storage = kind == 'mcap' or not self.path.is_dir()
        self.counts = {}
        for connection in counted:
            self.counts[connection.topic] = self.counts.get(connection.topic, 0) + \
                connection.msgcount

    def _open_sqlite(self, files: Sequence[Path], counts: Optional[Dict[str, int]]) -> None:
        with reading(self.path):
            self._sqlite = [SqliteFile(path) for path in files]
            if any(f.formats - {'cdr'} for f in self._sqlite):
                self.__exit__()  # let the library report the unsupported format
                return
            self._list([c for f in self._sqlite for c in f.connections])
            self.counts_from_storage = counts is None
            if counts is None:
                counts = {}
                for file in self._sqlite:
                    for topic, count in file.counts().items():
                        counts[topic] = counts.get(topic, 0) + count
        self.counts = {topic: counts.get(topic, 0) for topic in self.topics}

    def _list(self, connections: Sequence[Any]) -> None:
        """Fill ``topics``; raise ``BagError`` for a topic with several types."""
        for connection in connections:
            known = self.topics.setdefault(connection.topic, connection.msgtype)
            if connection.msgtype != known:
                raise BagError(self.path, f'has several message types: {known}, '
                               f'{connection.msgtype}', connection.topic)

    def __exit__(self, *exc_info: Any) -> None:
        """Close the bag."""
        for file in self._sqlite:
            file.close()
        self._sqlite = []
        if self._library is not None and self._library.is_open:
            self._library.close()

    @property
    def library(self) -> Reader:
        """Return the library's reader of the bag, opened on first use."""
        if self._library is None:
            self._library = Reader(self.path)
        if not self._library.is_open:
            with reading(self.path):
                self._library.open()
        return self._library

    def storage_readers(self) -> Tuple[Optional[str], List[Any]]:
        """
        Return (storage id, per-file readers) for the fast decoder.

        The storage id is ``None`` when the bag is compressed per file or per message, which
        the fast decoder leaves to the library.
        """
        if self._sqlite:
            return 'sqlite3', list(self._sqlite)
        storage = self.library.storage
        if hasattr(storage, 'storages'):  # a bag directory
            if storage.metadata.compression_mode:
                return None, []
            files = list(storage.storages)
        else:
            files = [storage]
        kinds = {type(f).__name__ for f in files}
        kind = {'Sqlite3Reader': 'sqlite3', 'McapReader': 'mcap'}.get(kinds.pop()) \
            if len(kinds) == 1 else None
        return kind, files

    def require(self, expected: Mapping[str, str], what: str = 'the expected topics',
                options: str = '--namespace') -> None:
        """
        Check that every topic of ``expected`` ({topic: type}) is present with its type.

        A present topic of the wrong type is reported first (``BagError`` naming it). Then
        ``BagError`` lists each missing topic once with its type, the topics the bag has
        with theirs, and the ``options`` that choose the topics.
        """
        for topic, msgtype in expected.items():
            if topic in self.topics:
                self.require_type(topic, msgtype)
        missing = [topic for topic in expected if topic not in self.topics]
        if missing:
            have = ', '.join(f'{t} ({self.topics[t]})' for t in sorted(self.topics)) or 'none'
            raise BagError(self.path, f'missing {what}: '
                           f'{", ".join(f"{t} ({expected[t]})" for t in missing)}; the bag '
                           f'has: {have} (other topics: choose them with {options})')

    def require_type(self, topic: str, msgtype: str) -> None:
        """Raise ``BagError`` when ``topic`` is not of ``msgtype``."""
        if self.topics[topic] != msgtype:
            raise BagError(self.path, f'has message type {self.topics[topic]}, expected '
                           f'{msgtype}', topic)

    def definitions(self) -> Dict[str, Tuple[str, str]]:
        """Return {topic: (message definition text, RIHS01 digest)} as the bag stores them."""
        with reading(self.path):
            return {c.topic: (c.msgdef.data, c.digest) for c in self.library.connections}

    def messages(self, topics: Sequence[str]) -> Iterator[Tuple[str, int, bytes]]:
        """Yield (topic, log time ns, CDR bytes) of ``topics`` in log-time order per file."""
        with reading(self.path):
            if self._sqlite:
                for file in self._sqlite:
                    yield from file.messages(topics)
                return
            connections = [c for c in self.library.connections if c.topic in topics]
            if not connections:
                return
            for connection, timestamp, raw in self.library.messages(connections=connections):
                yield connection.topic, timestamp, raw


def check_output_dir(target: Path, overwrite: bool, marker: str, what: str) -> None:
    """
    Check that ``target`` may be written: absent, or replaceable.

    An existing ``target`` is replaced only with ``overwrite`` and only when it holds
    ``marker`` (e.g. ``metadata.yaml`` for a bag), so no unrelated folder is ever deleted.
    Raises ``ToolError``.
    """
    if not target.exists():
        return
    if not overwrite:
        raise ToolError(f'{target}: exists already; pass --overwrite to replace it')
    if not (target.is_dir() and (target / marker).exists()):
        raise ToolError(f'{target}: exists and is not {what} (no {marker}); not replacing it')


@contextlib.contextmanager
def atomic_directory(target: Path) -> Iterator[Path]:
    """
    Yield a path (not yet created) in a temporary folder beside ``target``.

    When the block succeeds, the folder written there is renamed to ``target`` (replacing an
    older one, checked beforehand with ``check_output_dir``); on failure it is removed, and
    any previous ``target`` is left as it was.
    """
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f'.{target.name}.', suffix='.tmp',
                                    dir=target.parent))
    try:
        fresh = staging / target.name
        yield fresh
        if target.exists():
            old = staging / (target.name + '.old')
            target.rename(old)
        fresh.rename(target)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


class BagWriter:
    """
    A bag being written (rosbag2 version 9) into ``path``, which must not exist yet.

    Use inside ``atomic_directory``; ``add_topic`` registers a topic, ``write`` a message.
    """

    def __init__(self, path: Path, storage: str) -> None:
        """Prepare the bag ``path`` with storage ``sqlite3`` or ``mcap``."""
        if storage not in STORAGES:
            raise ToolError(f'unknown storage {storage!r}; choose one of '
                            f'{", ".join(STORAGES)}')
        self.path = path
        self._writer = Writer(path, version=9, storage_plugin=STORAGES[storage])
        self._connections: Dict[str, Connection] = {}

    def __enter__(self) -> 'BagWriter':
        """Create the bag directory and storage file."""
        self._writer.open()
        return self

    def __exit__(self, *exc_info: Any) -> None:
        """Finish the storage file and write ``metadata.yaml``."""
        self._writer.close()

    def add_topic(self, topic: str, msgtype: str,
                  definition: Optional[Tuple[str, str]] = None) -> None:
        """
        Register ``topic`` with message type ``msgtype`` (once).

        ``definition``: (message definition text, RIHS01 digest) for a type the ROS 2 Jazzy
        typestore does not know (see ``BagReader.definitions``).
        """
        if topic not in self._connections:
            source: Dict[str, Any] = {'typestore': TYPESTORE} if definition is None else {
                'msgdef': definition[0], 'rihs01': definition[1]}
            try:
                self._connections[topic] = self._writer.add_connection(topic, msgtype, **source)
            except WriterError as error:
                raise ToolError(f'{self.path}: cannot add topic {topic}: {error}') from None

    def write(self, topic: str, timestamp: int, raw: bytes) -> None:
        """Write the CDR bytes ``raw`` on ``topic`` at log time ``timestamp`` (ns)."""
        self._writer.write(self._connections[topic], int(timestamp), raw)


def copy_topics(bag: BagReader, writer: BagWriter, skipped: Sequence[str]) -> int:
    """Copy every topic of ``bag`` but ``skipped``, with its stored definition if needed."""
    others = [topic for topic in bag.topics if topic not in skipped]
    unknown = [t for t in others if bag.topics[t] not in TYPESTORE.types]
    definitions = bag.definitions() if unknown else {}
    for topic in others:
        writer.add_topic(topic, bag.topics[topic], definitions.get(topic))
    count = 0
    with progress(sum(bag.counts.get(t, 0) for t in others), 'copying other topics') as bar:
        for topic, log_time, raw in bag.messages(others):
            writer.write(topic, log_time, bytes(raw))
            count += 1
            bar.update()
    return count
