"""
The fit: free parameters, bounds, and a bounded nonlinear least-squares solve.

Residuals are model minus measured force for every measured Fx and Fy, divided by a
weight: 1 N (``weighting='none'``, residuals in N) or the sample's Fz (``'load'``,
residuals as force coefficients F/Fz, so every load counts alike). The solver is
``scipy.optimize.least_squares`` (trust-region reflective, 2-point finite-difference
Jacobian, parameters scaled by the Jacobian's columns) minimizing
``0.5 * sum(rho((r / f_scale)**2)) * f_scale**2`` with the loss ``rho`` (``'linear'``:
ordinary least squares, which minimizes the RMSE; robust losses damp outliers).

The uncertainty of each fitted value is the standard error of the Gauss-Newton
approximation: ``cov = s^2 (J^T J)^-1`` with ``s^2 = 2 cost / (m - n)`` over the
parameters not on a bound (m residuals, n of them). Against a noise-free reference it
measures the misfit, not noise. Directions the data cannot tell apart (singular J^T J)
give an infinite uncertainty.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from scipy.optimize import least_squares
from tire_force_node.fitting.data import FitData
from tire_force_node.fitting.losses import data_only_loss
from tire_force_node.models import Parameter, TireModel

LOSSES = ('linear', 'soft_l1', 'huber', 'cauchy', 'arctan')
WEIGHTINGS = ('none', 'load')
#: An open (infinite) end of a parameter's declared range is bounded, by default, at the
#: start value -/+ DEFAULT_SPAN * |start| (left open when the start is 0): a trust region
#: that stops weakly determined parameters from running away. Widen it with bounds.
DEFAULT_SPAN = 10.0
#: Relative change of one parameter used to tell whether it moves the forces at all.
PROBE_STEP = 1.0e-3
#: Share of a parameter in a direction the data do not determine (a null vector of the
#: scaled Jacobian) above which its uncertainty is reported as infinite.
UNDETERMINED_SHARE = 1.0e-3
#: The relative 1 sigma of the prior that holds weakly determined parameters near their
#: start values (the default of :func:`tire_force_node.fitting.prior.fit_regularised`,
#: the observed-force fit's rule): a parameter the data tell less well is held by it.
WEAK_RELATIVE_SIGMA = 0.25
#: A fitted value within this share of its bound interval from a bound is on the bound.
BOUND_TOLERANCE = 1.0e-6


#: (lower, upper) bounds of one parameter; None keeps that side's default.
Bounds = Tuple[Optional[float], Optional[float]]
#: Extra residual rows of the free values (a prior): values -> rows.
PriorRows = Callable[[np.ndarray], np.ndarray]


class FitError(ValueError):
    """A fit that cannot be set up or did not succeed; the text says which and why."""


@dataclass(frozen=True)
class FitSettings:
    """How residuals are weighted and which loss the solver minimizes."""

    loss: str = 'linear'
    #: Soft margin between inliers and outliers of a robust loss, in residual units.
    f_scale: float = 1.0
    weighting: str = 'none'
    #: Largest number of model evaluations; None: scipy's default (100 per free parameter).
    max_evaluations: Optional[int] = None

    def __post_init__(self) -> None:
        """Check the choices; raise ``FitError``."""
        if self.loss not in LOSSES:
            raise FitError(f'unknown loss {self.loss!r}; valid: {", ".join(LOSSES)}')
        if self.weighting not in WEIGHTINGS:
            raise FitError(f'unknown weighting {self.weighting!r}; valid: '
                           f'{", ".join(WEIGHTINGS)}')
        if not (math.isfinite(self.f_scale) and self.f_scale > 0.0):
            raise FitError(f'f_scale must be finite and > 0, got {self.f_scale!r}')
        if self.max_evaluations is not None and self.max_evaluations < 1:
            raise FitError(f'max_evaluations must be >= 1, got {self.max_evaluations}')

    def describe(self) -> str:
        """Return the loss and weighting in words, for the report."""
        unit = 'N' if self.weighting == 'none' else 'F/Fz'
        weight = ('residual = model - measured force, in N' if self.weighting == 'none'
                  else 'residual = (model - measured force) / Fz')
        loss = ('linear (ordinary least squares: sum of squared residuals)'
                if self.loss == 'linear'
                else f'{self.loss} (robust), f_scale = {self.f_scale:g} {unit}')
        return f'{weight}, every measured Fx and Fy; loss {loss}'


def numeric_parameters(model: TireModel) -> List[Parameter]:
    """Return the specs of ``model``'s numeric (fittable) parameters."""
    return [spec for spec in model.PARAMETERS if spec.kind != 'string']


def influence(model: TireModel, data: FitData, name: str) -> float:
    """
    Return the largest change of a measured force (N) when ``name`` moves by a step.

    Raises ``FitError`` with the model's reasons when it accepts neither step.
    """
    start = float(model.parameters[name])
    step = PROBE_STEP * max(abs(start), 1.0)
    reasons: List[str] = []
    for side, probe in (('up', start + step), ('down', start - step)):
        try:
            moved = model.with_parameters(**{name: probe})
        except ValueError as error:  # outside the declared or the model's own range
            reasons.append(f'{side}: {error}')
            continue
        return _largest_change(data, model, moved)
    raise FitError(f'cannot move {name} from {start:g} by {step:g}; ' + '; '.join(reasons))


def _at_sentinel(model: TireModel, spec: Parameter) -> bool:
    """Return whether the parameter ``spec`` of ``model`` holds its sentinel value."""
    return spec.sentinel is not None and float(model.parameters[spec.name]) == spec.sentinel


def _sentinel_text(spec: Parameter) -> str:
    return (f'{spec.name} = {spec.sentinel:g} is a sentinel, not a value '
            f'({spec.description}); give it a start value with --set {spec.name}=VALUE '
            'to fit it')


def _largest_change(data: FitData, model: TireModel, moved: TireModel) -> float:
    change = 0.0
    for base, other, measured in zip(data.predict(model), data.predict(moved),
                                     (data.fx, data.fy)):
        mask = np.isfinite(measured)
        if mask.any():
            change = max(change, float(np.max(np.abs(other[mask] - base[mask]))))
    return change


def choose_free(model: TireModel, data: FitData, free: Optional[Sequence[str]] = None,
                fixed: Sequence[str] = ()) -> Tuple[Tuple[str, ...], Tuple[str, ...]]:
    """
    Return (free parameter names, notes) for fitting ``model`` to ``data``.

    ``free=None`` takes every numeric parameter that moves a measured force, less
    ``fixed``, those at their sentinel and those not fitted by default (``.tir`` scaling
    factors); the ones left out for having no effect, for
    holding their sentinel or for not moving at all are named in the notes. Raises
    ``FitError`` for unknown or string parameters, or a named free one that has no effect,
    holds its sentinel or cannot move.
    """
    specs = {spec.name: spec for spec in model.PARAMETERS}
    numeric = [spec.name for spec in numeric_parameters(model)]
    for name in list(free or ()) + list(fixed):
        if name not in specs:
            raise FitError(f'unknown parameter {name!r} of model {model.NAME!r}; '
                           f'numeric ones: {", ".join(numeric)}')
        if specs[name].kind == 'string':
            raise FitError(f'parameter {name!r} of model {model.NAME!r} is a string; only '
                           'numeric parameters can be fitted (set it with --set)')
    notes = []
    if free is None:
        chosen, idle, named_only = [], [], []
        for name in numeric:
            if name in fixed:
                continue
            if not specs[name].fit_by_default:
                named_only.append(name)
                continue
            if _at_sentinel(model, specs[name]):
                notes.append(f'not fitted, {_sentinel_text(specs[name])}')
                continue
            try:
                (chosen if influence(model, data, name) > 0.0 else idle).append(name)
            except FitError as error:
                notes.append(f'not fitted, {error}')
        if idle:
            notes.append(f'not fitted, no effect on the measured forces: {", ".join(idle)}')
        if named_only:
            notes.append(f'not fitted unless named with --free (scaling factors): '
                         f'{", ".join(named_only)}')
    else:
        chosen = [name for name in dict.fromkeys(free) if name not in fixed]
        for name in chosen:
            if _at_sentinel(model, specs[name]):
                raise FitError(f'free parameter {_sentinel_text(specs[name])}')
        idle = [name for name in chosen if influence(model, data, name) == 0.0]
        if idle:
            raise FitError(f'free parameter(s) {", ".join(idle)} of model {model.NAME!r} '
                           'have no effect on the measured forces of these data')
    if not chosen:
        raise FitError(f'no free parameter left to fit for model {model.NAME!r}')
    return tuple(chosen), tuple(notes)


def default_bounds(spec: Parameter, start: float) -> Tuple[float, float]:
    """Return the default (lower, upper) bounds of a parameter starting at ``start``."""
    span = DEFAULT_SPAN * abs(start)
    lower = spec.minimum if math.isfinite(spec.minimum) or span == 0.0 else start - span
    upper = spec.maximum if math.isfinite(spec.maximum) or span == 0.0 else start + span
    return lower, upper


def resolve_bounds(model: TireModel, free: Sequence[str], given: Mapping[str, Bounds]
                   ) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return the (lower, upper) bound arrays of the ``free`` parameters.

    ``given`` overrides the defaults per name; a ``None`` side keeps the default. Raises
    ``FitError`` when a bound is for a parameter that is not free, is not an interval,
    leaves the parameter's declared range, or excludes the start value.
    """
    specs = {spec.name: spec for spec in model.PARAMETERS}
    stray = sorted(set(given) - set(free))
    if stray:
        raise FitError(f'bounds given for parameter(s) that are not free: '
                       f'{", ".join(stray)} (free: {", ".join(free)})')
    lower, upper = [], []
    for name in free:
        spec, start = specs[name], float(model.parameters[name])
        low, high = (given_side if given_side is not None else default_side
                     for given_side, default_side in
                     zip(given.get(name, (None, None)), default_bounds(spec, start)))
        if math.isnan(low) or math.isnan(high) or not low < high:
            raise FitError(f'bounds of {name} must be lower < upper, got [{low:g}, {high:g}]')
        if low < spec.minimum or high > spec.maximum:
            raise FitError(f'bounds [{low:g}, {high:g}] of {name} leave its allowed range '
                           f'{spec.range_text()}')
        if not low <= start <= high:
            raise FitError(f'bounds [{low:g}, {high:g}] of {name} exclude its start value '
                           f'{start:g}')
        lower.append(low)
        upper.append(high)
    return np.array(lower), np.array(upper)


@dataclass(frozen=True)
class FitResult:
    """A finished fit: start and fitted models, values, uncertainties and solver facts."""

    start: TireModel
    fitted: TireModel
    free: Tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    values: np.ndarray
    #: One standard error per free parameter; NaN on a bound, inf if not identifiable.
    sigma: np.ndarray
    #: '' or 'lower' / 'upper' per free parameter.
    at_bound: Tuple[str, ...]
    correlation: np.ndarray
    residual_count: int
    rms_start: float   # RMS of the weighted residuals at the start
    rms: float         # and after the fit
    evaluations: int
    message: str
    settings: FitSettings
    notes: Tuple[str, ...] = field(default=())
    #: (name, why) of the parameters found weakly determined (drawn toward their start).
    weak: Tuple[Tuple[str, str], ...] = field(default=())
    #: Relative 1 sigma of the prior toward the start values (None: fitted without one).
    prior: Optional[float] = None

    def strong_correlations(self, limit: float = 0.95) -> List[Tuple[str, str, float]]:
        """Return (name, name, correlation) of pairs with |correlation| above ``limit``."""
        pairs = []
        for i, first in enumerate(self.free):
            for j in range(i + 1, len(self.free)):
                value = self.correlation[i, j]
                if np.isfinite(value) and abs(value) > limit:
                    pairs.append((first, self.free[j], float(value)))
        return pairs


class _Residuals:
    """The weighted residual vector of ``data`` as a function of the free values."""

    def __init__(self, model: TireModel, data: FitData, free: Sequence[str],
                 weighting: str) -> None:
        self.model = model
        self.data = data
        self.free = tuple(free)
        self.masks = (np.isfinite(data.fx), np.isfinite(data.fy))
        self.measured = (data.fx[self.masks[0]], data.fy[self.masks[1]])
        loads = data.normal_load if weighting == 'load' else np.ones(len(data))
        self.weights = np.concatenate([loads[mask] for mask in self.masks])

    def model_at(self, values: np.ndarray) -> TireModel:
        """Return the start model with the free parameters set to ``values``."""
        try:
            return self.model.with_parameters(**dict(zip(self.free, map(float, values))))
        except ValueError as exc:
            raise FitError(f'the solver left the valid parameter set: {exc}') from None

    def __call__(self, values: np.ndarray) -> np.ndarray:
        """Return (model - measured) / weight for every measured force."""
        model = self.model_at(values)
        predicted = self.data.predict(model)
        residual = np.concatenate([force[mask] - measured for force, mask, measured in
                                   zip(predicted, self.masks, self.measured)]) / self.weights
        if not np.isfinite(residual).all():
            raise FitError(f'the model gave non-finite forces at {model!r}')
        return residual


def residual_vector(model: TireModel, data: FitData, weighting: str = 'none') -> np.ndarray:
    """Return ``model``'s weighted residuals on ``data``, every measured Fx then Fy."""
    return _Residuals(model, data, (), weighting)(np.empty(0))


def residual_rms(model: TireModel, data: FitData, weighting: str = 'none') -> float:
    """Return the RMS of ``model``'s weighted residuals on ``data`` (N, or F/Fz)."""
    return _rms(residual_vector(model, data, weighting))


def fit(model: TireModel, data: FitData, free: Sequence[str],
        bounds: Tuple[np.ndarray, np.ndarray], settings: FitSettings = FitSettings(),
        notes: Sequence[str] = (), prior: Optional[PriorRows] = None) -> FitResult:
    """
    Fit the ``free`` parameters of ``model`` (its values are the start) to ``data``.

    ``prior``: extra residual rows of the free values (a prior toward some centre,
    :mod:`tire_force_node.fitting.prior`), minimized with the data's, always quadratic
    (a robust loss damps only the data rows); the uncertainty then includes them, the
    RMS values are the data rows' alone. Raises ``FitError`` with too few measured forces
    for the free parameters, or when the solver does not converge.
    """
    free = tuple(free)
    count = data.measured_count()
    if count <= len(free):
        raise FitError(f'too few samples: {count} measured force value(s) (Fx and Fy) for '
                       f'{len(free)} free parameter(s); more than {len(free)} are needed')
    residuals = _Residuals(model, data, free, settings.weighting)
    start = np.array([float(model.parameters[name]) for name in free])
    lower, upper = bounds
    rms_start = _rms(residuals(start))
    function, loss = residuals, settings.loss
    if prior is not None:
        function = lambda values: np.concatenate([residuals(values), prior(values)])  # noqa: E731
        loss = data_only_loss(settings.loss, count)
    solution = least_squares(function, start, bounds=_solver_bounds(model, free, bounds),
                             method='trf',
                             jac='2-point', x_scale='jac', loss=loss,
                             f_scale=settings.f_scale, max_nfev=settings.max_evaluations)
    if solution.status <= 0:
        raise FitError(f'the fit did not converge after {solution.nfev} evaluations '
                       f'({solution.message}); fix some parameters, narrow the bounds or '
                       'allow more evaluations')
    fitted = residuals.model_at(solution.x)
    at_bound = tuple(_bound_side(value, low, high, int(active)) for value, low, high, active
                     in zip(solution.x, lower, upper, solution.active_mask))
    prior_squares = float(np.sum(solution.fun[count:] ** 2))
    sigma, correlation = _uncertainty(solution.jac, 2.0 * solution.cost - prior_squares,
                                      at_bound, count)
    return FitResult(
        start=model, fitted=fitted, free=free, lower=lower, upper=upper,
        values=np.array([float(fitted.parameters[name]) for name in free]), sigma=sigma,
        at_bound=at_bound, correlation=correlation, residual_count=count,
        rms_start=rms_start, rms=_rms(solution.fun[:count]), evaluations=int(solution.nfev),
        message=str(solution.message), settings=settings, notes=tuple(notes))


def _solver_bounds(model: TireModel, free: Sequence[str],
                   bounds: Tuple[np.ndarray, np.ndarray]) -> Tuple[np.ndarray, np.ndarray]:
    """Return the bounds with open ends of the declared ranges and sentinels moved inside."""
    specs = {spec.name: spec for spec in model.PARAMETERS}
    lower, upper = (np.array(side, dtype=float) for side in bounds)
    for i, name in enumerate(free):
        spec = specs[name]
        if (lower[i] == spec.minimum and not spec.minimum_inclusive
                or lower[i] == spec.sentinel):
            lower[i] = np.nextafter(lower[i], math.inf)
        if (upper[i] == spec.maximum and not spec.maximum_inclusive
                or upper[i] == spec.sentinel):
            upper[i] = np.nextafter(upper[i], -math.inf)
    return lower, upper


def _bound_side(value: float, low: float, high: float, active: int) -> str:
    """Return 'lower', 'upper' or '' for a fitted value (solver flag or within 1e-6)."""
    width = high - low if math.isfinite(high - low) else max(abs(value), 1.0)
    if active < 0 or value - low <= BOUND_TOLERANCE * width:
        return 'lower'
    if active > 0 or high - value <= BOUND_TOLERANCE * width:
        return 'upper'
    return ''


def _uncertainty(jac: np.ndarray, sum_squares: float, at_bound: Sequence[str],
                 count: Optional[int] = None) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return (standard errors, correlation matrix) from the Jacobian at the solution.

    ``count``: the data rows (the first ones) of ``jac``, whose ``sum_squares`` give the
    residual variance; rows after them are a prior's (None: every row is data).
    """
    jac = np.asarray(jac, dtype=float)
    size = jac.shape[1]
    sigma = np.full(size, math.nan)
    correlation = np.full((size, size), math.nan)
    inner = [i for i, bound in enumerate(at_bound) if not bound]
    dof = (jac.shape[0] if count is None else count) - len(inner)
    if not inner or dof <= 0:
        return sigma, correlation
    # Columns scaled to unit length first: the parameters' units differ by 1e5 and more.
    columns = jac[:, inner]
    norms = np.linalg.norm(columns, axis=0)
    scale = np.where(norms > 0.0, norms, 1.0)
    _, singular, vt = np.linalg.svd(columns / scale, full_matrices=False)
    kept = singular > np.finfo(float).eps * max(columns.shape) * singular[0]
    cov = (vt[kept].T / singular[kept] ** 2) @ vt[kept] * (sum_squares / dof)
    cov /= np.outer(scale, scale)
    std = np.sqrt(np.maximum(np.diag(cov), 0.0))
    # A parameter with a share in a direction the data do not determine is not determined.
    undetermined = norms == 0.0
    if not kept.all():
        undetermined |= np.abs(vt[~kept]).max(axis=0) > UNDETERMINED_SHARE
    std = np.where(undetermined, math.inf, std)
    for a, i in enumerate(inner):
        sigma[i] = std[a]
        for b, j in enumerate(inner):
            if np.isfinite(std[a]) and np.isfinite(std[b]) and std[a] > 0 and std[b] > 0:
                correlation[i, j] = cov[a, b] / (std[a] * std[b])
    return sigma, correlation


def _rms(values: np.ndarray) -> float:
    return math.sqrt(float(np.mean(values * values)))


def parse_bounds(items: Sequence[str]) -> Dict[str, Bounds]:
    """
    Return {name: (lower, upper)} from ``NAME=LOWER:UPPER`` items.

    An empty side (``mu0=:1.2``) keeps the default bound of that side (``None``). Raises
    ``FitError`` for a malformed item.
    """
    bounds: Dict[str, Bounds] = {}
    for item in items:
        name, sep, interval = item.partition('=')
        low_text, colon, high_text = interval.partition(':')
        if not (sep and colon and name.strip()):
            raise FitError(f'bounds {item!r}: expected NAME=LOWER:UPPER, e.g. mu0=0.5:1.2')
        try:
            low = float(low_text) if low_text.strip() else None
            high = float(high_text) if high_text.strip() else None
        except ValueError:
            raise FitError(f'bounds {item!r}: LOWER and UPPER must be numbers') from None
        bounds[name.strip()] = (low, high)
    return bounds
