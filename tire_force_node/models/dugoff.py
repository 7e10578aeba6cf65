"""
Dugoff tire model and the modified Dugoff model of the reference paper.

The paper writes Dugoff (its eqs 4-9) in braking slip S >= 0. Here it is written in the
ISO slip ratio kappa = -S, which makes one formula for braking and driving::

    Fx = Ca * kappa / (1 + kappa) * f(lam)
    Fy = -Cb * tan(alpha) / (1 + kappa) * f(lam)
    lam = mu * Fz * (1 + kappa) / (2 * sqrt((Ca * kappa)**2 + (Cb * tan(alpha))**2))
    f(lam) = lam * (2 - lam) for lam < 1, else 1
    mu = mu0 * (1 - As * Vs),  Vs = u * sqrt(kappa**2 + tan(alpha)**2)

In the sliding branch (lam < 1) the factor (1 + kappa) cancels, so the model is finite at
lock-up (kappa = -1). The modified model (eqs 10-17) multiplies Fx by g_x and Fy by g_y::

    g_x = (a - b * mu) * kappa**2 - (c - d * mu) * |kappa| + e   (1.15, 0.75, 1.63, 0.75, 1.5)
    g_y = (mu - p) * |tan(alpha)| + q                            (1.6, 1.5)

with absolute values so the forces stay odd in each slip (for braking they are the paper's
factors exactly). The paper tuned g_x and g_y on its sweeps only (|kappa| <= 1, |alpha| <=
20 deg): outside them the quadratic g_x grows without bound under driving slip and g_y turns
negative near 57 deg, which would flip the lateral force. So the factors are evaluated with
their slip arguments limited to that range and are never negative. Both models give Mz = 0.
"""

from __future__ import annotations

import math
from typing import Tuple

import numpy as np

from tire_force_node.models.base import Inputs, Parameter, safe_divide, TireModel

#: The paper's range for its correction factors: braking slip 0..1, slip angle 0..20 deg.
CORRECTION_MAX_SLIP_RATIO = 1.0
CORRECTION_MAX_TAN_SLIP_ANGLE = math.tan(math.radians(20.0))

DUGOFF_PARAMETERS = (
    Parameter('longitudinal_stiffness', 80000.0, 'N',
              'Longitudinal slip stiffness Ca (force per unit slip ratio), N',
              minimum=0.0, minimum_inclusive=False),
    Parameter('cornering_stiffness', 26000.0, 'N/rad',
              'Cornering stiffness Cb, N/rad', minimum=0.0, minimum_inclusive=False),
    Parameter('mu0', 0.83, '', 'Peak road friction coefficient at zero sliding speed',
              minimum=0.0, maximum=3.0, minimum_inclusive=False),
    Parameter('friction_reduction', 0.0115, 's/m',
              'Friction reduction factor As: mu = mu0 * (1 - As * Vs), s/m',
              minimum=0.0, maximum=1.0),
)


def dugoff_forces(params: dict, inputs: Inputs) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the Dugoff (Fx, Fy, mu): forces in N and the speed-reduced friction."""
    kappa = inputs.slip_ratio
    tan_alpha = np.tan(inputs.slip_angle)
    stiff_x = params['longitudinal_stiffness'] * kappa
    stiff_y = params['cornering_stiffness'] * tan_alpha
    # Twice the linear force magnitude the tire would demand without saturation.
    demand = 2.0 * np.hypot(stiff_x, stiff_y)
    sliding_speed = inputs.speed * np.hypot(kappa, tan_alpha)
    mu = np.maximum(params['mu0'] * (1.0 - params['friction_reduction'] * sliding_speed), 0.0)
    grip = mu * inputs.normal_load
    one_plus_kappa = 1.0 + kappa  # >= 0 after clamping kappa >= -1
    lam = safe_divide(grip * one_plus_kappa, demand, where_zero=np.inf)
    # Sliding branch: f(lam)/(1 + kappa) = grip * (2 - lam) / demand; no 1/(1 + kappa).
    sliding = safe_divide(grip * (2.0 - np.minimum(lam, 1.0)), demand)
    # Adhesion branch (lam >= 1) implies 1 + kappa > 0 whenever any slip is present.
    adhesion = safe_divide(np.ones_like(one_plus_kappa), one_plus_kappa)
    scale = np.where(lam >= 1.0, adhesion, sliding)
    return stiff_x * scale, -stiff_y * scale, mu


class Dugoff(TireModel):
    """Dugoff's analytical tire model (paper eqs 4-9), Mz = 0."""

    NAME = 'dugoff'
    DESCRIPTION = 'Dugoff (1970) analytical model with speed-dependent friction'
    PARAMETERS = DUGOFF_PARAMETERS

    def _evaluate(self, inputs: Inputs) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        fx, fy, _ = dugoff_forces(self._params, inputs)
        return fx, fy, np.zeros_like(fx)


class ModifiedDugoff(TireModel):
    """Modified Dugoff model of the paper (eqs 10-17): Dugoff times g_x and g_y, Mz = 0."""

    NAME = 'modified_dugoff'
    DESCRIPTION = "Dugoff with the paper's slip- and friction-dependent correction factors"
    PARAMETERS = DUGOFF_PARAMETERS + (
        Parameter('gx_quadratic', 1.15, '', 'g_x: constant part of the kappa^2 coefficient'),
        Parameter('gx_quadratic_mu', 0.75, '', 'g_x: mu part of the kappa^2 coefficient'),
        Parameter('gx_linear', 1.63, '', 'g_x: constant part of the |kappa| coefficient'),
        Parameter('gx_linear_mu', 0.75, '', 'g_x: mu part of the |kappa| coefficient'),
        Parameter('gx_constant', 1.5, '', 'g_x: value at zero slip (stiffness factor)',
                  minimum=0.0),
        Parameter('gy_linear', 1.6, '', 'g_y: |tan(alpha)| coefficient is (mu - gy_linear)'),
        Parameter('gy_constant', 1.5, '', 'g_y: value at zero slip angle (stiffness factor)',
                  minimum=0.0),
    )

    def _evaluate(self, inputs: Inputs) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        p = self._params
        fx, fy, mu = dugoff_forces(p, inputs)
        s = np.minimum(np.abs(inputs.slip_ratio), CORRECTION_MAX_SLIP_RATIO)
        t = np.minimum(np.abs(np.tan(inputs.slip_angle)), CORRECTION_MAX_TAN_SLIP_ANGLE)
        g_x = ((p['gx_quadratic'] - p['gx_quadratic_mu'] * mu) * s * s
               - (p['gx_linear'] - p['gx_linear_mu'] * mu) * s + p['gx_constant'])
        g_y = (mu - p['gy_linear']) * t + p['gy_constant']
        # A negative factor would reverse the force: the correction can only scale it down.
        return fx * np.maximum(g_x, 0.0), fy * np.maximum(g_y, 0.0), np.zeros_like(fx)
