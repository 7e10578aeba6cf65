"""
The solver's loss when residual rows of a prior follow the data's.

``scipy.optimize.least_squares`` applies one loss ``rho`` to every row. A prior's rows
must stay quadratic (a Gaussian prior), whatever robust loss damps the data's outliers:
:func:`data_only_loss` applies the chosen loss to the first rows only. Its forms are
scipy's (``z`` the squared residual over ``f_scale**2``; scipy scales the result by
``f_scale**2``, so a row with ``rho(z) = z`` costs ``0.5 * r**2`` as in 'linear').
"""

from __future__ import annotations

from typing import Callable, Union

import numpy as np

Loss = Callable[[np.ndarray], np.ndarray]


def _rho(loss: str, z: np.ndarray) -> np.ndarray:
    """Return (rho, rho', rho'') of scipy's ``loss`` at ``z`` (3, len(z))."""
    if loss == 'soft_l1':
        t = 1.0 + z
        return np.array([2.0 * (np.sqrt(t) - 1.0), t ** -0.5, -0.5 * t ** -1.5])
    if loss == 'huber':
        outer = z > 1.0
        root = np.sqrt(np.where(outer, z, 1.0))
        return np.array([np.where(outer, 2.0 * root - 1.0, z),
                         np.where(outer, 1.0 / root, 1.0),
                         np.where(outer, -0.5 / root ** 3, 0.0)])
    if loss == 'cauchy':
        t = 1.0 + z
        return np.array([np.log1p(z), 1.0 / t, -1.0 / t ** 2])
    if loss == 'arctan':
        t = 1.0 + z * z
        return np.array([np.arctan(z), 1.0 / t, -2.0 * z / t ** 2])
    raise ValueError(f'unknown robust loss {loss!r}')


def data_only_loss(loss: str, count: int) -> Union[str, Loss]:
    """Return ``loss`` for the first ``count`` rows and the linear one for the rest."""
    if loss == 'linear':
        return loss

    def combined(z: np.ndarray) -> np.ndarray:
        out = np.empty((3, z.size))
        out[:, :count] = _rho(loss, z[:count])
        out[:, count:] = np.array([z[count:], np.ones(z.size - count),
                                   np.zeros(z.size - count)])
        return out
    return combined
