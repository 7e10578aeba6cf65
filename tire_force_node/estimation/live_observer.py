"""
The live, causal form of the observed forces: one joint_states instant at a time.

:class:`LiveObserver` keeps the motion of the last ``observed_force.window`` instants and
hands their line (:func:`~tire_force_node.estimation.observed_forces.window_line`) to
:func:`~tire_force_node.estimation.observed_forces.forces_of`: the offline batch's
differentiator and equations, never a copy, without the batch's per-call set-up. Its
forces at an instant are therefore the batch's causal row there, which is the offline
(centred, zero-lag) row of the same samples, (n - 1)/2 instants earlier: the live lag.
Until the window is full, after a start, a new parameter set or a stamp that is not later
than the one before, there is no value.
"""

from __future__ import annotations

from collections import deque
from typing import Deque, List, Optional, Tuple

import numpy as np
from tire_force_node.estimation.estimator import Inputs
from tire_force_node.estimation.observed_forces import (body_values, forces_of, motion_of,
                                                        ObservedForces, ObserverSettings,
                                                        settings_from, wheel_values,
                                                        window_line)
from tire_force_node.estimation.parameters import EstimatorConfig

#: Nanoseconds per second of the stamps (as the offline tool's times: exact division).
NS_PER_S = 1_000_000_000


def unobserved(settings: ObserverSettings, wheels: Tuple[str, ...]) -> str:
    """Return which observed forces the parameters leave out and why ('' for none)."""
    parts: List[str] = []
    if not settings.yaw_inertia > 0.0:
        parts.append('no front_axle/rear_axle observed_force: vehicle.yaw_inertia is 0 '
                     '(unknown)')
    missing = [w for w, known in zip(wheels, settings.torque_known) if not known]
    if missing:
        parts.append(f'no W/observed_force of {", ".join(missing)}: W.effort_is_torque is '
                     'false (needs W.inertia)')
    return '; '.join(parts)


class LiveObserver:
    """The causal observed forces of a stream of instants (one config, one time origin)."""

    def __init__(self, config: EstimatorConfig) -> None:
        """Start with an empty window for ``config``'s parameters."""
        self.config = config
        self.settings = settings = settings_from(config.values, config.wheels, config.radius)
        self._wheels = bool(settings.torque_known.any())
        #: (stamp, time s, body values (4,), wheel values (12,)) of the last instants.
        self._rows: Deque[Tuple[int, float, np.ndarray, np.ndarray]] = deque(
            maxlen=settings.window)
        self._origin = 0

    def restart(self) -> None:
        """Forget the window (a time jump): the next instant starts it afresh."""
        self._rows.clear()

    def step(self, stamp_ns: int, inputs: Inputs, effort: np.ndarray,
             normal_load: np.ndarray, usable: np.ndarray) -> Optional[ObservedForces]:
        """
        Add one instant; return its forces (one row, NaN where not observed) or None.

        :param inputs: the estimator's aligned inputs of this one instant (1 row);
        :param effort: (4,) the wheel joints' effort, NaN absent; :param normal_load:
        (1, 4) or (4,) the estimated loads, N; :param usable: (4,) the wheel's joints
        were in the message.
        """
        if self._rows and stamp_ns <= self._rows[-1][0]:
            self.restart()
        if not self._rows:
            self._origin = stamp_ns
        time = (stamp_ns - self._origin) / NS_PER_S
        motion = motion_of(self.config, np.array([time]), inputs,
                           np.asarray(effort, float).reshape(1, -1),
                           np.asarray(normal_load, float).reshape(1, -1),
                           np.asarray(usable, bool).reshape(1, -1))
        wheels = wheel_values(self.settings, motion)[0] if self._wheels else None
        self._rows.append((stamp_ns, time, body_values(motion)[0], wheels))
        if len(self._rows) < self.settings.window:
            return None
        times = np.array([[row[1] for row in self._rows]])
        body = window_line(times, np.array([row[2] for row in self._rows]).T[None])
        wheel = window_line(times, np.array([row[3] for row in self._rows]).T[None]) \
            if self._wheels else None
        return forces_of(self.settings, body, wheel)
