"""Errors and warnings of the bag tools: one line each, naming the file and the topic."""

from __future__ import annotations

from contextlib import contextmanager
import signal
import sys
from typing import Any, Iterator, Optional, TextIO

from tire_force_node.common.atomic_write import PathLike

#: Exit code after Ctrl-C (or SIGTERM): 128 + SIGINT (2), as a shell reports a process it
#: interrupted.
EXIT_INTERRUPTED = 130


def where(path: PathLike, topic: Optional[str] = None) -> str:
    """Return ``'FILE'`` or ``'FILE: topic TOPIC'``, the prefix of every bag message."""
    return f'{path}: topic {topic}' if topic else f'{path}'


class BagError(Exception):
    """A bag that cannot be used: missing, not a bag, corrupted, wrong topics or types."""

    def __init__(self, path: PathLike, message: str, topic: Optional[str] = None) -> None:
        """Build the error for ``path`` (and ``topic``); ``message`` says what is wrong."""
        self.path = path
        self.topic = topic
        super().__init__(f'{where(path, topic)}: {_one_line(message)}')


class ToolError(Exception):
    """A bad command line or a failure that is not about one bag; the text says why."""


def _one_line(text: str) -> str:
    """Return ``text`` on one line (library messages sometimes span several)."""
    return ' '.join(str(text).split())


def warn(tool: str, message: str, stream: Optional[TextIO] = None) -> None:
    """Print ``tool: warning: message`` on one line to stderr."""
    print(f'{tool}: warning: {_one_line(message)}', file=stream or sys.stderr)


def fail(tool: str, error: BaseException, stream: Optional[TextIO] = None) -> int:
    """Print ``tool: error: message`` on one line to stderr; return the exit code 1."""
    print(f'{tool}: error: {_one_line(str(error))}', file=stream or sys.stderr)
    return 1


class _Held:
    """How deep inside :func:`interrupts_held` the program is, and a signal that waits."""

    depth = 0
    pending = False


@contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """
    While inside, make SIGTERM raise ``KeyboardInterrupt``, as Ctrl-C (SIGINT) does.

    So a tool stopped by a supervisor cleans up as after Ctrl-C (staged output removed, the
    replay's node stopped) instead of dying where it stands. Both signals wait while
    :func:`interrupts_held`. The previous handlers return on the way out.
    """
    previous = {sig: signal.signal(sig, _interrupt) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


@contextmanager
def interrupts_held() -> Iterator[None]:
    """
    Hold back the ``KeyboardInterrupt`` of a signal until the block is left.

    For code that must not be cut anywhere: a signal's exception lands between any two
    bytecodes, and inside an rclpy executor step it can fall between the creation of a
    callback's coroutine and its ``await`` (Python then warns ``coroutine
    'await_or_execute' was never awaited``) or leave an entity marked as being executed.
    Outside :func:`sigterm_as_interrupt` (the default SIGINT handler) nothing is held.
    """
    _Held.depth += 1
    try:
        yield
    finally:
        _Held.depth -= 1
        if not _Held.depth and _Held.pending:
            _Held.pending = False
            raise KeyboardInterrupt


def _interrupt(signum: int, frame: Any) -> None:
    if _Held.depth:
        _Held.pending = True
        return
    raise KeyboardInterrupt


def interrupted(tool: str, stream: Optional[TextIO] = None) -> int:
    """Print ``tool: interrupted`` (Ctrl-C) to stderr; return the shell's code for SIGINT."""
    print(f'{tool}: interrupted', file=stream or sys.stderr)
    return EXIT_INTERRUPTED
