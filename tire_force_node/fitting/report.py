"""
Errors per load band and the fit report: before/after tables and the fitted values.

Errors are model minus measured force in N, unweighted, over the measured samples of a
band: RMSE and the largest absolute error, for Fx and Fy separately.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import List, Optional, Sequence, Tuple

import numpy as np
from tire_force_node.fitting.data import FitData
from tire_force_node.fitting.problem import FitResult
from tire_force_node.models import TireModel

#: Data with at most this many distinct loads get one band per load; others quartiles.
MAX_DISTINCT_BANDS = 8


@dataclass(frozen=True)
class Band:
    """
    A range of normal load in N: lower <= Fz < upper, or Fz == lower when they are equal.

    ``closed`` includes the upper end (the last band).
    """

    lower: float
    upper: float
    label: str
    closed: bool = False

    def mask(self, normal_load: np.ndarray) -> np.ndarray:
        """Return the mask of the samples of ``normal_load`` in this band."""
        if self.lower == self.upper:
            return normal_load == self.lower
        high = normal_load <= self.upper if self.closed else normal_load < self.upper
        return (normal_load >= self.lower) & high


def load_bands(normal_load: np.ndarray, edges: Optional[Sequence[float]] = None
               ) -> List[Band]:
    """
    Return the load bands of the samples, lowest first (N).

    Given ``edges`` (increasing) cut the load axis there. Without them, data with few
    distinct loads (a reference sweep) get one band per load, other data four bands of
    equal sample counts (quartiles). Bands without samples are left out.
    """
    loads = np.asarray(normal_load, dtype=float)
    if edges is None:
        distinct = np.unique(loads)
        if distinct.size <= MAX_DISTINCT_BANDS:
            return [Band(v, v, f'{v:g} N') for v in distinct]
        cuts = np.quantile(loads, [0.0, 0.25, 0.5, 0.75, 1.0])
    else:
        if any(b <= a for a, b in zip(edges, edges[1:])):
            raise ValueError(f'load band edges must increase, got {list(edges)}')
        cuts = np.concatenate(([min(loads.min(), edges[0])], edges,
                               [max(loads.max(), edges[-1])]))
    pairs = [(float(low), float(high)) for low, high in zip(cuts[:-1], cuts[1:]) if high > low]
    bands = [Band(low, high, f'{low:.0f}-{high:.0f} N', closed=i == len(pairs) - 1)
             for i, (low, high) in enumerate(pairs)]
    return [band for band in bands if band.mask(loads).any()]


@dataclass(frozen=True)
class BandErrors:
    """Errors of one model in one load band: counts, RMSE and max |error| in N."""

    count_fx: int
    rmse_fx: float
    max_fx: float
    count_fy: int
    rmse_fy: float
    max_fy: float

    def value(self, metric: str, force: str) -> float:
        """Return ``rmse`` or ``max`` of ``fx`` or ``fy``."""
        return getattr(self, f'{metric}_{force}')


def band_errors(model: TireModel, data: FitData, bands: Sequence[Band]) -> List[BandErrors]:
    """Return the errors of ``model`` against ``data`` per band (NaN where none measured)."""
    fx, fy = data.predict(model)
    rows = []
    for mask in (band.mask(data.normal_load) for band in bands):
        stats = []
        for predicted, measured in ((fx, data.fx), (fy, data.fy)):
            used = mask & np.isfinite(measured)
            err = predicted[used] - measured[used]
            stats += [int(used.sum()),
                      math.sqrt(float(np.mean(err * err))) if err.size else math.nan,
                      float(np.max(np.abs(err))) if err.size else math.nan]
        rows.append(BandErrors(*stats))
    return rows


def worst(errors: Sequence[BandErrors], metric: str, force: str) -> float:
    """Return the largest ``metric`` of ``force`` over the bands (NaN bands skipped)."""
    values = [e.value(metric, force) for e in errors if not math.isnan(e.value(metric, force))]
    return max(values) if values else math.nan


def _cell(value: float, digits: int = 0) -> str:
    return '–' if math.isnan(value) else f'{value:.{digits}f}'


def error_tables(bands: Sequence[Band], columns: Sequence[Tuple[str, List[BandErrors]]]
                 ) -> str:
    """
    Return Markdown tables of the RMSE and max error per band, models side by side.

    ``columns`` is (model label, its errors per band), in display order.
    """
    out = []
    for metric, title in (('rmse', 'RMSE'), ('max', 'max error')):
        header = ['load band'] + [f'F{f[1]} {title}: {label}' for f in ('fx', 'fy')
                                  for label, _ in columns]
        lines = ['| ' + ' | '.join(header) + ' |',
                 '|---|' + '---:|' * (len(header) - 1)]
        for i, band in enumerate(bands):
            cells = [_cell(errors[i].value(metric, f)) for f in ('fx', 'fy')
                     for _, errors in columns]
            lines.append(f'| {band.label} | ' + ' | '.join(cells) + ' |')
        if len(bands) > 1:
            cells = [_cell(worst(errors, metric, f)) for f in ('fx', 'fy')
                     for _, errors in columns]
            lines.append('| **worst band** | ' + ' | '.join(cells) + ' |')
        out.append(f'{title} per load band, N:\n\n' + '\n'.join(lines) + '\n')
    return '\n'.join(out)


def parameter_table(result: FitResult) -> str:
    """Return the Markdown table of the free parameters: start, fitted, 1 sigma, bounds."""
    specs = {spec.name: spec for spec in result.start.PARAMETERS}
    lines = ['| parameter | unit | start | fitted | ± 1σ | bounds | note |',
             '|---|---|---:|---:|---:|---|---|']
    for i, name in enumerate(result.free):
        sigma = result.sigma[i]
        note = f'on the {result.at_bound[i]} bound' if result.at_bound[i] else ''
        if math.isinf(sigma):
            note = 'not determined by these data'
        lines.append(
            f'| {name} | {specs[name].unit or "–"} | {_g(result.start.parameters[name])} | '
            f'{_g(result.values[i])} | {"–" if math.isnan(sigma) else f"{sigma:.2g}"} | '
            f'[{_g(result.lower[i])}, {_g(result.upper[i])}] | {note} |')
    return '\n'.join(lines) + '\n'


def _g(value: float) -> str:
    return f'{value:.5g}'


def fit_report(result: FitResult, data: FitData, bands: Sequence[Band],
               baselines: Sequence[Tuple[str, TireModel]] = ()) -> str:
    """Return the whole report as Markdown: data, settings, errors, fitted values."""
    name = result.start.NAME
    columns = [(label, band_errors(model, data, bands)) for label, model in baselines]
    columns += [(f'{name} (start)', band_errors(result.start, data, bands)),
                (f'{name} (fitted)', band_errors(result.fitted, data, bands))]
    fixed = [f'{spec.name} = {_g(result.start.parameters[spec.name])}'
             if spec.kind != 'string' else f'{spec.name} = {result.start.parameters[spec.name]}'
             for spec in result.start.PARAMETERS if spec.name not in result.free]
    lines = [f'Fit of {name} to the {data.source}: {len(data)} samples, '
             f'{result.residual_count} measured force values.', '']
    lines += [f'- {note}' for note in data.notes + result.notes]
    lines += [f'- free ({len(result.free)}): {", ".join(result.free)}',
              f'- fixed: {", ".join(fixed) if fixed else "none"}',
              f'- {result.settings.describe()}',
              f'- solver: scipy.optimize.least_squares (trf), {result.evaluations} '
              f'evaluations: {result.message}',
              f'- RMS of the residuals: {result.rms_start:.4g} at the start, '
              f'{result.rms:.4g} fitted', '',
              error_tables(bands, columns), 'Fitted parameters '
              '(± 1σ from the Jacobian at the solution):', '', parameter_table(result)]
    pairs = result.strong_correlations()
    if pairs:
        lines.append('Strongly correlated (|r| > 0.95): ' + ', '.join(
            f'{a}/{b} {r:+.3f}' for a, b, r in pairs) + '.\n')
    return '\n'.join(lines)
