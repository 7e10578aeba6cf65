"""
Evaluate a model for several samples in one vectorized call, failures kept per sample.

The node answers the slip messages that arrive together (the four wheels of one estimator
cycle) with one ``forces`` call: a model's cost is mostly per call, not per sample. A
failure (an exception, a non-finite result) is found per sample, so one bad sample costs
only its own output. Pure numpy, no ROS.
"""

from __future__ import annotations

import math
from typing import List, NamedTuple, Sequence, Tuple, Union

import numpy as np
from tire_force_node.models import TireModel

Forces = Tuple[float, float, float]


class Sample(NamedTuple):
    """Model inputs of one slip message: kappa, alpha (rad), Fz (N), u (m/s), gamma (rad)."""

    slip_ratio: float
    slip_angle: float
    normal_load: float
    speed: float
    camber: float


def _columns(samples: Sequence[Sample]) -> np.ndarray:
    return np.array(samples, dtype=float).reshape(len(samples), len(Sample._fields)).T


def evaluate(model: TireModel, samples: Sequence[Sample]) -> List[Union[Forces, str]]:
    """
    Return per sample (Fx, Fy, Mz) in N and N*m, or the reason it has none.

    A reason is the text of the model's exception or ``non-finite result (...)``.
    """
    count = len(samples)
    try:
        results = model.forces(*_columns(samples))
        rows = list(zip(*(np.broadcast_to(np.asarray(r, dtype=float), (count,)).tolist()
                          for r in results)))
    except Exception as error:  # a failing model must not stop the node
        if count == 1:
            return [f'{type(error).__name__}: {error}']
        # Find the sample(s) that fail; the others keep their result.
        return [evaluate(model, [sample])[0] for sample in samples]
    return [row if all(math.isfinite(v) for v in row) else f'non-finite result {row}'
            for row in rows]


def clamped_inputs(model: TireModel, samples: Sequence[Sample]) -> List[Tuple[str, ...]]:
    """Return per sample the names of the inputs the model clamps (empty: none)."""
    if not any(model.clamp_counts(*_columns(samples)).values()):
        return [()] * len(samples)
    return [tuple(name for name, n in model.clamp_counts(*sample).items() if n)
            for sample in samples]
