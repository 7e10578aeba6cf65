"""
The linear tyre: cornering stiffness plus an offset, slip stiffness; no saturation.

The model an engineer fits first, and the baseline the others are ranked against::

    Fx = C_kappa * kappa
    Fy = -C_alpha * alpha + F0
    Mz = 0

(the package's sign: +alpha gives -Fy, :mod:`tire_force_node.models.base`). ``F0`` is a
lateral force at zero slip angle along the wheel's y, the same on every wheel: what a
road bank, a ply-steer or a bias of the observed forces leaves. The stiffnesses do not
change with the load or the speed and the forces grow without bound: it is right only in
the linear range, where most road driving is.
"""

from __future__ import annotations

from typing import Tuple

import numpy as np

from tire_force_node.models.base import Inputs, Parameter, TireModel


class Linear(TireModel):
    """Linear tyre: Fx = C_kappa kappa, Fy = -C_alpha alpha + F0, Mz = 0."""

    NAME = 'linear'
    DESCRIPTION = 'Linear cornering and slip stiffness with a lateral offset (no saturation)'
    PARAMETERS = (
        Parameter('cornering_stiffness', 26000.0, 'N/rad',
                  'Cornering stiffness C_alpha: -dFy/dalpha, N/rad', minimum=0.0,
                  minimum_inclusive=False),
        Parameter('lateral_offset', 0.0, 'N',
                  'Lateral force F0 at zero slip angle (wheel frame y), N'),
        Parameter('longitudinal_stiffness', 80000.0, 'N',
                  'Slip stiffness C_kappa: dFx/dkappa, N', minimum=0.0,
                  minimum_inclusive=False),
    )

    def _evaluate(self, inputs: Inputs) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        p = self._params
        fx = p['longitudinal_stiffness'] * inputs.slip_ratio
        fy = p['lateral_offset'] - p['cornering_stiffness'] * inputs.slip_angle
        return fx, fy, np.zeros_like(fx)
