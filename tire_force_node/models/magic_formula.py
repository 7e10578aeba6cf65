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


def bakker_coefficients(output: str,
                        load_kn: np.ndarray) -> Tuple[np.ndarray, float, np.ndarray, np.ndarray]:
    """
    Return (B, C, D, E) of the 1987 table for ``output`` ('fx', 'fy', 'mz') at Fz in kN.

    B is per % slip for 'fx' and per degree for 'fy' and 'mz'; D is in N or N*m; C is the
    table's constant. The polynomials are in Horner form (fewer numpy calls per sample batch).
    """
    c, x1, x2, x3, x4, x5, x6, x7, x8 = BAKKER_1987[output]
    fz = np.minimum(load_kn, BAKKER_MAX_LOAD_KN)
    d = (x1 * fz + x2) * fz
    if output == 'fy':
        bcd = x3 * np.sin(x4 * np.arctan(x5 * fz))
    else:
        bcd = (x3 * fz + x4) * fz * np.exp(-x5 * fz)
    e = (x6 * fz + x7) * fz + x8
    return safe_divide(bcd, c * d), c, d, e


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

    def _curves(self, inputs: Inputs) -> Dict[str, Tuple[np.ndarray, ...]]:
        """Return per output (B, C, D, E, Sh, Sv) in SI slip units and the ISO sign."""
        p = self._params
        scale = p['friction_scale']
        if p['coefficients'] == 'bakker1987':
            load_kn = inputs.normal_load / 1000.0
            curves = {}
            for output, slip_scale, sign in (('fx', _PERCENT, 1.0), ('fy', _DEG, 1.0),
                                             ('mz', _DEG, -1.0)):
                b, c, d, e = bakker_coefficients(output, load_kn)
                curves[output] = (b * slip_scale / scale, c, sign * d * scale, e, 0.0, 0.0)
            return curves
        return {
            output: (p[f'b{k}'] / scale, p[f'c{k}'], p[f'd{k}'] * scale, p[f'e{k}'],
                     p[f'sh{k}'], p[f'sv{k}'])
            for output, k in (('fx', 'x'), ('fy', 'y'), ('mz', 'z'))
        }

    def _evaluate(self, inputs: Inputs) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        curves = self._curves(inputs)
        kappa = inputs.slip_ratio
        alpha = inputs.slip_angle
        bx, cx = curves['fx'][:2]
        by, cy = curves['fy'][:2]
        # Normalized slips: slip over the slip where the linear curve reaches D.
        nx = kappa * bx * cx
        ny = alpha * by * cy
        rho = np.hypot(nx, ny)
        share_x = safe_divide(np.abs(nx), rho, where_zero=1.0)
        share_y = safe_divide(np.abs(ny), rho, where_zero=1.0)
        kappa_eq = np.sign(kappa) * safe_divide(rho, bx * cx)
        alpha_eq = np.sign(alpha) * safe_divide(rho, by * cy)
        fx = share_x * _shifted(curves['fx'], kappa_eq)
        fy = -share_y * _shifted(curves['fy'], alpha_eq)
        mz = share_y * _shifted(curves['mz'], alpha_eq)
        return fx, fy, mz


def _shifted(curve: Tuple[np.ndarray, ...], slip: np.ndarray) -> np.ndarray:
    b, c, d, e, sh, sv = curve
    return magic_formula(slip + sh, b, c, d, e) + sv
