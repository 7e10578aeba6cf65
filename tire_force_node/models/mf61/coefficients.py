"""
The Magic Formula 6.1/6.2 coefficient set of a ``.tir`` file: which keys, defaults, checks.

:func:`load_coefficients` reads a file with :mod:`.tir_file`, takes the keys the MF 6.1
equations use (converted to SI with the file's ``[UNITS]``), fills the optional ones with
their neutral defaults and checks the values a model cannot work with. Other keys
(vertical stiffness, relaxation, turn slip, ADAMS settings, ...) stay in the parsed file
and are not used.

Required keys: ``FITTYP``, ``LONGVL``, ``UNLOADED_RADIUS``, ``NOMPRES``, ``FNOMIN``,
``FZMIN``, ``FZMAX`` and the coefficients fixing the shape, peak and stiffness of each
curve (``REQUIRED`` below). Optional keys default to 0, scaling factors (``L*``) to 1,
``QSY7`` to 1 (rolling resistance proportional to load), ``VXLOW`` to 1 m/s,
``INFLPRES`` to ``NOMPRES``; absent input ranges do not clamp.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from pathlib import Path
from types import MappingProxyType
from typing import Dict, Mapping, Tuple, Union

from tire_force_node.models.mf61.tir_file import read_tir, TirFile, TirFileError

#: FITTYP values this model evaluates, with their Magic Formula version.
SUPPORTED_FITTYP = {61: 'MF 6.1', 62: 'MF 6.2'}
#: FITTYP values that are recognised and refused.
REFUSED_FITTYP = {5: 'MF 5.x', 6: 'MF 5.2', 21: 'MF 5.2', 52: 'MF 5.2'}

_LENGTH = (1, 0, 0)
_FORCE = (0, 1, 0)
_PRESSURE = (-2, 1, 0)
_SPEED = (1, 0, -1)
_NONE = (0, 0, 0)


def _keys(prefix: str, numbers: str) -> Tuple[str, ...]:
    return tuple(f'{prefix}{n}' for n in numbers.split())


#: Per section: (key, dimension) of every key the equations use.
SECTION_KEYS: Dict[str, Tuple[Tuple[str, Tuple[int, int, int]], ...]] = {
    'MODEL': (('LONGVL', _SPEED), ('VXLOW', _SPEED)),
    'DIMENSION': (('UNLOADED_RADIUS', _LENGTH),),
    'OPERATING_CONDITIONS': (('INFLPRES', _PRESSURE), ('NOMPRES', _PRESSURE)),
    'VERTICAL': (('FNOMIN', _FORCE),),
    'INFLATION_PRESSURE_RANGE': (('PRESMIN', _PRESSURE), ('PRESMAX', _PRESSURE)),
    'VERTICAL_FORCE_RANGE': (('FZMIN', _FORCE), ('FZMAX', _FORCE)),
    'LONG_SLIP_RANGE': (('KPUMIN', _NONE), ('KPUMAX', _NONE)),
    'SLIP_ANGLE_RANGE': (('ALPMIN', _NONE), ('ALPMAX', _NONE)),
    'INCLINATION_ANGLE_RANGE': (('CAMMIN', _NONE), ('CAMMAX', _NONE)),
    'SCALING_COEFFICIENTS': tuple((k, _NONE) for k in (
        'LFZO', 'LCX', 'LMUX', 'LEX', 'LKX', 'LHX', 'LVX', 'LCY', 'LMUY', 'LEY', 'LKY',
        'LKYC', 'LKZC', 'LHY', 'LVY', 'LTR', 'LRES', 'LXAL', 'LYKA', 'LVYKA', 'LS', 'LMX',
        'LVMX', 'LMY', 'LMUV')),
    'LONGITUDINAL_COEFFICIENTS': tuple((k, _NONE) for k in (
        _keys('PCX', '1') + _keys('PDX', '1 2 3') + _keys('PEX', '1 2 3 4')
        + _keys('PKX', '1 2 3') + _keys('PHX', '1 2') + _keys('PVX', '1 2')
        + _keys('PPX', '1 2 3 4') + _keys('RBX', '1 2 3') + _keys('RCX', '1')
        + _keys('REX', '1 2') + _keys('RHX', '1'))),
    'OVERTURNING_COEFFICIENTS': tuple((k, _NONE) for k in (
        _keys('QSX', '1 2 3 4 5 6 7 8 9 10 11 12 13 14') + ('PPMX1',))),
    'LATERAL_COEFFICIENTS': tuple((k, _NONE) for k in (
        _keys('PCY', '1') + _keys('PDY', '1 2 3') + _keys('PEY', '1 2 3 4 5')
        + _keys('PKY', '1 2 3 4 5 6 7') + _keys('PHY', '1 2') + _keys('PVY', '1 2 3 4')
        + _keys('PPY', '1 2 3 4 5') + _keys('RBY', '1 2 3 4') + _keys('RCY', '1')
        + _keys('REY', '1 2') + _keys('RHY', '1 2') + _keys('RVY', '1 2 3 4 5 6'))),
    'ROLLING_COEFFICIENTS': tuple((k, _NONE) for k in _keys('QSY', '1 2 3 4 5 6 7 8')),
    'ALIGNING_COEFFICIENTS': tuple((k, _NONE) for k in (
        _keys('QBZ', '1 2 3 4 5 9 10') + _keys('QCZ', '1')
        + _keys('QDZ', '1 2 3 4 6 7 8 9 10 11') + _keys('QEZ', '1 2 3 4 5')
        + _keys('QHZ', '1 2 3 4') + _keys('PPZ', '1 2') + _keys('SSZ', '1 2 3 4'))),
}

#: Keys without which the equations are undefined.
REQUIRED = frozenset((
    'LONGVL', 'UNLOADED_RADIUS', 'NOMPRES', 'FNOMIN', 'FZMIN', 'FZMAX',
    'PCX1', 'PDX1', 'PKX1', 'RBX1', 'RCX1',
    'PCY1', 'PDY1', 'PKY1', 'PKY2', 'PKY4', 'RBY1', 'RCY1',
    'QBZ1', 'QCZ1', 'QDZ1',
))

#: Defaults (SI) of optional keys that are not 0 (scaling factors default to 1).
_DEFAULTS: Dict[str, float] = {
    'VXLOW': 1.0, 'QSY7': 1.0, 'LMUV': 0.0, 'PRESMIN': 0.0, 'PRESMAX': math.inf,
    'KPUMIN': -math.inf, 'KPUMAX': math.inf, 'ALPMIN': -math.pi / 2,
    'ALPMAX': math.pi / 2, 'CAMMIN': -math.pi / 2, 'CAMMAX': math.pi / 2,
}
#: Keys that must be > 0.
_POSITIVE = ('LONGVL', 'VXLOW', 'UNLOADED_RADIUS', 'NOMPRES', 'INFLPRES', 'FNOMIN', 'FZMAX',
             'LFZO', 'LMUX', 'LMUY', 'PCX1', 'PCY1')
#: (minimum key, maximum key) pairs that must satisfy minimum < maximum.
RANGES = (('FZMIN', 'FZMAX'), ('KPUMIN', 'KPUMAX'), ('ALPMIN', 'ALPMAX'),
          ('CAMMIN', 'CAMMAX'))


@dataclass(frozen=True)
class Coefficients:
    """
    The MF 6.1 coefficients of one file, in SI units, plus its version and tyre side.

    ``values`` holds every key of :data:`SECTION_KEYS` (defaults filled in), read-only;
    ``tyre_side`` is ``'LEFT'`` or ``'RIGHT'`` (the file's ``TYRESIDE``, the side the
    tyre was measured on); ``tir`` is the parsed file, unknown keys included.
    """

    path: str
    fittyp: int
    tyre_side: str
    values: Mapping[str, float]
    tir: TirFile

    def __getitem__(self, key: str) -> float:
        """Return coefficient ``key`` (SI)."""
        return self.values[key]

    def line_of(self, key: str) -> Union[int, None]:
        """Return the line number where ``key`` is set, or None when defaulted."""
        entry = self.tir.entry(key)
        return entry.line if entry is not None else None


def load_coefficients(path: Union[str, Path]) -> Coefficients:
    """Read ``path`` and return its checked :class:`Coefficients`; raise TirFileError."""
    return coefficients_from_tir(read_tir(path))


def coefficients_from_tir(tir: TirFile) -> Coefficients:
    """Return the checked :class:`Coefficients` of a parsed file; raise TirFileError."""
    fittyp = _fittyp(tir)
    values: Dict[str, float] = {}
    for section, keys in SECTION_KEYS.items():
        for key, dimension in keys:
            default = None if key in REQUIRED else _DEFAULTS.get(
                key, 1.0 if key.startswith('L') and key != 'LONGVL' else 0.0)
            values[key] = tir.number(key, dimension, default=default, section=section)
    if tir.entry('INFLPRES') is None:
        values['INFLPRES'] = values['NOMPRES']
    side = tir.string('TYRESIDE', default='LEFT', section='MODEL').strip().upper()
    coefficients = Coefficients(str(tir.path), fittyp, side, MappingProxyType(values), tir)
    _check(coefficients)
    return coefficients


def _fittyp(tir: TirFile) -> int:
    entry = tir.entry('FITTYP')
    if entry is None:
        fmt = tir.entry('PROPERTY_FILE_FORMAT')
        hint = (f'; PROPERTY_FILE_FORMAT {str(fmt.value)[:40]!r} (line {fmt.line}) files are not '
                f'MF 6.1/6.2' if fmt is not None else '')
        raise tir.missing('FITTYP', 'MODEL', f'missing required entry{hint}')
    number = tir.number('FITTYP')
    if number not in SUPPORTED_FITTYP:
        known = REFUSED_FITTYP.get(int(number), 'an unknown version') \
            if number == int(number) else 'not an integer'
        supported = ', '.join(f'{k} ({v})' for k, v in SUPPORTED_FITTYP.items())
        raise TirFileError(tir.path, entry.line, 'FITTYP',
                           f'{number:g} ({known}) is not supported; supported: {supported}')
    return int(number)


def _check(c: Coefficients) -> None:
    """Raise TirFileError (file, line, key) for values the equations cannot use."""
    def fail(key: str, reason: str) -> None:
        raise TirFileError(c.path, c.line_of(key), key, reason)

    if c.tyre_side not in ('LEFT', 'RIGHT'):
        fail('TYRESIDE', f'must be LEFT or RIGHT, got {c.tyre_side[:40]!r}')
    for key in _POSITIVE:
        if not c[key] > 0.0:
            fail(key, f'must be > 0, got {c[key]:g}')
    if c['LMUV'] < 0.0:
        fail('LMUV', f'must be >= 0, got {c["LMUV"]:g}')
    if c['FZMIN'] < 0.0:
        fail('FZMIN', f'must be >= 0, got {c["FZMIN"]:g}')
    for low, high in RANGES:
        if not c[low] < c[high]:
            fail(low, f'must be below {high} ({c[low]:g} >= {c[high]:g})')
    # A single admissible pressure is allowed: a data set without pressure dependence.
    if not c['PRESMIN'] <= c['PRESMAX']:
        fail('PRESMIN', f'must not exceed PRESMAX ({c["PRESMIN"]:g} > {c["PRESMAX"]:g})')
    if not c['PRESMIN'] <= c['INFLPRES'] <= c['PRESMAX']:
        fail('INFLPRES', f'{c["INFLPRES"]:g} Pa is outside [PRESMIN, PRESMAX] = '
             f'[{c["PRESMIN"]:g}, {c["PRESMAX"]:g}] Pa')
