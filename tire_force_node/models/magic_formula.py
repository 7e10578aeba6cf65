"""
Pacejka's Magic Formula (paper eqs 1-3) with two sources of coefficients.

``y(x) = D sin(C atan(B x - E (B x - atan(B x)))) + Sv`` with ``x = X + Sh``.

* ``coefficients='bakker1987'`` (default): the load-dependent passenger-car table of
  Bakker, Nyborg & Pacejka (1987), SAE 870421. The table works in Fz [kN], alpha [deg],
  kappa [%] and gives positive Fy and negative Mz for positive alpha; its results are
  mapped here to the ISO convention (+alpha gives -Fy and +Mz).
* ``coefficients='fixed'``: one set B, C, D, E, Sh, Sv per output, in SI slip units
  (kappa dimensionless, alpha in rad), describing Fx(kappa), -Fy(alpha) and Mz(alpha);
  that is, D is positive for every output in the ISO convention.

Combined slip uses the normalized-slip (similarity) method: each slip is divided by its
reference slip 1/(B C) (where the linear curve would reach D), the two normalized slips
make a resultant rho, each pure-slip curve is evaluated at the resultant and shared in the
ratio of its normalized slip to rho. With the other slip zero this is the pure-slip curve
exactly; in any combined direction |Fx|/Dx and |Fy|/Dy stay inside the unit ellipse.
"""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any, Dict, Tuple

import numpy as np

from tire_force_node.models.base import (ArrayLike, Inputs, Parameter, safe_divide,
                                         TireModel)

#: Bakker, Nyborg & Pacejka (1987) coefficients per output: (C, x1 ... x8).
BAKKER_1987: Dict[str, Tuple[float, ...]] = {
    'fy': (1.30, -22.1, 1011.0, 1078.0, 1.82, 0.208, 0.000, -0.354, 0.707),
    'fx': (1.65, -21.3, 1144.0, 49.6, 226.0, 0.069, -0.006, 0.056, 0.486),
    'mz': (2.40, -2.72, -2.28, -1.86, -2.73, 0.110, -0.070, 0.643, -4.04),
}
#: Largest load at which the 1987 table is evaluated, kN; larger loads use this value.
BAKKER_MAX_LOAD_KN = 20.0

_PERCENT = 100.0
_DEG = 180.0 / math.pi


#: numpy's elementwise sin and atan: the default ``ops`` of :func:`magic_formula`.
NUMPY_TRIG = SimpleNamespace(sin=np.sin, atan=np.arctan)


def magic_formula(x: Any, b: Any, c: Any, d: Any, e: Any, ops: Any = NUMPY_TRIG) -> Any:
    """
    Return D sin(C atan(B x - E (B x - atan(B x)))), the Magic Formula without shifts.

    ``ops`` supplies ``sin`` and ``atan``: numpy's by default; mf61 passes its own ops
    namespace, so the same formula also runs per sample on Python floats.
    """
    bx = b * x
    return d * ops.sin(c * ops.atan(bx - e * (bx - ops.atan(bx))))


#: Rows of the stacked curves: Fx(kappa), -Fy(alpha), Mz(alpha). One numpy call then
#: serves all three (a model call's cost on the node's small batches is per numpy call).
_ROWS = ('fx', 'fy', 'mz')
_TABLE = np.array([BAKKER_1987[output] for output in _ROWS])
_FY_ROW = _ROWS.index('fy')
#: Per row: the table's slip unit per SI unit (% per 1, deg per rad), the ISO sign of D.
_SLIP_SCALE = np.array([_PERCENT, _DEG, _DEG])
_ISO_SIGN = np.array([1.0, 1.0, -1.0])


def _rows(values: np.ndarray, ndim: int) -> np.ndarray:
    """Return 3 per-row values shaped to broadcast against (3,) + an ndim-dim shape."""
    return values.reshape((3,) + (1,) * ndim)


def bakker_table(load_kn: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """
    Return (B, C, D, E) of the 1987 table at Fz in kN, rows fx, fy, mz (axis 0).

    B is per % slip for fx and per degree for fy and mz; D is in N or N*m; C holds the
    table's constants. The polynomials are in Horner form.
    """
    fz = np.minimum(load_kn, BAKKER_MAX_LOAD_KN)
    c, x1, x2, x3, x4, x5, x6, x7, x8 = (_rows(column, fz.ndim) for column in _TABLE.T)
    d = (x1 * fz + x2) * fz
    bcd = (x3 * fz + x4) * fz * np.exp(-x5 * fz)
    # Fy's BCD is a sine of an arctangent of the load, not the others' polynomial.
    bcd[_FY_ROW] = x3[_FY_ROW] * np.sin(x4[_FY_ROW] * np.arctan(x5[_FY_ROW] * fz))
    e = (x6 * fz + x7) * fz + x8
    return safe_divide(bcd, c * d), c, d, e


def bakker_coefficients(output: str,
                        load_kn: np.ndarray) -> Tuple[np.ndarray, float, np.ndarray, np.ndarray]:
    """Return (B, C, D, E) of :func:`bakker_table` for ``output`` ('fx', 'fy', 'mz')."""
    row = _ROWS.index(output)
    b, _, d, e = bakker_table(np.asarray(load_kn, dtype=float))
    return b[row], float(_TABLE[row, 0]), d[row], e[row]


def _fixed_default(output: str, slip_scale: float) -> Dict[str, float]:
    """Return the SI fixed-set defaults: the 1987 table at 4 kN, in the ISO convention."""
    b, c, d, e = (float(v) for v in bakker_coefficients(output, np.array(4.0)))
    sign = -1.0 if output == 'mz' else 1.0  # the table's Mz is negative for +alpha
    return {'b': b * slip_scale, 'c': c, 'd': sign * d, 'e': e}


def _fixed_parameters() -> Tuple[Parameter, ...]:
    specs = []
    for output, slip_scale, slip_unit, out_unit, what in (
            ('x', _PERCENT, '1', 'N', 'Fx(kappa)'),
            ('y', _DEG, 'rad', 'N', '-Fy(alpha)'),
            ('z', _DEG, 'rad', 'N*m', 'Mz(alpha)')):
        default = _fixed_default({'x': 'fx', 'y': 'fy', 'z': 'mz'}[output], slip_scale)
        per = 'per unit slip ratio' if slip_unit == '1' else '1/rad'
        specs += [
            Parameter(f'b{output}', default['b'], per,
                      f'fixed set: stiffness factor B of {what}, {per}',
                      minimum=0.0, minimum_inclusive=False),
            Parameter(f'c{output}', default['c'], '', f'fixed set: shape factor C of {what}',
                      minimum=0.0, maximum=4.0, minimum_inclusive=False),
            Parameter(f'd{output}', default['d'], out_unit,
                      f'fixed set: peak factor D of {what}, {out_unit}', minimum=0.0),
            Parameter(f'e{output}', default['e'], '',
                      f'fixed set: curvature factor E of {what} (E <= 1)', maximum=1.0),
            Parameter(f'sh{output}', 0.0, slip_unit,
                      f'fixed set: horizontal shift Sh of {what}, {slip_unit}'),
            Parameter(f'sv{output}', 0.0, out_unit,
                      f'fixed set: vertical shift Sv of {what}, {out_unit}'),
        ]
    return tuple(specs)


class MagicFormula(TireModel):
    """Magic Formula with the 1987 load-dependent table or a fixed coefficient set."""

    NAME = 'magic_formula'
    DESCRIPTION = 'Pacejka Magic Formula (Bakker, Nyborg & Pacejka 1987 table or fixed set)'
    PARAMETERS = (
        Parameter('coefficients', 'bakker1987', '',
                  'Coefficient source: bakker1987 (load-dependent table) or fixed '
                  '(the b*, c*, d*, e*, sh*, sv* parameters)',
                  kind='string', choices=('bakker1987', 'fixed')),
        Parameter('friction_scale', 1.0, '',
                  'Road friction scale: multiplies every peak D, keeps the slip stiffness',
                  minimum=0.0, maximum=3.0, minimum_inclusive=False),
    ) + _fixed_parameters()

    def clamp_counts(self, slip_ratio: ArrayLike, slip_angle: ArrayLike,
                     normal_load: ArrayLike, speed: ArrayLike = 15.0,
                     camber: ArrayLike = 0.0) -> Dict[str, int]:
        """Count clamped inputs; with the 1987 table, also loads above its 20 kN limit."""
        counts = super().clamp_counts(slip_ratio, slip_angle, normal_load, speed, camber)
        if self._params['coefficients'] == 'bakker1987':
            load = np.asarray(normal_load, dtype=float)
            counts['normal_load'] = int(np.count_nonzero(load > 1000.0 * BAKKER_MAX_LOAD_KN))
        return counts

    def _curves(self, inputs: Inputs) -> Tuple[np.ndarray, ...]:
        """Return (B, C, D, E, Sh, Sv), rows fx, fy, mz, in SI slip units and ISO sign."""
        p = self._params
        scale = p['friction_scale']
        ndim = inputs.normal_load.ndim
        if p['coefficients'] == 'bakker1987':
            b, c, d, e = bakker_table(inputs.normal_load / 1000.0)
            zero = _rows(np.zeros(3), ndim)
            return (b * _rows(_SLIP_SCALE, ndim) / scale, c, _rows(_ISO_SIGN, ndim) * d * scale,
                    e, zero, zero)
        b, c, d, e, sh, sv = (_rows(np.array([p[f'{name}{k}'] for k in 'xyz']), ndim)
                              for name in ('b', 'c', 'd', 'e', 'sh', 'sv'))
        return b / scale, c, d * scale, e, sh, sv

    def _evaluate(self, inputs: Inputs) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        b, c, d, e, sh, sv = self._curves(inputs)
        kappa = inputs.slip_ratio
        alpha = inputs.slip_angle
        stiffness = b * c
        # Normalized slips: slip over the slip where the linear curve reaches D.
        normalized = np.stack([kappa * stiffness[0], alpha * stiffness[1]])
        rho = np.hypot(normalized[0], normalized[1])
        share = safe_divide(np.abs(normalized), rho, where_zero=1.0)
        equivalent = np.sign(np.stack([kappa, alpha])) * safe_divide(rho, stiffness[:2])
        # Rows fx, fy, mz at the equivalent kappa, alpha, alpha.
        curves = magic_formula(equivalent[[0, 1, 1]] + sh, b, c, d, e) + sv
        return share[0] * curves[0], -share[1] * curves[1], share[1] * curves[2]
