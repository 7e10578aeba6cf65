"""
Evaluate a model for several samples in one vectorized call, failures kept per sample.

The node answers the slip messages that arrive together (the four wheels of one estimator
cycle) with one ``forces`` call: a model's cost is mostly per call, not per sample. A
failure (an exception, a non-finite result) is found per sample, so one bad sample costs
only its own output. Pure numpy, no ROS.
"""

from __future__ import annotations

from typing import List, NamedTuple, Optional, Sequence, Tuple, Union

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


def columns(samples: Sequence[Sample]) -> np.ndarray:
    """Return the samples as model input columns: shape (5, len(samples)), float."""
    return np.array(samples, dtype=float).reshape(len(samples), len(Sample._fields)).T


def evaluate(model: TireModel, samples: Sequence[Sample],
             inputs: Optional[np.ndarray] = None) -> List[Union[Forces, str]]:
    """
    Return per sample (Fx, Fy, Mz) in N and N*m, or the reason it has none.

    ``inputs`` are the samples' :func:`columns` when the caller has them already. A reason
    is the text of the model's exception or ``non-finite result (...)``.
    """
    count = len(samples)
    try:
        fx, fy, mz = model.forces(*(columns(samples) if inputs is None else inputs))
        # One array for all results: a scalar result is broadcast, a wrong shape raises.
        results = np.empty((3, count))
        results[0], results[1], results[2] = fx, fy, mz
    except Exception as error:  # a failing model must not stop the node
        if count == 1:
            return [f'{type(error).__name__}: {error}']
        # Find the sample(s) that fail; the others keep their result.
        return [evaluate(model, [sample])[0] for sample in samples]
    finite = np.isfinite(results).all(axis=0).tolist()
    return [row if ok else f'non-finite result {row}'
            for row, ok in zip(zip(*results.tolist()), finite)]


def clamped_inputs(model: TireModel, samples: Sequence[Sample],
                   inputs: Optional[np.ndarray] = None) -> List[Tuple[str, ...]]:
    """Return per sample the names of the inputs the model clamps (empty: none)."""
    if not any(model.clamp_counts(*(columns(samples) if inputs is None else inputs))
               .values()):
        return [()] * len(samples)
    return [tuple(name for name, n in model.clamp_counts(*sample).items() if n)
            for sample in samples]


def evaluate_each(models: Sequence[TireModel], samples: Sequence[Sample],
                  inputs: np.ndarray) -> List[Union[Forces, str]]:
    """
    Return :func:`evaluate`'s answer per sample, each sample with its own model.

    ``models[i]`` is sample i's (a wheel's own parameter set); each distinct model object
    is evaluated once, on its samples' columns of ``inputs``.
    """
    if all(model is models[0] for model in models):
        return evaluate(models[0], samples, inputs)
    results: List[Union[Forces, str]] = [''] * len(samples)
    for model, index in _groups(models):
        part = evaluate(model, [samples[i] for i in index], inputs[:, index])
        for i, result in zip(index, part):
            results[i] = result
    return results


def clamped_each(models: Sequence[TireModel], samples: Sequence[Sample],
                 inputs: np.ndarray) -> List[Tuple[str, ...]]:
    """Return :func:`clamped_inputs` per sample, each sample with its own model."""
    if all(model is models[0] for model in models):
        return clamped_inputs(models[0], samples, inputs)
    names: List[Tuple[str, ...]] = [()] * len(samples)
    for model, index in _groups(models):
        part = clamped_inputs(model, [samples[i] for i in index], inputs[:, index])
        for i, clamped in zip(index, part):
            names[i] = clamped
    return names


def _groups(models: Sequence[TireModel]) -> List[Tuple[TireModel, List[int]]]:
    """Return (model, indices of its samples) per distinct model object, in first order."""
    groups: dict = {}
    for i, model in enumerate(models):
        groups.setdefault(id(model), (model, []))[1].append(i)
    return list(groups.values())
