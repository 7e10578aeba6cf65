"""
A model's per-wheel forces set against the forces observed from the car's motion.

The instants of an estimated log (:class:`ObservedInstants`): each wheel's inputs, the
steering angles, the car's geometry and the observed forces. A model's per-wheel forces
(each wheel at its own kappa, alpha, Fz and speed; right wheels mounted as right tyres)
are mapped through the balance the observation uses
(:mod:`tire_force_node.estimation.observed_forces`): rotated into the vehicle frame by
each wheel's steering angle, their sums ``sum Fx``, ``sum Fy`` and yaw moment
``M = sum (x Fy - y Fx) + sum Mz`` give the single-track axle forces ``(b sum Fy + M) / L``
and ``(a sum Fy - M) / L`` and the accelerations the model predicts: ``a_y = sum Fy / m``,
``r' = M / I_z``, ``a_x = (sum Fx - D) / m`` (D the drag the observation added). A perfect
model then leaves only the observation's noise. Used by ``tire_force_fit --reference
observed`` (its residuals) and ``tire_force_compare --reference observed`` (its errors).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple, Union

import numpy as np
from tire_force_node.models import TireModel

#: Lateral excitation below this RMS of m f_y / (m g) (0.05 g) determines no lateral
#: tyre parameter: the fit and the comparison refuse it.
MIN_LATERAL_EXCITATION = 0.05
GRAVITY = 9.81


@dataclass(frozen=True)
class ObservedInstants:
    """
    N instants of four wheels' inputs (N, 4) and the forces observed at them.

    ``x``, ``y`` (4,): wheel centres from the CG, m; ``steering`` (N, 4) rad; ``front``,
    ``rear`` (N,) observed axle lateral forces, N; ``wheel_fx`` (N, 4), NaN where not
    observed; ``vehicle`` (N, 3) the observed totals of ``vehicle/observed_force``
    (m f_x + D, m f_y in N, I_z r' in N m), NaN where absent (None: not read).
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
    vehicle: Optional[np.ndarray] = None
    #: Whether the model's wheel Fx enters the axle balance (the fit leaves it out where no
    #: wheel Fx is observed: :func:`tire_force_node.fitting.observed.without_unobserved_fx`).
    balance_fx: bool = True
    #: The wheels' names, in the columns' order (the estimator's), or () if not known.
    wheels: Tuple[str, ...] = ()

    def tyre_sides(self) -> Tuple[str, ...]:
        """Return the side each wheel's tyre is mounted on: left (y > 0) or right."""
        return tuple('left' if y > 0.0 else 'right' for y in self.y)

    def wheel_forces(self, model: Union[TireModel, Sequence[TireModel]]
                     ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """
        Return the model's (Fx, Fy, Mz) (N, 4), right wheels mounted as right tyres.

        ``model``: one for every wheel, or one per wheel (its own or its axle's set).
        """
        count = self.slip_ratio.shape[1]
        per_wheel = [model] * count if isinstance(model, TireModel) else list(model)
        sides = np.array(self.tyre_sides())
        camber = np.zeros(self.slip_ratio.shape) if self.camber is None else self.camber
        parts = []
        for one in {id(m): m for m in per_wheel}.values():
            for side, mask in (('left', sides == 'left'), ('right', sides == 'right')):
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

    def body_forces(self, model: TireModel
                    ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Return :meth:`body_sums` of the model's wheel forces and its wheel Fx (N, 4)."""
        fx, fy, mz = self.wheel_forces(model)
        return self.body_sums(fx, fy, mz) + (fx,)

    def body_sums(self, fx: np.ndarray, fy: np.ndarray,
                  mz: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """
        Return the vehicle-frame sums (N,) of wheel forces (N, 4) in their wheel frames.

        Sum Fx and sum Fy, N, and the yaw moment about the CG, N m (Mz in N m).
        """
        cos, sin = np.cos(self.steering), np.sin(self.steering)
        body_x, body_y = cos * fx - sin * fy, sin * fx + cos * fy
        moment = (self.x * body_y - self.y * body_x).sum(axis=1) + mz.sum(axis=1)
        return body_x.sum(axis=1), body_y.sum(axis=1), moment

    def axle_forces(self, model: TireModel) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the model's (front, rear) single-track axle forces and its wheel Fx."""
        fx, fy, mz = self.wheel_forces(model)
        _, lateral, moment = self.body_sums(fx if self.balance_fx else np.zeros_like(fx), fy,
                                            mz)
        return self.single_track(lateral, moment) + (fx,)

    def single_track(self, lateral: np.ndarray,
                     moment: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Return the (front, rear) axle forces of a lateral sum (N) and yaw moment (N m)."""
        a = self.cg_to_front_axle
        b = self.wheelbase - a
        return (b * lateral + moment) / self.wheelbase, (a * lateral - moment) / self.wheelbase

    def axle_slip_angles(self) -> Tuple[np.ndarray, np.ndarray]:
        """Return each axle's mean slip angle (N,), rad (front wheels: x > 0)."""
        front = self.x > 0.0
        return (self.slip_angle[:, front].mean(axis=1),
                self.slip_angle[:, ~front].mean(axis=1))


def lateral_sum_squares(front: np.ndarray, rear: np.ndarray) -> Tuple[int, float]:
    """Return (instants, sum of squares N^2) of the observed lateral force front + rear."""
    lateral = (front + rear)[np.isfinite(front + rear)]
    return int(lateral.size), float(np.einsum('i,i->', lateral, lateral))


def excitation_problem(source: str, count: int, sum_squares: float,
                       mass: float) -> Optional[str]:
    """
    Return why the observed lateral forces excite no tyre parameter, or None.

    ``count`` and ``sum_squares`` are :func:`lateral_sum_squares` (of one bag, or summed
    over several); ``mass`` kg. Below ``MIN_LATERAL_EXCITATION`` g RMS nothing lateral is
    determined: neither a fit nor a ranking of the axle forces means anything there.
    """
    rms = float(np.sqrt(sum_squares / count)) if count else 0.0
    limit = MIN_LATERAL_EXCITATION * mass * GRAVITY
    if rms >= limit:
        return None
    return (f'{source}: no lateral excitation (observed lateral force RMS {rms:.0f} N, '
            f'below {MIN_LATERAL_EXCITATION:g} g = {limit:.0f} N): no lateral tyre '
            'parameter is determined; drive corners')
