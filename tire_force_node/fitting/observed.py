"""
Fit data whose reference is the forces observed from the car's motion, not measured ones.

The instants and the balance that maps a model's per-wheel forces to the observed axle
forces are the comparison's (:mod:`tire_force_node.comparison.observed`): the residuals are
the single-track axle forces of the model's wheel forces minus the observed ones, and each
observed wheel Fx minus the model's. A perfect model then leaves only the observation's
noise.

:class:`ObservedFitData` has the interface :func:`tire_force_node.fitting.problem.fit`
uses (``fx``, ``fy``, ``normal_load``, ``predict``, ``measured_count``): "fx" is every
wheel's Fx (N*4 values), "fy" the two axle forces (then NaN up to N*4).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

import numpy as np
from tire_force_node.comparison.observed import (excitation_problem, lateral_sum_squares,
                                                 ObservedInstants)
from tire_force_node.fitting.data import FitDataError
from tire_force_node.models import TireModel


@dataclass(frozen=True)
class ObservedFitData(ObservedInstants):
    """The observed instants as fit data (see module)."""

    def __len__(self) -> int:
        """Return the number of residual slots (four per instant)."""
        return int(self.wheel_load.size)

    @property
    def fx(self) -> np.ndarray:
        """Return the observed wheel Fx, flat (N*4), NaN where not observed."""
        return self.wheel_fx.ravel()

    @property
    def fy(self) -> np.ndarray:
        """Return the observed front then rear axle forces, padded with NaN to N*4."""
        pad = np.full(self.wheel_load.size - 2 * len(self.front), np.nan)
        return np.concatenate([self.front, self.rear, pad])

    @property
    def normal_load(self) -> np.ndarray:
        """Return the wheel loads, flat (N*4)."""
        return self.wheel_load.ravel()

    def measured_count(self) -> int:
        """Return the number of observed values (wheel Fx plus axle forces)."""
        return int(np.count_nonzero(np.isfinite(self.fx))
                   + np.count_nonzero(np.isfinite(self.fy)))

    def predict(self, model: TireModel) -> Tuple[np.ndarray, np.ndarray]:
        """Return (wheel Fx flat, axle forces padded) of ``model``, as ``fx``, ``fy``."""
        front, rear, fx = self.axle_forces(model)
        pad = np.full(self.wheel_load.size - 2 * len(front), np.nan)
        return fx.ravel(), np.concatenate([front, rear, pad])


def check_excitation(data: ObservedInstants, mass: float) -> None:
    """Raise ``FitDataError`` when the observed lateral forces excite no tyre parameter."""
    problem = excitation_problem(data.source, *lateral_sum_squares(data.front, data.rear),
                                 mass)
    if problem:
        raise FitDataError(problem)
