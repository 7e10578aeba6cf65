"""
Error metrics of a model's forces against a reference, and the linear-region share.

For each force component (Fx, Fy in N, Mz in N*m) over a set of samples:

* RMSE and the largest absolute error;
* the error at the peak: model minus reference at the sample where the reference's
  magnitude is largest (with that reference value);
* the share of samples in the model's linear region: where the model's |Fx| and |Fy| are
  both at most half (``paper.LINEAR_SHARE``) of its own pure-slip peaks at that sample's
  load, speed and camber, the same 50 % rule as the paper's table.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
import math
from typing import Dict, Tuple

import numpy as np
from tire_force_node import paper
from tire_force_node.models import ForceResult, MAX_SLIP_ANGLE, TireModel

COMPONENTS = ('fx', 'fy', 'mz')
#: Slip grid of the pure-slip peak search: slip ratio -1..1, slip angle -PEAK_ANGLE..PEAK_ANGLE.
PEAK_POINTS = 81
PEAK_ANGLE = 0.6
#: Samples per block of the peak search (bounds its memory to ~ block * points floats).
PEAK_BLOCK = 16384


@dataclass(frozen=True)
class ErrorStats:
    """Errors of one component over ``count`` samples (N, or N*m for Mz)."""

    count: int
    rmse: float
    max_error: float
    error_at_peak: float
    reference_peak: float

    def as_dict(self) -> Dict[str, float]:
        """Return the fields by name."""
        return asdict(self)


def error_stats(model: np.ndarray, reference: np.ndarray) -> ErrorStats:
    """Return the errors of ``model`` against ``reference`` (same-shape arrays)."""
    if model.size == 0:
        return ErrorStats(0, math.nan, math.nan, math.nan, math.nan)
    error = model - reference
    peak = int(np.argmax(np.abs(reference)))
    return ErrorStats(int(model.size), math.sqrt(float(np.mean(error * error))),
                      float(np.max(np.abs(error))), float(error[peak]),
                      float(reference[peak]))


def pure_slip_peaks(model: TireModel, normal_load: np.ndarray, speed: np.ndarray,
                    camber: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return the model's pure-slip peaks (max |Fx| over kappa, max |Fy| over alpha) per sample.

    Searched on a grid of ``PEAK_POINTS`` slips (kappa -1..1 at alpha 0; alpha
    -PEAK_ANGLE..PEAK_ANGLE rad at kappa 0) at each sample's load, speed and camber.
    """
    kappa = np.linspace(-1.0, 1.0, PEAK_POINTS)
    alpha = np.linspace(-min(PEAK_ANGLE, MAX_SLIP_ANGLE), min(PEAK_ANGLE, MAX_SLIP_ANGLE),
                        PEAK_POINTS)
    peak_fx = np.empty(normal_load.size)
    peak_fy = np.empty(normal_load.size)
    for start in range(0, normal_load.size, PEAK_BLOCK):
        part = slice(start, start + PEAK_BLOCK)
        fz, u, gamma = (v[part, None] for v in (normal_load, speed, camber))
        fx = model.forces(kappa[None, :], 0.0, fz, u, gamma).fx
        fy = model.forces(0.0, alpha[None, :], fz, u, gamma).fy
        peak_fx[part] = np.max(np.abs(fx), axis=1)
        peak_fy[part] = np.max(np.abs(fy), axis=1)
    return peak_fx, peak_fy


def linear_region(model: TireModel, forces: ForceResult, normal_load: np.ndarray,
                  speed: np.ndarray, camber: np.ndarray) -> np.ndarray:
    """Return the mask of samples in the model's linear region (see module)."""
    peak_fx, peak_fy = pure_slip_peaks(model, normal_load, speed, camber)
    share = paper.LINEAR_SHARE
    return (np.abs(forces.fx) <= share * peak_fx) & (np.abs(forces.fy) <= share * peak_fy)


def component(forces: ForceResult, name: str) -> np.ndarray:
    """Return the component ``name`` (``fx``, ``fy``, ``mz``) of ``forces``."""
    return getattr(forces, name)
