"""
Reader of TYDEX / MF-Tyre ``.tir`` tyre property files.

The format is line based::

    [SECTION]                      a section header
    KEY = 12.5          $comment   a numeric value
    KEY = 'LEFT'        $comment   a quoted string value
    $ or ! at a line start         a comment line
    {radial width}                 a table header; rows of numbers follow

Keys are case-insensitive (stored upper case); a ``$`` or ``!`` after a value starts a
comment, except inside quotes. Every key is kept, known or not; the reader does not know
which keys a model needs. Values are converted to SI on request with the factors of the
``[UNITS]`` section (``LENGTH``, ``FORCE``, ``ANGLE``, ``MASS``, ``TIME``).

Every error is a :class:`TirFileError` (a ``ValueError``) whose text names the file, the
line and the key.
"""

from __future__ import annotations

from dataclasses import dataclass
import errno
import math
import os
from pathlib import Path
import re
import stat
from typing import Dict, List, Mapping, Optional, Tuple, Union

_SECTION = re.compile(r'^\[\s*([A-Za-z0-9_]+)\s*\]$')
_KEY = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*$')
_COMMENT_START = ('$', '!')
#: Largest file :func:`read_tir` reads, bytes (the shipped and corpus files are < 100 kB).
MAX_FILE_BYTES = 4 * 1024 * 1024

#: SI factor of each unit name accepted in ``[UNITS]``, per quantity.
UNIT_FACTORS: Dict[str, Dict[str, float]] = {
    'LENGTH': {'meter': 1.0, 'metre': 1.0, 'm': 1.0, 'millimeter': 1e-3, 'millimetre': 1e-3,
               'mm': 1e-3, 'centimeter': 1e-2, 'cm': 1e-2, 'kilometer': 1e3, 'km': 1e3,
               'inch': 0.0254, 'in': 0.0254, 'foot': 0.3048, 'ft': 0.3048},
    'FORCE': {'newton': 1.0, 'n': 1.0, 'kilonewton': 1e3, 'kn': 1e3,
              'pound_force': 4.4482216152605, 'lbf': 4.4482216152605,
              'kilogram_force': 9.80665, 'kgf': 9.80665},
    # Angles only in radians: the Magic Formula coefficients (e.g. PKY1 per radian) are
    # not converted, so a file in degrees would be misread.
    'ANGLE': {'radian': 1.0, 'radians': 1.0, 'rad': 1.0},
    'MASS': {'kg': 1.0, 'kilogram': 1.0, 'gram': 1e-3, 'g': 1e-3, 'tonne': 1e3,
             'pound_mass': 0.45359237, 'lbm': 0.45359237},
    'TIME': {'second': 1.0, 'sec': 1.0, 's': 1.0, 'millisecond': 1e-3, 'ms': 1e-3,
             'minute': 60.0, 'min': 60.0, 'hour': 3600.0, 'hr': 3600.0},
}

Value = Union[float, str]


class TirFileError(ValueError):
    """A ``.tir`` file that cannot be used; the text names the file, line and key."""

    def __init__(self, path: str, line: Optional[int], key: Optional[str],
                 reason: str) -> None:
        """Build ``path:line: key: reason`` (line and key left out when unknown)."""
        self.path = path
        self.line = line
        self.key = key
        self.reason = reason
        where = f'{path}:{line}' if line is not None else path
        what = f' {key[:40]}:' if key else ''
        super().__init__(f'{where}:{what} {reason}')


@dataclass(frozen=True)
class TirEntry:
    """
    One ``KEY = value`` line.

    ``value`` is a float for an unquoted number, else the text (quotes removed);
    ``quoted`` tells whether the value was in quotes.
    """

    key: str
    section: str
    line: int
    value: Value
    quoted: bool


@dataclass(frozen=True)
class TirFile:
    """The parsed contents of a ``.tir`` file: sections of entries, tables and units."""

    path: str
    sections: Mapping[str, Mapping[str, TirEntry]]
    section_lines: Mapping[str, int]
    tables: Mapping[str, Tuple[Tuple[float, ...], ...]]
    unit_factors: Mapping[str, float]

    def entry(self, key: str) -> Optional[TirEntry]:
        """
        Return the entry of ``key`` in any section but ``[UNITS]``, or None.

        Raises :class:`TirFileError` when two sections define the key.
        """
        key = key.upper()
        found = [entries[key] for name, entries in self.sections.items()
                 if name != 'UNITS' and key in entries]
        if len(found) > 1:
            raise TirFileError(self.path, found[1].line, key,
                               f'defined twice, in [{found[0].section}] (line '
                               f'{found[0].line}) and in [{found[1].section}]')
        return found[0] if found else None

    def number(self, key: str, dimension: Tuple[int, int, int] = (0, 0, 0),
               default: Optional[float] = None, section: str = '') -> float:
        """
        Return ``key`` as a finite number in SI units.

        :param dimension: exponents of (length, force, time) of the quantity, e.g.
            (-2, 1, 0) for a pressure; the value is multiplied by the ``[UNITS]`` factors.
        :param default: SI value returned when the key is absent; None makes it required.
        :param section: section where the key is expected, for the error message.
        :raises TirFileError: absent and required, quoted or not a finite number.
        """
        entry = self.entry(key)
        if entry is None:
            if default is not None:
                return default
            raise self.missing(key, section, 'missing required coefficient')
        if entry.quoted or not isinstance(entry.value, float):
            raise TirFileError(self.path, entry.line, entry.key,
                               f'expected a number, got {str(entry.value)[:40]!r}')
        length, force, time = dimension
        factor = (self.unit_factors['LENGTH'] ** length * self.unit_factors['FORCE'] ** force
                  * self.unit_factors['TIME'] ** time)
        return entry.value * factor

    def string(self, key: str, default: Optional[str] = None, section: str = '') -> str:
        """Return ``key`` as text (a number is returned as written); None default: required."""
        entry = self.entry(key)
        if entry is None:
            if default is not None:
                return default
            raise self.missing(key, section, 'missing required entry')
        if isinstance(entry.value, float):
            return f'{entry.value:g}'
        return entry.value

    def missing(self, key: str, section: str, what: str) -> TirFileError:
        """Return the error for absent ``key``: its section's header line, if present."""
        line = self.section_lines.get(section) if section else None
        where = f' (expected in [{section}])' if section else ''
        return TirFileError(self.path, line, key.upper(), f'{what}{where}')


def read_tir(path: Union[str, Path]) -> TirFile:
    """
    Read and parse the ``.tir`` file at ``path``; raise :class:`TirFileError`.

    Only a regular file of at most :data:`MAX_FILE_BYTES` is read, opened without blocking
    (a FIFO or a device never holds the caller up), and a file whose first line that is not
    a comment is no ``[SECTION]`` header is refused without quoting any of it.
    """
    name = str(path)
    try:
        data = _read_regular_file(name)
    except OSError as error:
        raise TirFileError(name, None, None, f'cannot read tyre property file: '
                           f'{error.strerror or error}') from None
    text = data.decode('utf-8', errors='replace')
    first = next((line.strip() for line in text.splitlines()
                  if line.strip() and not line.strip().startswith(_COMMENT_START)), '')
    if not first.startswith('['):
        raise TirFileError(name, None, None, 'not a tyre property file: the first line '
                           'that is not a comment is no [SECTION] header')
    return parse_tir(text, name)


def _read_regular_file(name: str) -> bytes:
    """Return the bytes of regular file ``name``; ``OSError`` for anything else."""
    descriptor = os.open(name, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY)
    try:
        info = os.fstat(descriptor)
        if not stat.S_ISREG(info.st_mode):
            raise OSError(errno.EINVAL, 'not a regular file')
        if info.st_size > MAX_FILE_BYTES:
            raise OSError(errno.EFBIG, f'{info.st_size} bytes, more than the '
                          f'{MAX_FILE_BYTES} a tyre property file may have')
        with os.fdopen(descriptor, 'rb', closefd=False) as stream:
            data = stream.read(MAX_FILE_BYTES + 1)
        if len(data) > MAX_FILE_BYTES:  # grew since fstat
            raise OSError(errno.EFBIG, f'more than the {MAX_FILE_BYTES} bytes a tyre '
                          'property file may have')
        return data
    finally:
        os.close(descriptor)


def parse_tir(text: str, path: str = '<string>') -> TirFile:
    """Parse the text of a ``.tir`` file; ``path`` is used in error messages."""
    sections: Dict[str, Dict[str, TirEntry]] = {}
    section_lines: Dict[str, int] = {}
    tables: Dict[str, List[Tuple[float, ...]]] = {}
    section = ''
    in_table = False
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith(_COMMENT_START):
            continue
        if line.startswith('['):
            section = _section_name(path, number, line)
            if section in section_lines:
                raise TirFileError(path, number, None, f'section [{section}] appears twice '
                                   f'(first at line {section_lines[section]})')
            section_lines[section] = number
            sections[section] = {}
            in_table = False
            continue
        if not section:
            raise TirFileError(path, number, None,
                               'text before the first [SECTION] header')
        if line.startswith('{'):
            in_table = True
            tables.setdefault(section, [])
            continue
        if '=' not in _strip_comment(line):
            if in_table:
                tables[section].append(_table_row(path, number, line))
                continue
            first = line.split()[0]
            raise TirFileError(path, number, first[:40] if _KEY.match(first) else None,
                               f'malformed line {line[:40]!r}: expected KEY = value, '
                               f'a [SECTION] or a comment')
        in_table = False
        entry = _entry(path, number, section, line)
        if entry.key in sections[section]:
            first = sections[section][entry.key].line
            raise TirFileError(path, number, entry.key,
                               f'duplicate key in [{section}] (first at line {first})')
        sections[section][entry.key] = entry
    return TirFile(path=path, sections=sections, section_lines=section_lines,
                   tables={k: tuple(v) for k, v in tables.items()},
                   unit_factors=_unit_factors(path, sections.get('UNITS', {})))


def _section_name(path: str, number: int, line: str) -> str:
    match = _SECTION.match(_strip_comment(line))
    if not match:
        raise TirFileError(path, number, None, f'malformed section header {line[:40]!r}')
    return match.group(1).upper()


def _strip_comment(text: str) -> str:
    """Return ``text`` up to its first ``$`` or ``!`` outside quotes, stripped."""
    quote = ''
    for i, char in enumerate(text):
        if quote:
            if char == quote:
                quote = ''
        elif char in '\'"':
            quote = char
        elif char in _COMMENT_START:
            return text[:i].strip()
    return text.strip()


def _entry(path: str, number: int, section: str, line: str) -> TirEntry:
    key_text, _, rest = line.partition('=')
    key = key_text.strip().upper()
    if not _KEY.match(key):
        raise TirFileError(path, number, key_text.strip()[:40] or None,
                           f'malformed key {key_text.strip()[:40]!r}')
    value_text = rest.strip()
    if value_text[:1] in ("'", '"'):
        quote = value_text[0]
        end = value_text.find(quote, 1)
        if end < 0:
            raise TirFileError(path, number, key,
                               f'unterminated quoted string {value_text[:40]!r}')
        trailing = value_text[end + 1:].strip()
        if trailing and not trailing.startswith(_COMMENT_START):
            raise TirFileError(path, number, key,
                               f'unexpected text {trailing[:30]!r} after the quoted value')
        return TirEntry(key, section, number, value_text[1:end], True)
    value_text = _strip_comment(value_text)
    if not value_text:
        raise TirFileError(path, number, key, 'no value after "="')
    return TirEntry(key, section, number, _number_or_text(value_text), False)


def _number_or_text(text: str) -> Value:
    """Return ``text`` as a float when it is one finite number (Fortran D exponent too)."""
    try:
        number = float(text.replace('D', 'E').replace('d', 'e'))
    except ValueError:
        return text
    return number if math.isfinite(number) else text


def _table_row(path: str, number: int, line: str) -> Tuple[float, ...]:
    values = []
    for token in _strip_comment(line).split():
        value = _number_or_text(token)
        if not isinstance(value, float):
            raise TirFileError(path, number, None, f'malformed table row {line[:40]!r}')
        values.append(value)
    return tuple(values)


def _unit_factors(path: str, units: Mapping[str, TirEntry]) -> Dict[str, float]:
    """Return the SI factor per quantity of ``[UNITS]``; SI where the section is silent."""
    factors = dict.fromkeys(UNIT_FACTORS, 1.0)
    for key, entry in units.items():
        if key not in UNIT_FACTORS:
            continue  # unknown unit keys are kept in the section and not used
        name = str(entry.value).strip().lower()
        if name not in UNIT_FACTORS[key]:
            raise TirFileError(path, entry.line, key,
                               f'unsupported unit {str(entry.value)[:40]!r}; supported: '
                               f'{", ".join(sorted(UNIT_FACTORS[key]))}')
        factors[key] = UNIT_FACTORS[key][name]
    return factors
