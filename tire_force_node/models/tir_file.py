"""
Reader of TYDEX / MF-Tyre ``.tir`` tyre property files, shared by the ``.tir`` models.

The format is line based::

    [SECTION]                      a section header
    KEY = 12.5          $comment   a numeric value ('12.5' in quotes is a number too)
    KEY = 'LEFT'        $comment   a quoted string value
    KEY =                          an empty value: the key counts as absent
    $ or ! at a line start         a comment line
    {radial width}                 a table header; rows of numbers or quoted texts follow
    (COMMENTS)                     an Adams/TeimOrbit sub-block (usually a {comment} table)

Keys are case-insensitive (stored upper case); a ``$`` or ``!`` after a value starts a
comment, except inside quotes; a UTF-8 byte-order mark is skipped. Rows of numbers without
a ``{header}`` (TNO's exporter writes ``[SHAPE]`` so) are kept as headerless rows: a model
refuses them only in a section it reads. Every key is kept, known or not; the reader does
not know which keys a model needs. Values are converted to SI on request with the factors
of the ``[UNITS]`` section (``LENGTH``, ``FORCE``, ``ANGLE``, ``MASS``, ``TIME``).

The reader collects every problem of a file (:class:`Problem`) instead of stopping at the
first; :class:`TirFileError` (a ``ValueError``) lists them, one ``file:line: KEY: reason``
per line.
"""

from __future__ import annotations

from dataclasses import dataclass
import errno
import math
import os
from pathlib import Path
import re
import stat
from typing import Dict, List, Mapping, NamedTuple, Optional, Sequence, Tuple, Union

_SECTION = re.compile(r'^\[\s*([A-Za-z0-9_]+)\s*\]$')
_SUB_BLOCK = re.compile(r'^\(\s*([A-Za-z0-9_]+)\s*\)$')
_KEY = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*$')
_COMMENT_START = ('$', '!')
#: Largest file :func:`read_tir` reads, bytes (the shipped and corpus files are < 100 kB).
MAX_FILE_BYTES = 4 * 1024 * 1024
_BOM = '\ufeff'
#: Problems listed in one error; more are counted, not listed.
MAX_LISTED_PROBLEMS = 25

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
Row = Tuple[Value, ...]


class Problem(NamedTuple):
    """One thing wrong in a file: its line (None: not tied to a line), key and reason."""

    line: Optional[int]
    key: Optional[str]
    reason: str

    def text(self, path: str) -> str:
        """Return ``path:line: KEY: reason`` (line and key left out when unknown)."""
        where = f'{path}:{self.line}' if self.line is not None else path
        what = f' {self.key[:40]}:' if self.key else ''
        return f'{where}:{what} {self.reason}'


class TirFileError(ValueError):
    """
    A ``.tir`` file that cannot be used: every problem found, one per line.

    ``line``, ``key`` and ``reason`` are those of the first problem; ``problems`` holds
    them all. ``context`` (e.g. the model family the file declares) opens the text.
    """

    def __init__(self, path: str, line: Optional[int], key: Optional[str], reason: str,
                 problems: Sequence[Problem] = (), context: str = '') -> None:
        """Build the text: ``context`` first, then ``path:line: KEY: reason`` per problem."""
        self.path = path
        self.problems = tuple(problems) or (Problem(line, key, reason),)
        self.line, self.key, self.reason = self.problems[0]
        lines = [problem.text(path) for problem in self.problems[:MAX_LISTED_PROBLEMS]]
        hidden = len(self.problems) - MAX_LISTED_PROBLEMS
        if hidden > 0:
            lines.append(f'... and {hidden} more problem(s)')
        if context or len(self.problems) > 1:
            count = len(self.problems)
            head = f'{path}: {context}: ' if context else f'{path}: '
            lines.insert(0, f'{head}{count} problem{"s" if count > 1 else ""}:')
        super().__init__('\n'.join(lines))

    @classmethod
    def of(cls, path: str, problems: Sequence[Problem], context: str = '') -> 'TirFileError':
        """Return the error listing ``problems`` (at least one) of ``path``."""
        return cls(path, None, None, '', problems=problems, context=context)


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
    """
    The parsed contents of a ``.tir`` file: sections of entries, tables and units.

    ``tables`` maps a section (``SECTION`` or ``SECTION(SUB_BLOCK)``) to its rows;
    ``headerless`` maps a section to the first line of rows that had no ``{header}``;
    ``empty`` maps a key written without a value (``KEY =``) to its line; ``problems``
    are the syntax problems found (the file is still parsed to its end).
    """

    path: str
    sections: Mapping[str, Mapping[str, TirEntry]]
    section_lines: Mapping[str, int]
    tables: Mapping[str, Tuple[Row, ...]]
    headerless: Mapping[str, int]
    empty: Mapping[str, int]
    unit_factors: Mapping[str, float]
    problems: Tuple[Problem, ...] = ()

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

        A quoted value that reads as one number (``'62'``) is that number.

        :param dimension: exponents of (length, force, time) of the quantity, e.g.
            (-2, 1, 0) for a pressure; the value is multiplied by the ``[UNITS]`` factors.
        :param default: SI value returned when the key is absent; None makes it required.
        :param section: section where the key is expected, for the error message.
        :raises TirFileError: absent and required, or not a finite number.
        """
        entry = self.entry(key)
        if entry is None:
            if default is not None:
                return default
            raise self.missing(key, section, 'missing required coefficient')
        value = _number_or_text(entry.value) if entry.quoted else entry.value
        if not isinstance(value, float):
            raise TirFileError(self.path, entry.line, entry.key,
                               f'expected a number, got {str(entry.value)[:40]!r}')
        length, force, time = dimension
        factor = (self.unit_factors['LENGTH'] ** length * self.unit_factors['FORCE'] ** force
                  * self.unit_factors['TIME'] ** time)
        return value * factor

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
        """
        Return the error for absent ``key``.

        Its line is that of an empty ``KEY =`` if the file has one, else that of the
        section's header, if present.
        """
        key = key.upper()
        where = f' (expected in [{section}])' if section else ''
        if key in self.empty:
            return TirFileError(self.path, self.empty[key], key, f'{what}: the value is empty')
        line = self.section_lines.get(section) if section else None
        return TirFileError(self.path, line, key, f'{what}{where}')


def read_tir(path: Union[str, Path], strict: bool = True) -> TirFile:
    """
    Read and parse the ``.tir`` file at ``path``.

    :param strict: raise :class:`TirFileError` listing the syntax problems, if any; with
        False they are returned in ``TirFile.problems`` (a model adds its own to them).
    :raises TirFileError: the file cannot be read (always), or syntax problems (strict).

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
    lines = (line.strip().lstrip('\ufeff') for line in text.splitlines())  # a byte-order mark
    first = next((line for line in lines if line and not line.startswith(_COMMENT_START)), '')
    if not first.startswith('['):
        raise TirFileError(name, None, None, 'not a tyre property file: the first line '
                           'that is not a comment is no [SECTION] header')
    return parse_tir(text, name, strict)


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


class _Parser:
    """The state of one pass over a file's lines."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.sections: Dict[str, Dict[str, TirEntry]] = {}
        self.section_lines: Dict[str, int] = {}
        self.tables: Dict[str, List[Row]] = {}
        self.headerless: Dict[str, int] = {}
        self.empty: Dict[str, int] = {}
        self.problems: List[Problem] = []
        self.section = ''
        self.table = ''  # the table rows go to; '' outside a {header} table

    def line(self, number: int, line: str) -> None:
        if line.startswith('['):
            self.start_section(number, line)
        elif not self.section:
            self.problems.append(Problem(number, None, 'text before the first [SECTION] '
                                                       'header'))
        elif _SUB_BLOCK.match(_strip_comment(line)):
            name = _SUB_BLOCK.match(_strip_comment(line)).group(1).upper()
            self.table = f'{self.section}({name})'
        elif line.startswith('{'):
            self.table = self.table if '(' in self.table else self.section
            self.tables.setdefault(self.table, [])
        elif '=' not in _strip_comment(line):
            self.row(number, line)
        else:
            self.table = ''
            self.key_value(number, line)

    def start_section(self, number: int, line: str) -> None:
        match = _SECTION.match(_strip_comment(line))
        self.table = ''
        if not match:
            self.problems.append(Problem(number, None,
                                         f'malformed section header {line[:40]!r}'))
            return
        self.section = match.group(1).upper()
        if self.section in self.section_lines:
            self.problems.append(Problem(number, None, f'section [{self.section}] appears '
                                         f'twice (first at line '
                                         f'{self.section_lines[self.section]})'))
            return
        self.section_lines[self.section] = number
        self.sections[self.section] = {}

    def row(self, number: int, line: str) -> None:
        values = _table_row(line)
        if values is None:
            first = line.split()[0]
            self.problems.append(Problem(number, first if _KEY.match(first) else None,
                                         f'malformed line {line[:40]!r}: expected KEY = '
                                         f'value, a [SECTION], a table row or a comment'))
            return
        if not self.table:
            # Rows without a {header}: kept, and refused only where a model reads them.
            self.headerless.setdefault(self.section, number)
            self.tables.setdefault(self.section, [])
        self.tables[self.table or self.section].append(values)

    def key_value(self, number: int, line: str) -> None:
        try:
            entry = _entry(self.path, number, self.section, line)
        except TirFileError as error:
            self.problems.extend(error.problems)
            return
        if entry is None:
            self.empty[_strip_comment(line).partition('=')[0].strip().upper()] = number
            return
        entries = self.sections[self.section]
        if entry.key in entries:
            self.problems.append(Problem(number, entry.key, f'duplicate key in '
                                         f'[{self.section}] (first at line '
                                         f'{entries[entry.key].line})'))
            return
        entries[entry.key] = entry


def parse_tir(text: str, path: str = '<string>', strict: bool = True) -> TirFile:
    """Parse the text of a ``.tir`` file; ``path`` names it in errors; see :func:`read_tir`."""
    parser = _Parser(path)
    for number, raw in enumerate(text.lstrip(_BOM).splitlines(), start=1):
        line = raw.strip()
        if line and not line.startswith(_COMMENT_START):
            parser.line(number, line)
    factors, unit_problems = _unit_factors(parser.sections.get('UNITS', {}))
    problems = tuple(parser.problems + unit_problems)
    if strict and problems:
        raise TirFileError.of(path, problems)
    return TirFile(path=path, sections=parser.sections, section_lines=parser.section_lines,
                   tables={k: tuple(v) for k, v in parser.tables.items()},
                   headerless=parser.headerless, empty=parser.empty, unit_factors=factors,
                   problems=problems)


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


def _entry(path: str, number: int, section: str, line: str) -> Optional[TirEntry]:
    """Return the entry of a ``KEY = value`` line, None for an empty value."""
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
        return None
    return TirEntry(key, section, number, _number_or_text(value_text), False)


def _number_or_text(text: str) -> Value:
    """Return ``text`` as a float when it is one finite number (Fortran D exponent too)."""
    try:
        number = float(text.strip().replace('D', 'E').replace('d', 'e'))
    except ValueError:
        return text
    return number if math.isfinite(number) else text


def _table_row(line: str) -> Optional[Row]:
    """Return a row of numbers, or one quoted text; None when the line is neither."""
    content = _strip_comment(line)
    if content[:1] in ("'", '"') and len(content) > 1 and content[-1] == content[0]:
        return (content[1:-1],)
    values = tuple(_number_or_text(token) for token in content.split())
    return values if values and all(isinstance(v, float) for v in values) else None


def _unit_factors(units: Mapping[str, TirEntry]) -> Tuple[Dict[str, float], List[Problem]]:
    """Return the SI factor per quantity of ``[UNITS]`` (SI where silent) and problems."""
    factors = dict.fromkeys(UNIT_FACTORS, 1.0)
    problems = []
    for key, entry in units.items():
        if key not in UNIT_FACTORS:
            continue  # unknown unit keys are kept in the section and not used
        name = str(entry.value).strip().lower()
        if name not in UNIT_FACTORS[key]:
            problems.append(Problem(entry.line, key,
                                    f'unsupported unit {str(entry.value)[:40]!r}; supported: '
                                    f'{", ".join(sorted(UNIT_FACTORS[key]))}'))
            continue
        factors[key] = UNIT_FACTORS[key][name]
    return factors, problems
