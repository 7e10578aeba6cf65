"""
Fit data whose reference is the forces observed from the car's motion, not measured ones.

A model's per-wheel forces (each wheel at its own kappa, alpha, Fz and speed; right
wheels mounted as right tyres) are mapped through the balance the observation uses
(:mod:`tire_force_node.estimation.observed_forces`): rotated into the vehicle frame by
each wheel's steering angle, their lateral sum and yaw moment (sum x Fy - y Fx + Mz) give
the single-track axle forces ``(b sum Fy + M) / L`` and ``(a sum Fy - M) / L``, compared
with the observed ones; each wheel's observed Fx is compared with its Fx. A perfect
model then leaves only the observation's noise. One set per axle
(:class:`~tire_force_node.fitting.axle_models.AxleModels`) gives the front wheels (the first
two) the front set and the rear ones the rear set.

:class:`ObservedFitData` has the interface :func:`tire_force_node.fitting.problem.fit`
uses (``fx``, ``fy``, ``normal_load``, ``predict``, ``measured_count``): "fx" is every
wheel's Fx (N*4 values), "fy" the two axle forces (then NaN up to N*4).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple, Union

import numpy as np
from tire_force_node.fitting.axle_models import AxleModels
from tire_force_node.fitting.data import FitDataError
from tire_force_node.models import TireModel

#: Lateral excitation below this RMS of m f_y / (m g) (0.05 g) determines no lateral
#: tyre parameter: the fit refuses it.
MIN_LATERAL_EXCITATION = 0.05
GRAVITY = 9.81


@dataclass(frozen=True)
class ObservedFitData:
    """
    N instants of four wheels' inputs (N, 4) and the forces observed at them.

    ``x``, ``y`` (4,): wheel centres from the CG, m; ``steering`` (N, 4) rad; ``front``,
    ``rear`` (N,) observed axle lateral forces; ``wheel_fx`` (N, 4), NaN where not observed.
    """

    source: str
    slip_ratio: np.ndarray
    slip_angle: np.ndarray
    wheel_load: np.ndarray
    wheel_speed: np.ndarray
    steering: np.ndarray
    x: np.ndarray
    y: np.ndarray
    cg_to_front_axle: float
    wheelbase: float
    front: np.ndarray
    rear: np.ndarray
    wheel_fx: np.ndarray
    notes: Tuple[str, ...] = ()
    label: str = 'observed'
    #: (N, 4) rad; None: zero.
    camber: Optional[np.ndarray] = None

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

    def wheel_forces(self, model: Union[TireModel, AxleModels]
                     ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """
        Return the model's (Fx, Fy, Mz) (N, 4), right wheels mounted as right tyres.

        An :class:`AxleModels` gives the front wheels its front set, the rear its rear set.
        """
        left = self.y > 0.0
        camber = np.zeros(self.slip_ratio.shape) if self.camber is None else self.camber
        count = self.slip_ratio.shape[1]
        per_wheel = model.wheel_models(count) if isinstance(model, AxleModels) \
            else [model] * count
        parts = []
        for one in {id(m): m for m in per_wheel}.values():
            for side, mask in (('left', left), ('right', ~left)):
                wheels = mask & np.array([m is one for m in per_wheel])
                if not wheels.any():
                    continue
                mounted = one.with_parameters(tyre_side=side) \
                    if 'tyre_side' in one.parameters else one
                parts.append((wheels, mounted.forces(
                    self.slip_ratio[:, wheels], self.slip_angle[:, wheels],
                    self.wheel_load[:, wheels], speed=self.wheel_speed[:, wheels],
                    camber=camber[:, wheels])))
        out = [np.empty(self.slip_ratio.shape) for _ in range(3)]
        for wheels, result in parts:
            for whole, part in zip(out, result):
                whole[:, wheels] = part
        return out[0], out[1], out[2]

    def axle_forces(self, model: TireModel) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the model's (front, rear) single-track axle forces and its wheel Fx."""
        fx, fy, mz = self.wheel_forces(model)
        cos, sin = np.cos(self.steering), np.sin(self.steering)
        body_x, body_y = cos * fx - sin * fy, sin * fx + cos * fy
        moment = (self.x * body_y - self.y * body_x).sum(axis=1) + mz.sum(axis=1)
        lateral = body_y.sum(axis=1)
        a = self.cg_to_front_axle
        b = self.wheelbase - a
        return (b * lateral + moment) / self.wheelbase, \
            (a * lateral - moment) / self.wheelbase, fx

    def predict(self, model: TireModel) -> Tuple[np.ndarray, np.ndarray]:
        """Return (wheel Fx flat, axle forces padded) of ``model``, as ``fx``, ``fy``."""
        front, rear, fx = self.axle_forces(model)
        pad = np.full(self.wheel_load.size - 2 * len(front), np.nan)
        return fx.ravel(), np.concatenate([front, rear, pad])


def check_excitation(data: ObservedFitData, mass: float) -> None:
    """Raise ``FitDataError`` when the observed lateral forces excite no tyre parameter."""
    lateral = data.front + data.rear
    rms = float(np.sqrt(np.nanmean(lateral ** 2))) if np.isfinite(lateral).any() else 0.0
    if rms < MIN_LATERAL_EXCITATION * mass * GRAVITY:
        raise FitDataError(f'{data.source}: no lateral excitation (observed lateral force RMS '
                           f'{rms:.0f} N, below {MIN_LATERAL_EXCITATION:g} g = '
                           f'{MIN_LATERAL_EXCITATION * mass * GRAVITY:.0f} N): no lateral '
                           'tyre parameter is determined; drive corners')
