"""
The Magic Formula 5.2 / PAC2002 coefficient set of a ``.tir`` file.

The keys of :data:`~tire_force_node.models.mf61.coefficients.SECTION_KEYS` that MF 5.2
has, plus its camber shift ``PHY3``. MF 5.2 has no inflation pressure terms: the
pressure keys (NOMPRES, INFLPRES, PRESMIN, PRESMAX, PP*, and the QSY5-QSY8 of the MF 6.1
rolling resistance) are not read, and the PP* of the shared equations are 0. ``PKY4``
defaults to 2, the constant of the MF 5.2 cornering stiffness
Kya = PKY1 Fz0' sin(2 atan(Fz / (PKY2 Fz0'))) (1 - PKY3 |gamma*|) LKY. The combined-slip factors
RBX1, RCX1, RBY1, RCY1 are optional (absent: no combined-slip reduction). Other optional
keys default as in MF 6.1 (0, scaling factors 1). Camber scaling factors of MF 5.2 (LGAX,
LGAY, LGAZ) are not read, as MFeval does not read them: camber acts through LKYC and LKZC.
"""

from __future__ import annotations

from pathlib import Path
from typing import Dict, Tuple, Union

from tire_force_node.models import tir_coefficients as tc
from tire_force_node.models.mf61.coefficients import (DEFAULTS, POSITIVE, RANGES, REQUIRED,
                                                      SECTION_KEYS)
from tire_force_node.models.tir_coefficients import Coefficients, Dimension, KeySet, NONE

#: MF 6.1 keys without an MF 5.2 counterpart: pressure terms, MF 6.1 rolling resistance.
PRESSURE_KEYS = frozenset((
    'NOMPRES', 'INFLPRES', 'PRESMIN', 'PRESMAX', 'PPX1', 'PPX2', 'PPX3', 'PPX4', 'PPMX1',
    'PPY1', 'PPY2', 'PPY3', 'PPY4', 'PPY5', 'PPZ1', 'PPZ2'))
_MF61_ONLY = PRESSURE_KEYS | {'QSY5', 'QSY6', 'QSY7', 'QSY8'}
#: Combined-slip keys a PAC2002 file may lack (Chrono's audi file): absent, the weighting
#: functions Gxa, Gyk are 1 (cos(0 atan(...)) = 1), forces combine without reduction.
COMBINED_SLIP = frozenset(('RBX1', 'RCX1', 'RBY1', 'RCY1'))


def _mf52_sections() -> Dict[str, Tuple[Tuple[str, Dimension], ...]]:
    sections = {}
    for section, pairs in SECTION_KEYS.items():
        kept = tuple(pair for pair in pairs if pair[0] not in _MF61_ONLY)
        if section == 'LATERAL_COEFFICIENTS':
            kept += (('PHY3', NONE),)
        if kept:
            sections[section] = kept
    return sections


#: The keys of the MF 5.2 equations (model ``mf52``).
MF52_KEYS = KeySet(model='mf52', sections=_mf52_sections(),
                   required=REQUIRED - {'NOMPRES', 'PKY4'} - COMBINED_SLIP,
                   defaults={**DEFAULTS, 'PKY4': 2.0},
                   constants=dict.fromkeys(PRESSURE_KEYS - {'NOMPRES', 'INFLPRES', 'PRESMIN',
                                                            'PRESMAX'}, 0.0),
                   positive=POSITIVE, ranges=RANGES, checks=(tc.common_checks,))


def load_coefficients(path: Union[str, Path]) -> Coefficients:
    """Read ``path`` and return its checked MF 5.2 :class:`Coefficients`; raise TirFileError."""
    return tc.load_coefficients(path, MF52_KEYS)
