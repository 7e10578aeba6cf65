"""
Weakly determined parameters drawn toward their start values by a prior, not fitted to noise.

An observed-force fit sees axle sums, and a model may have parameters the data tell
apart only in combination: the modified Dugoff's forces stay the same when its
stiffnesses and mu0 are scaled by s and g_x, g_y by 1/s (exactly while its friction
does not fall with sliding speed), so each of those parameters alone is undetermined
while the curve they make together is well determined. Holding such a parameter at its
start value does not remove the undetermined direction but a determined one: the fit
then runs along the undetermined direction to make up the shape (on the demo's drive the
modified Dugoff went to mu0 = 0.12 and a bound, and scored 1.7x a fit to the true forces
on unseen data).

:func:`fit_regularised` instead adds a Gaussian prior toward the start: one residual row
per free parameter, ``s * (p - p0) / (R * |p0|)`` with ``R`` the prior's relative 1 sigma
and ``s`` the data residuals' effective noise level at the solution of the fit without
the prior (the data's noise and the model's irreducible misfit): their RMS where they
are independent, more where they are correlated in time
(:mod:`tire_force_node.fitting.autocorrelation`: a 100 Hz series of N residuals with
lag-1 autocorrelation rho carries the information of N (1 - rho) / (1 + rho) independent
ones), so a prior of the same R weighs as much against a long correlated log as against
the few independent samples it is worth; the parameters' 1 sigma is measured in ``s``
too. A direction the data determine to much better than ``R * |p0|`` moves as in an
ordinary fit; one they do not stays near the start. A parameter whose 1 sigma with the
prior exceeds ``R * |p0| / sqrt(2)`` (the data add less to it than the prior) is weakly
determined: named with its uncertainty in ``FitResult.weak`` and the notes. A parameter
that starts at 0 (an offset, a shift) has no scale to be relative to: it has no prior and
is weak when its 1 sigma exceeds ``R`` times its fitted magnitude or the data do not
determine it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math
from typing import List, Sequence, Tuple

import numpy as np
from tire_force_node.fitting.autocorrelation import effective_noise
from tire_force_node.fitting.data import FitData
from tire_force_node.fitting.problem import (fit, FitError, FitResult, FitSettings,
                                             residual_rms, WEAK_RELATIVE_SIGMA)
from tire_force_node.models import TireModel


@dataclass(frozen=True)
class Prior:
    """A Gaussian prior of relative 1 sigma ``relative`` around ``centre`` (see module)."""

    centre: np.ndarray
    relative: float
    #: The residuals' noise level the prior rows are measured in (their units).
    noise: float

    def sigma(self) -> np.ndarray:
        """Return the prior's 1 sigma of each parameter, in its unit (inf: no prior)."""
        return np.where(self.centre != 0.0, self.relative * np.abs(self.centre), math.inf)

    def __call__(self, values: np.ndarray) -> np.ndarray:
        """Return the prior's residual rows at ``values``."""
        return self.noise * (np.asarray(values, float) - self.centre) / self.sigma()


def fit_regularised(model: TireModel, data: FitData, free: Sequence[str],
                    bounds: Tuple[np.ndarray, np.ndarray],
                    settings: FitSettings = FitSettings(), notes: Sequence[str] = (),
                    limit: float = WEAK_RELATIVE_SIGMA) -> FitResult:
    """
    Fit ``free`` with a prior of relative 1 sigma ``limit`` toward ``model``'s values.

    The result's ``weak`` names the parameters the prior holds (see module) and the notes
    say so. Raises ``FitError`` when no parameter is determined by the data, or as
    :func:`tire_force_node.fitting.problem.fit`.
    """
    if not (math.isfinite(limit) and limit > 0.0):
        raise FitError(f'the relative sigma of the prior must be finite and > 0, got {limit!r}')
    free = tuple(free)
    centre = np.array([float(model.parameters[name]) for name in free])
    rms_start = residual_rms(model, data, settings.weighting)
    tiny = np.finfo(float).tiny
    # The noise is the data's: measured at the fit without the prior (the model's best
    # match, noise and irreducible misfit), not at the start, whose misfit to the data
    # would count as correlated noise and hold the fit at the start.
    unregularised = fit(model, data, free, bounds, settings, notes)
    noise = max(effective_noise(unregularised.fitted, data, settings.weighting), tiny)
    prior = Prior(centre, limit, noise)
    result = fit(model, data, free, bounds, settings, notes, prior)
    evaluations = unregularised.evaluations + result.evaluations
    # The fit's sigma counts every residual as independent (its RMS); the data carry the
    # information of the effective noise level, which the prior rows were measured in.
    result = replace(result, sigma=result.sigma * (prior.noise / max(result.rms, tiny)))
    weak = held_by_prior(result, prior, limit)
    if len(weak) == len(free):
        raise FitError('no free parameter is determined by these data (' + '; '.join(
            f'{name}: {why}' for name, why in weak) + '); drive with more excitation or '
            'free fewer parameters')
    texts = tuple(f'weakly determined, {_held(centre[free.index(name)])} (fitted '
                  f'{result.values[free.index(name)]:.4g}): {name}: {why}' for name, why in weak)
    return replace(result, start=model, rms_start=rms_start, weak=tuple(weak), prior=limit,
                   evaluations=evaluations,
                   notes=tuple(notes) + (f'prior toward the start values, 1 sigma {limit:g} '
                                         '|start| (none where the start is 0), measured in '
                                         f'the effective noise {prior.noise:.4g} (RMS '
                                         f'{result.rms:.4g}, correlated in time)',) + texts)


def _held(start: float) -> str:
    """Return how a weak parameter starting at ``start`` was treated, in words."""
    if start == 0.0:
        return 'fitted without a prior (its start is 0)'
    return f'drawn toward its start value {start:g} by the prior'


def held_by_prior(result: FitResult, prior: Prior, limit: float) -> List[Tuple[str, str]]:
    """Return (name, why) of the free parameters whose 1 sigma is mostly the prior's."""
    weak = []
    for name, value, sigma, prior_sigma in zip(result.free, result.values, result.sigma,
                                               prior.sigma()):
        if math.isinf(sigma):
            weak.append((name, 'a direction the data do not determine' + (
                ' (no prior: its start is 0)' if math.isinf(prior_sigma) else '')))
        elif math.isnan(sigma):   # on a bound: the report says so
            continue
        elif math.isfinite(prior_sigma) and sigma > prior_sigma / math.sqrt(2.0):
            weak.append((name, f'1 sigma {sigma:.2g} with the prior of {prior_sigma:.2g}: '
                               'the data add less than the prior'))
        elif math.isinf(prior_sigma) and sigma > limit * abs(value):
            weak.append((name, f'1 sigma {sigma:.2g} > {limit:g} |value| (no prior: its '
                               'start is 0)'))
    return weak
