"""
Fit data whose reference is the forces observed from the car's motion, not measured ones.

The instants and the balance that maps a model's per-wheel forces to the observed axle
forces are the comparison's (:mod:`tire_force_node.comparison.observed`): the residuals are
the single-track axle forces of the model's wheel forces minus the observed ones, and each
observed wheel Fx minus the model's. A perfect model then leaves only the observation's
noise. One set per axle (:class:`~tire_force_node.fitting.axle_models.AxleModels`) gives
the front wheels (the first two) the front set and the rear ones the rear set.

:class:`ObservedFitData` has the interface :func:`tire_force_node.fitting.problem.fit`
uses (``fx``, ``fy``, ``normal_load``, ``predict``, ``measured_count``): "fx" is every
wheel's Fx (N*4 values), "fy" the two axle forces (then NaN up to N*4).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Dict, Tuple, Union

import numpy as np
from tire_force_node.comparison.observed import (excitation_problem, lateral_sum_squares,
                                                 ObservedInstants)
from tire_force_node.fitting.axle_models import AxleModels
from tire_force_node.fitting.data import FitDataError
from tire_force_node.models import TireModel

#: Instants with a wheel slower than this are not fitted by default, m/s: a slip angle is
#: the lateral velocity's noise over v_x (0.02 m/s at 4 m/s is 5 mrad, a cornering slip).
DEFAULT_MIN_SPEED = 8.0


@dataclass(frozen=True)
class ObservedFitData(ObservedInstants):
    """The observed instants as fit data (see module)."""

    def wheel_forces(self, model: Union[TireModel, AxleModels]
                     ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the model's (Fx, Fy, Mz) (N, 4); an :class:`AxleModels` per axle."""
        if isinstance(model, AxleModels):
            return super().wheel_forces(model.wheel_models(self.slip_ratio.shape[1]))
        return super().wheel_forces(model)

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


def rolling_only(data: ObservedFitData, min_speed: float) -> ObservedFitData:
    """Return ``data`` without the instants where a wheel is slower than ``min_speed``, m/s."""
    keep = np.all(np.abs(data.wheel_speed) >= min_speed, axis=1)
    if keep.all():
        return data
    instants = ('slip_ratio', 'slip_angle', 'wheel_load', 'wheel_speed', 'steering', 'front',
                'rear', 'wheel_fx') + (() if data.camber is None else ('camber',)) + \
        (() if data.vehicle is None else ('vehicle',))
    note = (f'{np.count_nonzero(~keep)} instant(s) with a wheel below {min_speed:g} m/s not '
            "fitted (their slip angles are the lateral velocity's noise over v_x)")
    return replace(data, notes=data.notes + (note,),
                   **{name: getattr(data, name)[keep] for name in instants})


def without_unobserved_fx(data: ObservedFitData) -> ObservedFitData:
    """
    Return ``data`` whose balance leaves out the model's wheel Fx when none is observed.

    The model's Fx reaches the single-track axle forces only through the yaw moment of its
    left/right difference and the steering's rotation of the front Fx. Without a wheel
    torque those are the slip ratios' noise times the slip stiffness (0.006 of a logged
    wheel speed is 480 N at 80 kN), not the real moments of a free-rolling axle or an open
    differential, which are small: a fit would tune the slip stiffness to that noise (to
    0). Left out, the Fx-only parameters have no effect and are not fitted.
    """
    if np.isfinite(data.wheel_fx).any():
        return data
    note = ("no wheel Fx observed (no wheel torques): the model's Fx is left out of the axle "
            "balance (its yaw moment and steering rotation would be the slip ratios' noise)")
    return replace(data, balance_fx=False, notes=data.notes + (note,))


def mounting_overrides(data: ObservedInstants, model: Union[TireModel, AxleModels]
                       ) -> Dict[str, Dict[str, Any]]:
    """
    Return {wheel: {'tyre_side': side}}: each wheel's tyre on the side the fit mounted it.

    The balance mounts every tyre on its own side (``ObservedInstants.wheel_forces``: the
    right wheels mirrored from a left-hand file); the node, the compare and the replay
    evaluate a model with a ``tyre_side`` (the .tir models) on the side its file says
    unless a wheel's own ``W.MODEL.tyre_side`` says otherwise. {} for the other models.
    """
    one = model.front if isinstance(model, AxleModels) else model
    if 'tyre_side' not in one.parameters:
        return {}
    if len(data.wheels) != len(data.y):
        raise ValueError(f'{data.source}: the instants do not name their wheels')
    return {wheel: {'tyre_side': side} for wheel, side in zip(data.wheels, data.tyre_sides())}
