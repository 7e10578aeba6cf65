"""
Bounded quotes of user and file text in error messages and logs.

A reason that echoes a parameter value or a line of a file whole lets a caller read a
file through the node or fill a log with one set: every quote goes through :func:`quote`,
and every reason a caller sees through :func:`one_line`.
"""

from __future__ import annotations

from typing import Any

#: Most characters of user or file text one quote shows.
QUOTE_CHARS = 40
#: Most characters of one reason or log line built from an error.
REASON_CHARS = 300


def quote(value: Any, limit: int = QUOTE_CHARS) -> str:
    """Return ``repr(value)`` of at most ``limit`` characters of it, saying what was cut."""
    if isinstance(value, str) and len(value) > limit:
        return f'{value[:limit]!r}... ({len(value)} characters)'
    text = repr(value)
    if len(text) > limit + 2:
        return f'{text[:limit]}... ({len(text)} characters)'
    return text


def one_line(text: Any, limit: int = REASON_CHARS) -> str:
    """Return ``text`` on one line (whitespace runs collapsed), cut to ``limit`` characters."""
    flat = ' '.join(str(text).split())
    return flat if len(flat) <= limit else flat[:limit - 3] + '...'
