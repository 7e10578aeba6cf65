"""
The residuals' effective noise level when they are correlated in time.

Least squares weighs every residual as an independent sample. An observed-force fit's
residuals are a time series per observed quantity (each axle's lateral force, each wheel's
Fx), sampled at 20-100 Hz, and neighbouring samples share most of their error (the
observation's low-pass filters, the model's misfit over a manoeuvre): N samples then carry
the information of far fewer. For a series whose lag-1 autocorrelation is rho (an AR(1)
model of its error) the variance of an average over it is that of N_eff = N (1 - rho) /
(1 + rho) independent samples, i.e. each sample counts as if its noise variance were
``s_k**2 * tau_k``, ``tau_k = (1 + rho_k) / (1 - rho_k)``.

:func:`effective_noise` returns the one noise level that gives the whole residual vector
the information its series carry together: ``s_eff**2 = N / sum_k(n_k / (s_k**2 tau_k))``
(the series' information, n_k / (s_k**2 tau_k), added, as the Fisher information of
independent series adds). Uncorrelated residuals of one level give the plain RMS.
A negative rho is taken as 0 (no gain from anti-correlation is claimed).
"""

from __future__ import annotations

import math
from typing import List

import numpy as np
from tire_force_node.fitting.data import FitData
from tire_force_node.fitting.observed import ObservedFitData
from tire_force_node.fitting.problem import residual_vector
from tire_force_node.models import TireModel

#: Largest lag-1 autocorrelation used: keeps tau finite for a constant series.
MAX_RHO = 0.999


def series_of(data: FitData) -> List[np.ndarray]:
    """
    Return, per residual series, the indices of its rows in the residual vector (in time).

    The vector is every measured Fx then every measured Fy (as the fit's). Observed data:
    one series per wheel's Fx, the front and the rear axle force; other data: the Fx
    and the Fy values, one series each.
    """
    fx_mask, fy_mask = np.isfinite(data.fx), np.isfinite(data.fy)
    index = np.arange(data.fx.size)
    if isinstance(data, ObservedFitData):
        fx_label = index % data.wheel_load.shape[1]
        fy_label = -1 - (index >= len(data.front)).astype(int)
    else:
        fx_label, fy_label = np.zeros(index.size, int), np.full(index.size, -1)
    labels = np.concatenate([fx_label[fx_mask], fy_label[fy_mask]])
    return [np.flatnonzero(labels == label) for label in np.unique(labels)]


def lag_one(values: np.ndarray) -> float:
    """Return the lag-1 autocorrelation of ``values`` about their mean (0 below 3 values)."""
    centred = values - values.mean()
    power = float(np.dot(centred, centred))
    if values.size < 3 or power <= 0.0:
        return 0.0
    return float(np.dot(centred[1:], centred[:-1])) / power


def effective_noise(model: TireModel, data: FitData, weighting: str = 'none') -> float:
    """Return ``s_eff`` (see module) of ``model``'s residuals on ``data``, in their units."""
    residual = residual_vector(model, data, weighting)
    information = 0.0
    for rows in series_of(data):
        values = residual[rows]
        variance = float(np.mean(values * values))
        if variance <= 0.0:
            continue
        rho = min(max(lag_one(values), 0.0), MAX_RHO)
        information += values.size * (1.0 - rho) / ((1.0 + rho) * variance)
    if information <= 0.0:
        return 0.0
    return math.sqrt(residual.size / information)
