"""
A JointState's names, velocities and positions to the estimator's per-wheel inputs.

Shared by the node and the offline tool, so a joint missing from a message (or given no
velocity or position) is found by the same rule in both: that wheel gets no output for
that message, the others do.
"""

from __future__ import annotations

import math
from typing import Dict, List, NamedTuple, Sequence, Tuple

import numpy as np
from tire_force_node.estimation.parameters import EstimatorConfig


class WheelJoints(NamedTuple):
    """One message's wheel inputs, in the order of ``wheels``."""

    velocity: np.ndarray  # (4,) joint velocity, rad/s (0 where missing)
    steering: np.ndarray  # (4,) road-wheel angle, rad (0 unsteered or missing)
    missing: Tuple[str, ...]  # texts naming each missing joint value, e.g. 'x (velocity)'
    usable: np.ndarray  # (4,) bool: the wheel has every value it needs


class WheelColumns(NamedTuple):
    """N messages' wheel inputs (N, 4), as :class:`WheelJoints` of each (without texts)."""

    velocity: np.ndarray  # joint velocity, rad/s (0 where missing)
    steering: np.ndarray  # road-wheel angle, rad (0 unsteered or missing)
    usable: np.ndarray  # bool: the wheel has every value it needs


class JointReader:
    """Reads JointState fields for one config; remembers the index of the last name order."""

    def __init__(self, config: EstimatorConfig) -> None:
        """Read the joints of ``config``'s wheels."""
        self.config = config
        self._names: Tuple[str, ...] = ()
        self._index: Dict[str, int] = {}

    def read(self, names: Sequence[str], velocity: Sequence[float],
             position: Sequence[float]) -> WheelJoints:
        """
        Return the wheel inputs of one JointState (names, velocity, position arrays).

        A joint is missing when its name is absent, or its array is shorter than the names,
        or its value is not finite.
        """
        names = tuple(names)
        if names != self._names:
            self._names, self._index = names, {name: i for i, name in enumerate(names)}
        config = self.config
        speeds = np.zeros(len(config.wheels))
        angles = np.zeros(len(config.wheels))
        usable = np.ones(len(config.wheels), bool)
        missing: List[str] = []
        for i, (joint, steering) in enumerate(zip(config.joints, config.steering_joints)):
            value = self._value(joint, velocity)
            if value is None:
                usable[i] = False
                missing.append(f'{joint} (velocity)')
            else:
                speeds[i] = value
            if steering:
                value = self._value(steering, position)
                if value is None:
                    usable[i] = False
                    missing.append(f'{steering} (position)')
                else:  # the road-wheel angle, from the joint's calibration
                    angles[i] = config.steering_scale[i] * value + config.steering_offset[i]
        return WheelJoints(speeds, angles, tuple(missing), usable)

    def read_columns(self, names: Sequence[str], velocity: np.ndarray,
                     position: np.ndarray) -> WheelColumns:
        """
        Return :meth:`read` of N messages with the same ``names`` at once.

        ``velocity`` and ``position`` (N, their lengths) as in the messages; the same rule
        as :meth:`read` per message, every number the same.
        """
        index = {name: i for i, name in enumerate(names)}

        def column(joint: str, values: np.ndarray) -> np.ndarray:
            i = index.get(joint)
            if i is None or i >= values.shape[1]:
                return np.full(values.shape[0], math.nan)
            return values[:, i].astype(float)
        config = self.config
        count = velocity.shape[0]
        speeds = np.zeros((count, len(config.wheels)))
        angles = np.zeros((count, len(config.wheels)))
        usable = np.ones((count, len(config.wheels)), bool)
        for i, (joint, steering) in enumerate(zip(config.joints, config.steering_joints)):
            value = column(joint, velocity)
            found = np.isfinite(value)
            usable[:, i] &= found
            speeds[found, i] = value[found]
            if steering:
                value = column(steering, position)
                found = np.isfinite(value)
                usable[:, i] &= found
                angles[found, i] = config.steering_scale[i] * value[found] \
                    + config.steering_offset[i]
        return WheelColumns(speeds, angles, usable)

    def efforts(self, names: Sequence[str], effort: Sequence[float]) -> np.ndarray:
        """
        Return each wheel joint's effort (4,) of one JointState, NaN where it has none.

        Called after :meth:`read` of the same message (it uses that name order). An absent
        effort is no missing joint: only a wheel with a known torque uses it.
        """
        if tuple(names) != self._names:
            self._names = tuple(names)
            self._index = {name: i for i, name in enumerate(self._names)}
        values = [self._value(joint, effort) for joint in self.config.joints]
        return np.array([math.nan if v is None else v for v in values])

    def _value(self, joint: str, values: Sequence[float]) -> float | None:
        index = self._index.get(joint)
        if index is None or index >= len(values):
            return None
        value = float(values[index])
        return value if math.isfinite(value) else None
