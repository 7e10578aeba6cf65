"""
Writing a comparison against the observed forces: report.md, CSV, JSON and the axle plot.

The files are those of the other references (``report.md``, ``metrics.csv``,
``metrics.json``, ``fleet.csv``) with a row per quantity (axle lateral forces, the
accelerations, wheel Fx) instead of per wheel and force, and one figure,
``axle_force_vs_slip.png``: per axle, the observed forces' occupied cells and, per
slip-angle bin, the mean observed and each model's mean axle force against the axle's mean
slip angle. Drawn from the merged tables only, never from the instants.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Dict, List

import numpy as np
from tire_force_node.common.atomic_write import write_text
from tire_force_node.comparison.decimate import cell_centres
from tire_force_node.comparison.metrics import ErrorSums, merge
from tire_force_node.comparison.observed_compare import (AXLES, MEASURED_LABEL, OBSERVED,
                                                         ObservedSummary, QUANTITIES)
from tire_force_node.comparison.report import _clean, _number, _window_text, metrics_csv
from tire_force_node.comparison.summary import FORCE_CELL, SLIP_CELLS

CSV_COLUMNS = ('scope', 'model', 'quantity', 'unit', 'count', 'rmse', 'max_error',
               'error_at_peak', 'reference_peak')
FLEET_COLUMNS = ('bag',) + CSV_COLUMNS[1:]
#: Digits of each quantity's numbers in the tables.
DIGITS = {'N': 0, 'm/s²': 3, 'rad/s²': 3}
FIGURE = 'axle_force_vs_slip.png'


def _rows(summary: ObservedSummary, scope: str) -> List[Dict[str, Any]]:
    return [{'scope': scope, 'model': label, 'quantity': key, 'unit': unit,
             **summary.sums[scope, key, label].as_dict()}
            for label in summary.labels for key, _, unit in QUANTITIES]


def _both_axles(summary: ObservedSummary, scope: str, label: str) -> ErrorSums:
    return merge(summary.sums[scope, axle, label] for axle in AXLES)


def axle_table(summary: ObservedSummary) -> str:
    """Return the Markdown table of the axle lateral forces and wheel Fx, best first."""
    lines = ['| model | instants | RMSE both axles [N] | RMSE front [N] | max err front [N] | '
             'RMSE rear [N] | max err rear [N] | RMSE wheel Fx [N] | max err wheel Fx [N] |',
             '|---|---:|---:|---:|---:|---:|---:|---:|---:|']
    for label in summary.ranked():
        front, rear, fx = (summary.sums['all', key, label] for key in AXLES + ('wheel_fx',))
        lines.append(f'| {label} | {front.count} | '
                     f'{_number(_both_axles(summary, "all", label).rmse)} | '
                     f'{_number(front.rmse)} | {_number(front.max_error)} | '
                     f'{_number(rear.rmse)} | {_number(rear.max_error)} | '
                     f'{_number(fx.rmse)} | {_number(fx.max_error)} |')
    return '\n'.join(lines) + '\n'


def acceleration_table(summary: ObservedSummary) -> str:
    """Return the Markdown table of the predicted accelerations against the measured ones."""
    keys = [(key, name, unit) for key, name, unit in QUANTITIES
            if key in ('a_y', 'yaw_acceleration', 'a_x')]
    header = ' | '.join(f'RMSE {name} [{unit}] | max err {name} [{unit}]'
                        for _, name, unit in keys)
    lines = [f'| model | instants | {header} |', '|---|---:|' + '---:|' * 2 * len(keys)]

    def rms(key: str) -> float:
        count, squares = summary.scale[key]
        return float(np.sqrt(squares / count)) if count else float('nan')
    scale = ' | '.join(f'{_number(rms(key), DIGITS[unit])} | ' + '–' for key, _, unit in keys)
    lines.append(f'| *measured (RMS of the value)* | {summary.scale["a_y"][0]} | {scale} |')
    for label in summary.ranked():
        cells = ' | '.join(f'{_number(summary.sums["all", key, label].rmse, DIGITS[unit])} | '
                           f'{_number(summary.sums["all", key, label].max_error, DIGITS[unit])}'
                           for key, _, unit in keys)
        lines.append(f'| {label} | {summary.sums["all", "a_y", label].count} | {cells} |')
    return '\n'.join(lines) + '\n'


def fleet_table(summary: ObservedSummary) -> str:
    """Return the Markdown table of every bag and model."""
    lines = ['| bag | model | instants | RMSE front [N] | RMSE rear [N] | RMSE a_y [m/s²] | '
             "RMSE r' [rad/s²] | RMSE a_x [m/s²] |", '|---|---|---:|---:|---:|---:|---:|---:|']
    for bag in summary.bags:
        for label in summary.labels:
            row = {key: summary.sums[bag, key, label] for key, _, _ in QUANTITIES}
            lines.append(f'| {Path(bag).name} | {label} | {row["front"].count} | '
                         f'{_number(row["front"].rmse)} | {_number(row["rear"].rmse)} | '
                         f'{_number(row["a_y"].rmse, 3)} | '
                         f'{_number(row["yaw_acceleration"].rmse, 3)} | '
                         f'{_number(row["a_x"].rmse, 3)} |')
    return '\n'.join(lines) + '\n'


def report_markdown(summary: ObservedSummary) -> str:
    """Return the text of ``report.md``."""
    parts = [
        '# Tire model comparison against the observed forces\n',
        f'Bags: {", ".join(str(b) for b in summary.bags)}  ',
        f"Reference: **{OBSERVED}**, the forces observed from the car's motion "
        '(`AXLE/observed_force`, `vehicle/observed_force`, `W/observed_force` of '
        '`tire_force_estimate`); models: ' + ', '.join(summary.labels) + '  ',
        f'Instants compared: {summary.instants}{_window_text(summary)}\n',
        "Errors are model minus observed. A model's axle force is the single-track axle "
        "force of its four wheels' forces (each wheel at its own κ, α, Fz and speed, "
        'rotated by its steering angle; yaw moments of Fx and Mz included), the balance the '
        "observation uses; its accelerations: a_y = ΣFy / m, r' = M / I_z, a_x = "
        "(ΣFx − drag) / m, against the measured m f_y / m, I_z r' / I_z and f_x. Models "
        "are ranked by the RMSE of both axles' lateral forces.\n",
        '## Axle lateral forces (and wheel Fx where observed)\n', axle_table(summary),
        '## Accelerations: predicted against measured\n', acceleration_table(summary)]
    if MEASURED_LABEL in summary.labels:
        parts.append(f"The row *{MEASURED_LABEL}* is the bags' own measured wheel forces "
                     'through the same balance: how far the observed forces are from them '
                     '(their noise included).\n')
    if len(summary.bags) > 1 or summary.failed:
        parts += ['## Fleet: per bag\n',
                  f'{len(summary.bags)} bag(s) compared'
                  + (f', {len(summary.failed)} failed' if summary.failed else '')
                  + '. The tables above are the totals over these rows.\n',
                  fleet_table(summary)]
    if summary.failed:
        parts += ['## Failed bags\n'] + [f'- {Path(bag).name}: {error}'
                                         for bag, error in summary.failed] + ['']
    if summary.notes:
        parts += ['## Notes\n'] + [f'- {note}' for note in summary.notes] + ['']
    parts += ['## Figures\n', f'![{FIGURE}]({FIGURE})\n']
    return '\n'.join(parts)


def metrics_json(summary: ObservedSummary) -> str:
    """Return ``metrics.json``: the rows, the fleet rows, failures and notes."""
    document = {
        'bags': [str(b) for b in summary.bags], 'reference': OBSERVED,
        'models': summary.labels, 'ranked': summary.ranked(), 'instants': summary.instants,
        'rows': _rows(summary, 'all'),
        'fleet': [dict(row, bag=bag) for bag in summary.bags for row in _rows(summary, bag)],
        'failed': [{'bag': bag, 'error': error} for bag, error in summary.failed],
        'notes': summary.notes, 'window': summary.window,
    }
    return json.dumps(_clean(document), indent=2, allow_nan=False) + '\n'


def plot_axle_forces(summary: ObservedSummary, target: Path) -> Path:
    """Plot observed and predicted axle lateral force against the axle's mean slip angle."""
    from tire_force_node.common.plotting import plt, save_figure
    from tire_force_node.comparison.observed_compare import SLIP_BIN
    figure, axes = plt.subplots(1, 2, figsize=(12, 4.6), sharey=True, layout='constrained')
    for ax, axle in zip(axes, AXLES):
        _, slip, force = cell_centres(summary.cells[axle], SLIP_CELLS['fy'][1], FORCE_CELL)
        ax.plot(np.degrees(slip), force, '.', color='0.7', markersize=2,
                label='observed (instants)')
        for label in [OBSERVED] + summary.labels:
            bins, counts, sums = summary.curves[axle, label]
            keep = counts >= 3  # a bin of fewer instants is noise
            style = {'color': 'black', 'linewidth': 2.4, 'alpha': 0.6} \
                if label == OBSERVED else {'linewidth': 1.2}
            ax.plot(np.degrees((bins[keep] + 0.5) * SLIP_BIN), sums[keep] / counts[keep],
                    label=f'{label} (mean per bin)' if label == OBSERVED else label, **style)
        ax.set_xlabel(f'{axle} axle mean slip angle α [deg]')
        ax.set_title(f'{axle} axle')
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel('axle lateral force Fy [N]')
    handles, labels = axes[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc='outside lower center', ncol=min(len(labels), 4),
                  fontsize=8, frameon=False)
    figure.suptitle('Axle lateral force against slip angle: observed and every model')
    save_figure(figure, target)
    return target


def write_observed_report(summary: ObservedSummary, out: Path) -> List[Path]:
    """Write every file of the report into the folder ``out``; return their paths."""
    out.mkdir(parents=True, exist_ok=True)
    written = [out / 'report.md', out / 'metrics.csv', out / 'metrics.json',
               out / 'fleet.csv', out / FIGURE]
    plot_axle_forces(summary, written[4])
    write_text(written[0], report_markdown(summary))
    write_text(written[1], metrics_csv(_rows(summary, 'all'), CSV_COLUMNS))
    write_text(written[2], metrics_json(summary))
    write_text(written[3], metrics_csv([dict(row, bag=bag) for bag in summary.bags
                                        for row in _rows(summary, bag)], FLEET_COLUMNS))
    return written
