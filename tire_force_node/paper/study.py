"""
The reference paper's comparison of Dugoff and modified Dugoff against the Magic Formula.

Two sweeps per normal load (4000, 6000, 8000 N), with the constants of its Tables I/II:

* ``braking``: braking slip S = -kappa from 0 to 1 at alpha = 0.035 rad (Fig. 1 and 3);
* ``cornering``: slip angle 0 to 20 deg at S = 0 (Fig. 2 and 4).

Every model is evaluated on the same inputs (the Magic Formula with its combined-slip
method at alpha = 0.035 rad), as the node would evaluate them. Forces are reported as the
paper plots them: magnitudes, braking positive.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Dict, List, Sequence

import numpy as np

from tire_force_node.models import make_model, TireModel

LOADS = (4000.0, 6000.0, 8000.0)
SPEED = 15.0
BRAKING_SLIP_ANGLE = 0.035
MAX_SLIP_ANGLE_DEG = 20.0
REFERENCE = 'magic_formula'
COMPARED = ('dugoff', 'modified_dugoff')
#: Linear region: slips below the one where the reference reaches this share of its peak.
LINEAR_SHARE = 0.5


@dataclass(frozen=True)
class Sweep:
    """One sweep of the paper: slip axis, model inputs and the force it plots."""

    name: str
    force: str           # 'fx' or 'fy'
    slip: np.ndarray     # the plotted slip: S (braking, 1) or alpha (deg)
    slip_label: str
    slip_ratio: np.ndarray
    slip_angle: np.ndarray


def sweeps(points: int = 401) -> Dict[str, Sweep]:
    """Return the paper's two sweeps with ``points`` samples each."""
    s = np.linspace(0.0, 1.0, points)
    alpha_deg = np.linspace(0.0, MAX_SLIP_ANGLE_DEG, points)
    return {
        'braking': Sweep('braking', 'fx', s, 'braking slip S = -kappa [-]', -s,
                         np.full_like(s, BRAKING_SLIP_ANGLE)),
        'cornering': Sweep('cornering', 'fy', alpha_deg, 'slip angle alpha [deg]',
                           np.zeros_like(alpha_deg), np.radians(alpha_deg)),
    }


def plotted_force(model: TireModel, sweep: Sweep, load: float) -> np.ndarray:
    """Return the force magnitude the paper plots for ``sweep`` at ``load`` N, in N."""
    fx, fy, _ = model.forces(sweep.slip_ratio, sweep.slip_angle, load, speed=SPEED)
    return np.abs(fx if sweep.force == 'fx' else fy)


def linear_region(reference: np.ndarray) -> np.ndarray:
    """Return the mask of samples before the reference first reaches LINEAR_SHARE of peak."""
    limit = LINEAR_SHARE * reference.max()
    first = int(np.argmax(reference >= limit))
    mask = np.zeros(reference.shape, dtype=bool)
    mask[:first + 1] = True
    return mask


@dataclass(frozen=True)
class Row:
    """One line of the comparison table: a model against the reference in one sweep."""

    model: str
    sweep: str
    load: float
    rmse: float
    max_error: float
    rmse_linear: float
    max_error_linear: float
    peak: float
    reference_peak: float

    @property
    def peak_error_percent(self) -> float:
        """Return the peak force error relative to the reference peak, in percent."""
        return 100.0 * (self.peak - self.reference_peak) / self.reference_peak


def compare(points: int = 401, loads: Sequence[float] = LOADS,
            models: Sequence[str] = COMPARED) -> List[Row]:
    """Return the table rows: each model against the Magic Formula, per sweep and load."""
    reference = make_model(REFERENCE)
    rows = []
    for sweep in sweeps(points).values():
        for load in loads:
            ref = plotted_force(reference, sweep, load)
            linear = linear_region(ref)
            for name in models:
                err = plotted_force(make_model(name), sweep, load) - ref
                rows.append(Row(
                    model=name, sweep=sweep.name, load=load,
                    rmse=_rms(err), max_error=float(np.abs(err).max()),
                    rmse_linear=_rms(err[linear]),
                    max_error_linear=float(np.abs(err[linear]).max()),
                    peak=float((err + ref).max()), reference_peak=float(ref.max())))
    return rows


def _rms(values: np.ndarray) -> float:
    return math.sqrt(float(np.mean(values * values)))


COLUMNS = ('model', 'sweep', 'load_N', 'rmse_N', 'max_error_N', 'rmse_linear_N',
           'max_error_linear_N', 'peak_N', 'mf_peak_N', 'peak_error_percent')


def row_values(row: Row) -> tuple:
    """Return the values of ``row`` in COLUMNS order."""
    return (row.model, row.sweep, row.load, row.rmse, row.max_error, row.rmse_linear,
            row.max_error_linear, row.peak, row.reference_peak, row.peak_error_percent)
