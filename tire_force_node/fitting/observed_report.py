"""
The report and plot of a fit to observed forces: axle lateral forces and wheel Fx.

Errors are model minus observed force in N: the single-track axle force of the model's
per-wheel forces against the observed one, per axle, and each observed wheel Fx.
"""

from __future__ import annotations

import math
from typing import Dict, List, Sequence, Tuple

import numpy as np
from tire_force_node.common.atomic_write import PathLike
from tire_force_node.fitting.observed import ObservedFitData
from tire_force_node.fitting.problem import FitResult
from tire_force_node.fitting.report import parameter_table
from tire_force_node.models import TireModel

#: Rows of the error table: name, what it compares.
ROWS = ('front axle Fy', 'rear axle Fy', 'wheel Fx')


Errors = Dict[str, Tuple[int, float, float]]


def observed_errors(model: TireModel, data: ObservedFitData) -> Errors:
    """Return {row: (count, RMSE, max |error|)} of ``model`` against the observed forces, N."""
    front, rear, fx = data.axle_forces(model)
    out = {}
    for row, predicted, observed in zip(ROWS, (front, rear, fx),
                                        (data.front, data.rear, data.wheel_fx)):
        used = np.isfinite(observed)
        error = (predicted - observed)[used]
        out[row] = (int(error.size),
                    math.sqrt(float(np.mean(error * error))) if error.size else math.nan,
                    float(np.max(np.abs(error))) if error.size else math.nan)
    return out


def error_table(columns: Sequence[Tuple[str, TireModel]], data: ObservedFitData) -> str:
    """Return the Markdown table of RMSE and max error per row, models side by side."""
    errors = [(label, observed_errors(model, data)) for label, model in columns]
    header = ['force', 'samples'] + [f'{metric}: {label}' for metric in ('RMSE', 'max')
                                     for label, _ in errors]
    lines = ['| ' + ' | '.join(header) + ' |', '|---|' + '---:|' * (len(header) - 1)]
    for row in ROWS:
        count = errors[0][1][row][0]
        cells = [_cell(e[row][k]) for k in (1, 2) for _, e in errors]
        lines.append(f'| {row} | {count} | ' + ' | '.join(cells) + ' |')
    return 'Errors against the observed forces, N:\n\n' + '\n'.join(lines) + '\n'


def _cell(value: float) -> str:
    return '–' if math.isnan(value) else f'{value:.0f}'


def observed_fit_report(result: FitResult, data: ObservedFitData,
                        baselines: Sequence[Tuple[str, TireModel]] = ()) -> str:
    """Return the report as Markdown: data, settings, errors, fitted and weak parameters."""
    name = result.start.NAME
    columns = list(baselines) + [(f'{name} (start)', result.start),
                                 (f'{name} (fitted)', result.fitted)]
    instants = len(data.front)
    prior = '' if result.prior is None else f', with the prior of {result.prior:g} |start|'
    lines = [f'Fit of {name} to the {data.source}: {instants} instants, '
             f'{result.residual_count} observed force values (axle lateral forces and '
             'wheel Fx).', '']
    lines += [f'- {note}' for note in data.notes + result.notes]
    lines += [f'- free ({len(result.free)}): {", ".join(result.free)}',
              f'- {result.settings.describe().split("; ", 1)[1]}',
              '- residual = the axle sums of the forces of the model (each wheel at its own '
              'kappa, alpha, Fz, speed) through the single-track balance, minus the '
              'observed axle force; and each observed wheel Fx',
              f'- solver: scipy.optimize.least_squares (trf), {result.evaluations} '
              f'evaluations: {result.message}',
              f'- RMS of the residuals: {result.rms_start:.4g} at the start, '
              f'{result.rms:.4g} fitted', '', error_table(columns, data),
              f'Fitted parameters (± 1σ from the Jacobian at the solution{prior}):', '',
              parameter_table(result)]
    if result.weak:
        lines.append('Weakly determined (drawn toward the start value by the prior, or '
                     'without one where the start is 0): '
                     + '; '.join(f'{n}: {why}' for n, why in result.weak) + '.\n')
    pairs = result.strong_correlations()
    if pairs:
        lines.append('Strongly correlated (|r| > 0.95): ' + ', '.join(
            f'{a}/{b} {r:+.3f}' for a, b, r in pairs) + '.\n')
    return '\n'.join(lines)


def plot_observed(data: ObservedFitData, models: Sequence[Tuple[str, TireModel]],
                  path: PathLike, title: str) -> None:
    """Plot observed and predicted axle force against the axle's mean slip angle, PNG."""
    from tire_force_node.common.plotting import plt, save_figure
    slips = data.axle_slip_angles()
    figure, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    predicted: List[Tuple[str, Tuple[np.ndarray, np.ndarray]]] = [
        (label, data.axle_forces(model)[:2]) for label, model in models]
    for axis, (axle, slip, observed) in zip(axes, (('front', slips[0], data.front),
                                                   ('rear', slips[1], data.rear))):
        degrees = np.degrees(slip)
        axis.plot(degrees, observed, '.', color='0.55', markersize=2, label='observed')
        index = 0 if axle == 'front' else 1
        for label, forces in predicted:
            axis.plot(degrees, forces[index], '.', markersize=1.5, label=label)
        axis.set_xlabel(f'{axle} axle mean slip angle [deg]')
        axis.set_title(f'{axle} axle')
        axis.grid(True, alpha=0.3)
    axes[0].set_ylabel('axle lateral force Fy [N]')
    axes[1].legend(markerscale=6, fontsize='small')
    figure.suptitle(title)
    save_figure(figure, path)
