"""
Magic Formula 6.1 and 5.2 steady-state equations of forces and moments.

Pacejka, Tire and Vehicle Dynamics, 3rd ed., 2012, eqs 4.E1-4.E78, in the forms of
MFeval 4.0's solver where MFeval departs from the book to match TNO's solver (Besselink,
Schmeitz & Pacejka 2010, "An improved Magic Formula/Swift tyre model that can handle
inflation pressure changes", Vehicle System Dynamics 48 sup1, eqs A54-A60 and the draft's
eq 49): Bt (A58), Dt (A60), the equivalent slip angles (A54, A55), the moment arm s (A56),
Mx (draft eq 49) and My (A48), with MFeval's low-speed handling of My.

The same code evaluates MF 5.2 / PAC2002 files (``mf52``), switching as MFeval does for
FITTYP 6 at its three MF 5.2 forms: the camber shift SHy = ... + PHY3 gamma* LKYC, the
combined aligning torque Mz = -t (Fy - SVyk) + Mzr + s Fx and the rolling resistance
My = -R0 Fz LMY (QSY1 + QSY2 Fx/Fz0 + QSY3 |Vx/V0| + QSY4 (Vx/V0)^4). Its files have no
pressure terms (``Settings.pressure_ratio`` 1, the PP* coefficients 0).

Written once against an ``ops`` namespace of elementary functions, so the same code runs
vectorized on numpy arrays (:data:`NUMPY_OPS`) and per sample on Python floats
(:data:`MATH_OPS`, used by the benchmark's plain loop).

Frame and signs: ISO-W (TYDEX W), as the ``.tir`` coefficients are fitted; +kappa gives
+Fx, +alpha gives -Fy and (at small alpha) +Mz, a positive camber (rotation about x,
wheel top towards -y) gives camber thrust -Fy for usual coefficients (PKY6 < 0).
Turn slip is not modelled (all zeta = 1) and the speed is a magnitude (Vcx >= 0), so
every sgn(Vcx) factor is 1.

:func:`evaluate` also does the input handling that belongs to the file: mirroring for a
tyre mounted on the other side, clamping to the file's ranges, the Fz < FZMIN fade and the
low-speed (VXLOW) reductions; see its docstring.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from types import SimpleNamespace
from typing import Any, NamedTuple

import numpy as np

from tire_force_node.models.magic_formula import magic_formula
from tire_force_node.models.tir_coefficients import Coefficients

#: Small number of the book (4.E6a) keeping denominators away from zero.
EPSILON = 1e-6
_TINY = 1e-12


def _np_sgn(x: Any) -> Any:
    return np.where(x >= 0.0, 1.0, -1.0)


def _math_sgn(x: float) -> float:
    return 1.0 if x >= 0.0 else -1.0


def _math_clip(x: float, low: float, high: float) -> float:
    return min(max(x, low), high)


def _math_where(condition: bool, a: float, b: float) -> float:
    return a if condition else b


#: Elementwise functions on numpy arrays.
NUMPY_OPS = SimpleNamespace(sin=np.sin, cos=np.cos, tan=np.tan, atan=np.arctan, exp=np.exp,
                            sqrt=np.sqrt, abs=np.abs, sgn=_np_sgn, minimum=np.minimum,
                            clip=np.clip, where=np.where)
#: The same functions on Python floats.
MATH_OPS = SimpleNamespace(sin=math.sin, cos=math.cos, tan=math.tan, atan=math.atan,
                           exp=math.exp, sqrt=math.sqrt, abs=abs, sgn=_math_sgn, minimum=min,
                           clip=_math_clip, where=_math_where)


@dataclass(frozen=True)
class Settings:
    """
    The run-time settings of an evaluation.

    ``pressure_ratio`` is the inflation pressure over NOMPRES (already resolved, within
    the file's range; 1 for MF 5.2); ``friction_scale`` multiplies LMUX and LMUY;
    ``mirror`` evaluates the file's tyre mirrored (mounted on the side opposite to its
    TYRESIDE); ``mf52`` selects the MF 5.2 forms of SHy, Mz and My.
    """

    pressure_ratio: float
    friction_scale: float
    mirror: bool
    mf52: bool = False


class Outputs(NamedTuple):
    """
    Forces (N) and moments (N*m) in ISO-W, combined slip, and the pure-slip values.

    ``fx0``, ``fy0`` and ``mz0`` are the pure-slip Fx(kappa), Fy(alpha) and Mz(alpha) at
    the same inputs (after clamping and low-speed handling).
    """

    fx: Any
    fy: Any
    mx: Any
    my: Any
    mz: Any
    fx0: Any
    fy0: Any
    mz0: Any


def weighting(x: Any, b: Any, c: Any, e: Any, ops: Any) -> Any:
    """Return cos(C atan(B x - E (B x - atan(B x)))), the combined-slip weighting."""
    bx = b * x
    return ops.cos(c * ops.atan(bx - e * (bx - ops.atan(bx))))


def evaluate(c: Coefficients, kappa: Any, alpha: Any, gamma: Any, fz: Any, speed: Any,
             settings: Settings, ops: Any = NUMPY_OPS) -> Outputs:
    """
    Evaluate the MF 6.1 (or, with ``settings.mf52``, MF 5.2) forces and moments.

    As MFeval, the low-speed reductions act on the inputs first and the file's ranges
    clamp the result (MFeval's parseInputs).

    :param kappa: slip ratio, any value (< -1: the wheel spins backwards); below VXLOW
        scaled by Vcx/VXLOW, then clamped to [KPUMIN, KPUMAX].
    :param alpha: slip angle in rad; scaled by (Vcx + |Vsy|)/VXLOW where that is below 1,
        then clamped to [ALPMIN, ALPMAX].
    :param gamma: inclination (camber) in rad; clamped to [CAMMIN, CAMMAX].
    :param fz: normal load in N, > 0. Above FZMAX the load is held at FZMAX (My: not, as
        MFeval); below FZMIN the equations are evaluated at FZMIN and every output is
        scaled by Fz/FZMIN, so the forces fade to zero with the load instead of jumping.
    :param speed: wheel-plane speed Vcx in m/s, >= 0. Below VXLOW the curve shifts,
        trail and residual torque are scaled by (1 - cos(pi Vcx/VXLOW))/2 and My by
        sin(pi/2 Vw/VXLOW) while the wheel speed Vw = (1 + kappa) Vcx is within
        +-VXLOW (MFeval's low-speed handling).
    :return: :class:`Outputs` (mirrored back when ``settings.mirror``).
    """
    side = -1.0 if settings.mirror else 1.0
    gamma = ops.clip(side * gamma, c['CAMMIN'], c['CAMMAX'])
    fz_min = c['FZMIN']
    load = ops.clip(fz, fz_min, c['FZMAX'])
    fade = ops.where(fz < fz_min, fz / fz_min, 1.0) if fz_min > 0.0 else 1.0

    vxlow = c['VXLOW']
    low = speed < vxlow
    wheel_speed = (1.0 + kappa) * speed
    kappa = ops.clip(kappa * ops.where(low, speed / vxlow, 1.0), c['KPUMIN'], c['KPUMAX'])
    smooth = ops.where(low, 0.5 * (1.0 - ops.cos(math.pi * speed / vxlow)), 1.0)
    alpha = side * alpha
    speed_sum = speed * (1.0 + ops.abs(ops.tan(alpha)))
    alpha = ops.clip(alpha * ops.where(speed_sum < vxlow, speed_sum / vxlow, 1.0),
                     c['ALPMIN'], c['ALPMAX'])

    # Basic quantities (4.E1-4.E8, Amu = 1 as TNO and MFeval: lambda' = lambda*).
    fz0p = c['LFZO'] * c['FNOMIN']
    dfz = (load - fz0p) / fz0p
    dpi = settings.pressure_ratio - 1.0
    alpha_s = ops.tan(alpha)
    gamma_s = ops.sin(gamma)
    lmux = c['LMUX'] * settings.friction_scale
    lmuy = c['LMUY'] * settings.friction_scale
    if c['LMUV'] != 0.0:
        slip_speed = speed * ops.sqrt(kappa * kappa + alpha_s * alpha_s)
        decay = 1.0 + c['LMUV'] * slip_speed / c['LONGVL']
        lmux = lmux / decay
        lmuy = lmuy / decay
    cos_alpha_prime = speed / (speed * ops.sqrt(1.0 + alpha_s * alpha_s) + EPSILON)

    # Pure longitudinal slip (4.E9-4.E18).
    cx = c['PCX1'] * c['LCX']
    mux = ((c['PDX1'] + c['PDX2'] * dfz) * (1.0 + c['PPX3'] * dpi + c['PPX4'] * dpi * dpi)
           * (1.0 - c['PDX3'] * gamma * gamma) * lmux)
    dx = mux * load
    kxk = (load * (c['PKX1'] + c['PKX2'] * dfz) * ops.exp(c['PKX3'] * dfz)
           * (1.0 + c['PPX1'] * dpi + c['PPX2'] * dpi * dpi) * c['LKX'])
    bx = kxk / (cx * dx + EPSILON * ops.sgn(dx))
    shx = (c['PHX1'] + c['PHX2'] * dfz) * c['LHX'] * smooth
    svx = load * (c['PVX1'] + c['PVX2'] * dfz) * c['LVX'] * lmux * smooth
    kappa_x = kappa + shx
    ex = ops.minimum((c['PEX1'] + c['PEX2'] * dfz + c['PEX3'] * dfz * dfz)
                     * (1.0 - c['PEX4'] * ops.sgn(kappa_x)) * c['LEX'], 1.0)
    fx0 = magic_formula(kappa_x, bx, cx, dx, ex, ops) + svx

    # Pure lateral slip (4.E19-4.E30), with camber and at zero camber (for Mz, 4.E32).
    lat = _lateral(c, ops, alpha_s, gamma_s, load, dfz, dpi, lmuy, smooth, settings.mf52)
    lat0 = _lateral(c, ops, alpha_s, 0.0, load, dfz, dpi, lmuy, smooth, settings.mf52)

    # Combined slip Fx (4.E50-4.E57).
    bxa = ((c['RBX1'] + c['RBX3'] * gamma_s * gamma_s) * ops.cos(ops.atan(c['RBX2'] * kappa))
           * c['LXAL'])
    exa = ops.minimum(c['REX1'] + c['REX2'] * dfz, 1.0)
    shxa = c['RHX1']
    gxa = (weighting(alpha_s + shxa, bxa, c['RCX1'], exa, ops)
           / _nonzero(weighting(shxa, bxa, c['RCX1'], exa, ops), ops))
    fx = gxa * fx0

    # Combined slip Fy (4.E58-4.E67); Gyk depends on camber only through RBY4.
    gyk = _gyk(c, ops, kappa, alpha_s, gamma_s, dfz)
    dvyk = (lat.mu * load * (c['RVY1'] + c['RVY2'] * dfz + c['RVY3'] * gamma_s)
            * ops.cos(ops.atan(c['RVY4'] * alpha_s)))
    svyk = dvyk * ops.sin(c['RVY5'] * ops.atan(c['RVY6'] * kappa)) * c['LVYKA'] * smooth
    fy = gyk * lat.fy0 + svyk

    # Aligning torque, pure (4.E31-4.E49) and combined (4.E71-4.E78).
    r0 = c['UNLOADED_RADIUS']
    kya_p = lat.kya + EPSILON * ops.sgn(lat.kya)
    alpha_r = alpha_s + lat.shy + lat.svy / kya_p
    alpha_t = alpha_s + (c['QHZ1'] + c['QHZ2'] * dfz + (c['QHZ3'] + c['QHZ4'] * dfz) * gamma_s)
    # Bt and Dt in the MF-Tyre 6.1 form (QBZ4 gamma + QBZ5 |gamma|, QDZ3 gamma).
    bt = ((c['QBZ1'] + c['QBZ2'] * dfz + c['QBZ3'] * dfz * dfz)
          * (1.0 + c['QBZ4'] * gamma + c['QBZ5'] * ops.abs(gamma)) * c['LKY'] / lmuy)
    ct = c['QCZ1']
    dt = (load * (r0 / fz0p) * (c['QDZ1'] + c['QDZ2'] * dfz) * (1.0 - c['PPZ1'] * dpi)
          * (1.0 + c['QDZ3'] * gamma + c['QDZ4'] * gamma * gamma) * c['LTR'])
    et = ops.minimum((c['QEZ1'] + c['QEZ2'] * dfz + c['QEZ3'] * dfz * dfz)
                     * (1.0 + (c['QEZ4'] + c['QEZ5'] * gamma_s) * (2.0 / math.pi)
                        * ops.atan(bt * ct * alpha_t)), 1.0)
    br = c['QBZ9'] * c['LKY'] / lmuy + c['QBZ10'] * lat.b * lat.c
    dr = (load * r0 * ((c['QDZ6'] + c['QDZ7'] * dfz) * c['LRES']
                       + ((c['QDZ8'] + c['QDZ9'] * dfz) * (1.0 + c['PPZ2'] * dpi)
                          + (c['QDZ10'] + c['QDZ11'] * dfz) * ops.abs(gamma_s))
                       * gamma_s * c['LKZC'])
          * lmuy * ops.cos(alpha))
    # The trail carries cos(alpha') (4.E33, 4.E73); Mzr only the cos(alpha) of Dr (4.E36).
    trail_scale = cos_alpha_prime * smooth
    t0 = magic_cosine(alpha_t, bt, ct, dt, et, ops) * trail_scale
    mzr0 = dr * ops.cos(ops.atan(br * alpha_r)) * smooth
    mz0 = -t0 * lat0.fy0 + mzr0

    # Equivalent slip angles: MFeval's A54/A55, atan(sqrt(tan^2 a + (Kxk/Kya' k)^2)),
    # not the book's 4.E77/4.E78 sqrt(a^2 + ...), which differ from TNO at negative camber.
    stiffness_ratio = kxk / kya_p * kappa
    ratio_sq = stiffness_ratio * stiffness_ratio
    tan_t = ops.tan(alpha_t)
    tan_r = ops.tan(alpha_r)
    alpha_t_eq = ops.atan(ops.sqrt(tan_t * tan_t + ratio_sq)) * ops.sgn(alpha_t)
    alpha_r_eq = ops.atan(ops.sqrt(tan_r * tan_r + ratio_sq)) * ops.sgn(alpha_r)
    t = magic_cosine(alpha_t_eq, bt, ct, dt, et, ops) * trail_scale
    mzr = dr * ops.cos(ops.atan(br * alpha_r_eq)) * smooth
    # Moment arm of Fx: MFeval's A56, Fy over the unscaled FNOMIN and gamma itself (the
    # book's 4.E76 has Fz0' = LFZO FNOMIN and gamma* = sin gamma).
    s = r0 * (c['SSZ1'] + c['SSZ2'] * (fy / c['FNOMIN']) + (c['SSZ3'] + c['SSZ4'] * dfz)
              * gamma) * c['LS']
    # MF 5.2 (MF-Tyre equation manual, MFeval FITTYP 6): the trail acts on Fy - SVyk;
    # MF 6.1 (4.E71, 4.E74): on Fy' = Gyk Fy0 at zero camber.
    lateral_for_trail = fy - svyk if settings.mf52 else gyk * lat0.fy0
    mz = -t * lateral_for_trail + mzr + s * fx

    mx = _overturning(c, ops, load, gamma, fy, dpi)
    # My at the load as given (MFeval: the unclamped Fz; below FZMIN the fade applies).
    my_load = ops.where(fz > fz_min, fz, fz_min)
    rolling = _rolling_mf52 if settings.mf52 else _rolling
    my = (rolling(c, ops, my_load, gamma, fx, speed, settings.pressure_ratio)
          * _rolling_low_speed(ops, wheel_speed, vxlow))

    return Outputs(fx * fade, side * fy * fade, side * mx * fade, my * fade,
                   side * mz * fade, fx0 * fade, side * lat.fy0 * fade, side * mz0 * fade)


def magic_cosine(x: Any, b: Any, c: Any, d: Any, e: Any, ops: Any) -> Any:
    """Return D cos(C atan(B x - E (B x - atan(B x)))), the pneumatic trail curve."""
    return d * weighting(x, b, c, e, ops)


class _Lateral(NamedTuple):
    fy0: Any
    mu: Any
    kya: Any
    shy: Any
    svy: Any
    b: Any
    c: Any


def _lateral(c: Coefficients, ops: Any, alpha_s: Any, gamma_s: Any, load: Any, dfz: Any,
             dpi: float, lmuy: Any, smooth: Any, mf52: bool) -> _Lateral:
    """Return the pure lateral force Fy0 (4.E19-4.E30) and its curve factors."""
    kya = (c['PKY1'] * c['LFZO'] * c['FNOMIN'] * (1.0 + c['PPY1'] * dpi)
           * (1.0 - c['PKY3'] * ops.abs(gamma_s))
           * ops.sin(c['PKY4'] * ops.atan(
               load / (c['LFZO'] * c['FNOMIN'])
               / ((c['PKY2'] + c['PKY5'] * gamma_s * gamma_s) * (1.0 + c['PPY2'] * dpi))))
           * c['LKY'])
    kyg0 = load * (c['PKY6'] + c['PKY7'] * dfz) * (1.0 + c['PPY5'] * dpi) * c['LKYC']
    svyg = load * (c['PVY3'] + c['PVY4'] * dfz) * gamma_s * c['LKYC'] * lmuy
    kya_p = kya + EPSILON * ops.sgn(kya)
    if mf52:
        # MF 5.2 camber shift (MF-Tyre equation manual; MFeval for FITTYP 6).
        camber_shift = c['PHY3'] * gamma_s * c['LKYC']
    else:
        camber_shift = (kyg0 * gamma_s - svyg) / kya_p  # 4.E27
    shy = ((c['PHY1'] + c['PHY2'] * dfz) * c['LHY'] + camber_shift) * smooth
    svy = (load * (c['PVY1'] + c['PVY2'] * dfz) * c['LVY'] * lmuy + svyg) * smooth
    alpha_y = alpha_s + shy
    cy = c['PCY1'] * c['LCY']
    mu = ((c['PDY1'] + c['PDY2'] * dfz) * (1.0 + c['PPY3'] * dpi + c['PPY4'] * dpi * dpi)
          * (1.0 - c['PDY3'] * gamma_s * gamma_s) * lmuy)
    dy = mu * load
    ey = ops.minimum((c['PEY1'] + c['PEY2'] * dfz)
                     * (1.0 + c['PEY5'] * gamma_s * gamma_s
                        - (c['PEY3'] + c['PEY4'] * gamma_s) * ops.sgn(alpha_y)) * c['LEY'], 1.0)
    by = kya / (cy * dy + EPSILON * ops.sgn(dy))
    fy0 = magic_formula(alpha_y, by, cy, dy, ey, ops) + svy
    return _Lateral(fy0, mu, kya, shy, svy, by, cy)


def _gyk(c: Coefficients, ops: Any, kappa: Any, alpha_s: Any, gamma_s: Any,
         dfz: Any) -> Any:
    """Return the weighting Gyk of Fy under longitudinal slip (4.E59-4.E65)."""
    byk = ((c['RBY1'] + c['RBY4'] * gamma_s * gamma_s)
           * ops.cos(ops.atan(c['RBY2'] * (alpha_s - c['RBY3']))) * c['LYKA'])
    eyk = ops.minimum(c['REY1'] + c['REY2'] * dfz, 1.0)
    shyk = c['RHY1'] + c['RHY2'] * dfz
    return (weighting(kappa + shyk, byk, c['RCY1'], eyk, ops)
            / _nonzero(weighting(shyk, byk, c['RCY1'], eyk, ops), ops))


def _overturning(c: Coefficients, ops: Any, load: Any, gamma: Any, fy: Any,
                 dpi: float) -> Any:
    """Return the overturning moment Mx in N*m (MF-Tyre 6.1 form, as MFeval)."""
    fz0 = c['FNOMIN']
    fy_n = fy / fz0
    fz_n = load / fz0
    q6 = c['QSX6'] * fz_n
    return (c['UNLOADED_RADIUS'] * load * c['LMX']
            * (c['QSX1'] * c['LVMX'] - c['QSX2'] * gamma * (1.0 + c['PPMX1'] * dpi)
               + c['QSX3'] * fy_n
               + c['QSX4'] * ops.cos(c['QSX5'] * ops.atan(q6 * q6))
               * ops.sin(c['QSX7'] * gamma + c['QSX8'] * ops.atan(c['QSX9'] * fy_n))
               + c['QSX10'] * ops.atan(c['QSX11'] * fz_n) * gamma)
            + c['UNLOADED_RADIUS'] * c['LMX']
            * (fy * (c['QSX13'] + c['QSX14'] * ops.abs(gamma))
               - load * c['QSX12'] * gamma * ops.abs(gamma)))


def _rolling(c: Coefficients, ops: Any, load: Any, gamma: Any, fx: Any, speed: Any,
             pressure_ratio: float) -> Any:
    """Return the MF 6.1 rolling resistance moment My (A48) in N*m, < 0 rolling forward."""
    fz0 = c['FNOMIN']
    return (-c['UNLOADED_RADIUS'] * fz0 * c['LMY']
            * (_rolling_terms(c, fx, speed)
               + (c['QSY5'] + c['QSY6'] * load / fz0) * gamma * gamma)
            * (load / fz0) ** c['QSY7'] * pressure_ratio ** c['QSY8'])


def _rolling_mf52(c: Coefficients, ops: Any, load: Any, gamma: Any, fx: Any, speed: Any,
                  pressure_ratio: float) -> Any:
    """Return the MF 5.2 rolling resistance moment My in N*m (no camber, no pressure)."""
    return -c['UNLOADED_RADIUS'] * load * c['LMY'] * _rolling_terms(c, fx, speed)


def _rolling_terms(c: Coefficients, fx: Any, speed: Any) -> Any:
    """Return QSY1 + QSY2 Fx/Fz0 + QSY3 |Vx/V0| + QSY4 (Vx/V0)^4, common to both forms."""
    v = speed / c['LONGVL']
    v2 = v * v
    return c['QSY1'] + c['QSY2'] * fx / c['FNOMIN'] + c['QSY3'] * v + c['QSY4'] * v2 * v2


def _rolling_low_speed(ops: Any, wheel_speed: Any, vxlow: float) -> Any:
    """
    Return MFeval's low-speed factor of My: sin(pi/2 Vw/VXLOW) for |Vw| < VXLOW, else sgn Vw.

    ``wheel_speed`` Vw = (1 + kappa) Vcx, the speed of the wheel's circumference: My fades
    to 0 as the wheel stops turning and reverses when it spins backwards (kappa < -1),
    at every vehicle speed.
    """
    ratio = wheel_speed / vxlow
    return ops.where(ops.abs(ratio) < 1.0, ops.sin(0.5 * math.pi * ratio), ops.sgn(ratio))


def _nonzero(x: Any, ops: Any) -> Any:
    """Return ``x`` with magnitudes below 1e-12 replaced by 1e-12 (a safe divisor)."""
    return ops.where(ops.abs(x) < _TINY, _TINY, x)
