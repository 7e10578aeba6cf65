"""
The Magic Formula 6.1/6.2 coefficient set of a ``.tir`` file: which keys, defaults, checks.

:data:`MF61_KEYS` is the :class:`~tire_force_node.models.tir_coefficients.KeySet` of the
MF 6.1 equations; :func:`load_coefficients` reads a file with it. Other keys (vertical
stiffness, relaxation, turn slip, ADAMS settings, ...) stay in the parsed file and are
not used.

Required keys: ``FITTYP``, ``LONGVL``, ``UNLOADED_RADIUS``, ``NOMPRES``, ``FNOMIN``,
``FZMIN``, ``FZMAX`` and the coefficients fixing the shape, peak and stiffness of each
curve (``REQUIRED`` below). Optional keys default to 0, scaling factors (``L*``) to 1,
``QSY7`` to 1 (rolling resistance proportional to load), ``VXLOW`` to 1 m/s,
``INFLPRES`` to ``NOMPRES``; absent input ranges do not clamp.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Dict, List, Tuple, Union

from tire_force_node.models import tir_coefficients as tc
from tire_force_node.models.tir_coefficients import (Coefficients, Dimension, FORCE, keys,
                                                     KeySet, LENGTH, NONE, PRESSURE, SPEED)
from tire_force_node.models.tir_file import Problem

#: Per section: (key, dimension) of every key the equations use.
SECTION_KEYS: Dict[str, Tuple[Tuple[str, Dimension], ...]] = {
    'MODEL': (('LONGVL', SPEED), ('VXLOW', SPEED)),
    'DIMENSION': (('UNLOADED_RADIUS', LENGTH),),
    'OPERATING_CONDITIONS': (('INFLPRES', PRESSURE), ('NOMPRES', PRESSURE)),
    'VERTICAL': (('FNOMIN', FORCE),),
    'INFLATION_PRESSURE_RANGE': (('PRESMIN', PRESSURE), ('PRESMAX', PRESSURE)),
    'VERTICAL_FORCE_RANGE': (('FZMIN', FORCE), ('FZMAX', FORCE)),
    'LONG_SLIP_RANGE': (('KPUMIN', NONE), ('KPUMAX', NONE)),
    'SLIP_ANGLE_RANGE': (('ALPMIN', NONE), ('ALPMAX', NONE)),
    'INCLINATION_ANGLE_RANGE': (('CAMMIN', NONE), ('CAMMAX', NONE)),
    'SCALING_COEFFICIENTS': tuple((k, NONE) for k in (
        'LFZO', 'LCX', 'LMUX', 'LEX', 'LKX', 'LHX', 'LVX', 'LCY', 'LMUY', 'LEY', 'LKY',
        'LKYC', 'LKZC', 'LHY', 'LVY', 'LTR', 'LRES', 'LXAL', 'LYKA', 'LVYKA', 'LS', 'LMX',
        'LVMX', 'LMY', 'LMUV')),
    'LONGITUDINAL_COEFFICIENTS': tuple((k, NONE) for k in (
        keys('PCX', '1') + keys('PDX', '1 2 3') + keys('PEX', '1 2 3 4')
        + keys('PKX', '1 2 3') + keys('PHX', '1 2') + keys('PVX', '1 2')
        + keys('PPX', '1 2 3 4') + keys('RBX', '1 2 3') + keys('RCX', '1')
        + keys('REX', '1 2') + keys('RHX', '1'))),
    'OVERTURNING_COEFFICIENTS': tuple((k, NONE) for k in (
        keys('QSX', '1 2 3 4 5 6 7 8 9 10 11 12 13 14') + ('PPMX1',))),
    'LATERAL_COEFFICIENTS': tuple((k, NONE) for k in (
        keys('PCY', '1') + keys('PDY', '1 2 3') + keys('PEY', '1 2 3 4 5')
        + keys('PKY', '1 2 3 4 5 6 7') + keys('PHY', '1 2') + keys('PVY', '1 2 3 4')
        + keys('PPY', '1 2 3 4 5') + keys('RBY', '1 2 3 4') + keys('RCY', '1')
        + keys('REY', '1 2') + keys('RHY', '1 2') + keys('RVY', '1 2 3 4 5 6'))),
    'ROLLING_COEFFICIENTS': tuple((k, NONE) for k in keys('QSY', '1 2 3 4 5 6 7 8')),
    'ALIGNING_COEFFICIENTS': tuple((k, NONE) for k in (
        keys('QBZ', '1 2 3 4 5 9 10') + keys('QCZ', '1')
        + keys('QDZ', '1 2 3 4 6 7 8 9 10 11') + keys('QEZ', '1 2 3 4 5')
        + keys('QHZ', '1 2 3 4') + keys('PPZ', '1 2') + keys('SSZ', '1 2 3 4'))),
}

#: Keys without which the equations are undefined.
REQUIRED = frozenset((
    'LONGVL', 'UNLOADED_RADIUS', 'NOMPRES', 'FNOMIN', 'FZMIN', 'FZMAX',
    'PCX1', 'PDX1', 'PKX1', 'RBX1', 'RCX1',
    'PCY1', 'PDY1', 'PKY1', 'PKY2', 'PKY4', 'RBY1', 'RCY1',
    'QBZ1', 'QCZ1', 'QDZ1',
))

#: Defaults (SI) of optional keys that are not 0 (scaling factors default to 1).
DEFAULTS: Dict[str, float] = {
    'VXLOW': 1.0, 'QSY7': 1.0, 'LMUV': 0.0, 'PRESMIN': 0.0, 'PRESMAX': math.inf,
    'KPUMIN': -math.inf, 'KPUMAX': math.inf, 'ALPMIN': -math.pi / 2,
    'ALPMAX': math.pi / 2, 'CAMMIN': -math.pi / 2, 'CAMMAX': math.pi / 2,
}
#: Keys that must be > 0 (in every ``.tir`` model).
POSITIVE = ('LONGVL', 'VXLOW', 'UNLOADED_RADIUS', 'FNOMIN', 'FZMAX', 'LFZO', 'LMUX', 'LMUY',
            'PCX1', 'PCY1')
#: (minimum key, maximum key) pairs that must satisfy minimum < maximum.
RANGES = (('FZMIN', 'FZMAX'), ('KPUMIN', 'KPUMAX'), ('ALPMIN', 'ALPMAX'),
          ('CAMMIN', 'CAMMAX'))


def _pressure_checks(c: Coefficients) -> List[Problem]:
    """Return the problems of the pressures: NOMPRES > 0, INFLPRES in its range."""
    problems = []
    low, high, nominal, inflation = (c[k] for k in ('PRESMIN', 'PRESMAX', 'NOMPRES',
                                                    'INFLPRES'))
    if any(math.isnan(v) for v in (low, high, nominal, inflation)):
        return problems  # already reported where it was read
    if not nominal > 0.0:
        problems.append(Problem(c.line_of('NOMPRES'), 'NOMPRES', f'must be > 0, got '
                                                                 f'{nominal:g}'))
    # A single admissible pressure is allowed: a data set without pressure dependence.
    if not low <= high:
        problems.append(Problem(c.line_of('PRESMIN'), 'PRESMIN',
                                f'must not exceed PRESMAX ({low:g} > {high:g})'))
    elif not low <= inflation <= high:
        problems.append(Problem(c.line_of('INFLPRES'), 'INFLPRES',
                                f'{inflation:g} Pa is outside [PRESMIN, PRESMAX] = '
                                f'[{low:g}, {high:g}] Pa'))
    return problems


#: The keys of the MF 6.1/6.2 equations (model ``mf61``).
MF61_KEYS = KeySet(model='mf61', sections=SECTION_KEYS, required=REQUIRED,
                   defaults=DEFAULTS, positive=POSITIVE, ranges=RANGES,
                   same_as={'INFLPRES': 'NOMPRES'},
                   checks=(tc.common_checks, _pressure_checks))


def load_coefficients(path: Union[str, Path]) -> Coefficients:
    """Read ``path`` and return its checked MF 6.1 :class:`Coefficients`; raise TirFileError."""
    return tc.load_coefficients(path, MF61_KEYS)
