"""
Writing the comparison: ``report.md``, ``metrics.csv``, ``metrics.json`` and PNG plots.

Plots: ``force_vs_slip.png`` (Fx against slip ratio and Fy against slip angle per load
band: the reference samples and each model's pure-slip curve at the band's median load and
speed), ``timeseries_<bag>.png`` (Fx and Fy per wheel over time, model switches marked) and
``error_distribution.png`` (histograms of each model's Fx and Fy errors).
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path
from typing import Any, Dict, List, Sequence

import numpy as np
from tire_force_node.bag.comparison import Comparison, WheelSeries
from tire_force_node.bag.metrics import component, COMPONENTS
from tire_force_node.bag.truth import truth_section
from tire_force_node.common.atomic_write import write_text
from tire_force_node.common.plotting import plt, save_figure
from tire_force_node.messages.conversion import NS_PER_S
from tire_force_node.models import TireModel

CSV_COLUMNS = ('scope', 'model', 'component', 'count', 'rmse', 'max_error',
               'error_at_peak', 'reference_peak', 'linear_share')
LOAD_BANDS = 3
_UNITS = {'fx': 'N', 'fy': 'N', 'mz': 'N·m'}


def write_report(comparison: Comparison, models: Dict[str, TireModel], out: Path) -> List[Path]:
    """Write every file of the report into the folder ``out``; return their paths."""
    out.mkdir(parents=True, exist_ok=True)
    written = [out / 'report.md', out / 'metrics.csv', out / 'metrics.json']
    figures = [plot_force_vs_slip(comparison, models, out / 'force_vs_slip.png')]
    figures += plot_time_series(comparison, out)
    figures.append(plot_errors(comparison, out / 'error_distribution.png'))
    write_text(written[0], report_markdown(comparison, [f.name for f in figures]))
    write_text(written[1], metrics_csv(comparison))
    write_text(written[2], metrics_json(comparison))
    return written + figures


def _number(value: float, digits: int = 0) -> str:
    return '–' if value is None or not math.isfinite(value) else f'{value:.{digits}f}'


def _row(comparison: Comparison, scope: str, model: str, name: str) -> Dict[str, Any]:
    return next(r for r in comparison.rows if (r['scope'], r['model'], r['component'])
                == (scope, model, name))


def summary_table(comparison: Comparison, scope: str) -> str:
    """Return the Markdown table of every model for ``scope`` (a wheel or ``all``)."""
    lines = ['| model | samples | RMSE Fx [N] | max err Fx [N] | err at peak Fx [N] | '
             'RMSE Fy [N] | max err Fy [N] | err at peak Fy [N] | RMSE Mz [N·m] | '
             'linear region [%] |',
             '|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|']
    for label in comparison.labels:
        fx, fy, mz = (_row(comparison, scope, label, c) for c in COMPONENTS)
        lines.append(
            f'| {label} | {fx["count"]} | {_number(fx["rmse"])} | {_number(fx["max_error"])} '
            f'| {_number(fx["error_at_peak"])} | {_number(fy["rmse"])} | '
            f'{_number(fy["max_error"])} | {_number(fy["error_at_peak"])} | '
            f'{_number(mz["rmse"], 1)} | {_number(100 * fx["linear_share"], 1)} |')
    return '\n'.join(lines) + '\n'


def recorded_table(comparison: Comparison) -> str:
    """Return the Markdown table of the node-output check."""
    lines = ['| bag | wheel | outputs | compared | unanswered slips | active model(s) | '
             'largest difference [N, N·m] |', '|---|---|---:|---:|---:|---|---:|']
    for check in comparison.recorded_checks:
        lines.append(f'| {Path(check["bag"]).name} | {check["wheel"]} | {check["outputs"]} | '
                     f'{check["compared"]} | {check["unanswered"]} | '
                     f'{", ".join(check["models"])} ({check["source"]}) | '
                     f'{check["max_difference"]:.3g} |')
    return '\n'.join(lines) + '\n'


def report_markdown(comparison: Comparison, figures: Sequence[str]) -> str:
    """Return the text of ``report.md``."""
    counts = ', '.join(f'{w} {int(np.count_nonzero(s.has_reference))}'
                       for w, s in comparison.series.items())
    parts = [
        '# Tire model comparison\n',
        f'Bags: {", ".join(str(b) for b in comparison.bags)}  ',
        f'Reference: **{comparison.reference}**; models: {", ".join(comparison.labels)}  ',
        f'Samples compared per wheel: {counts}{_window_text(comparison)}\n',
        'Errors are model minus reference. *err at peak*: at the sample where the '
        "reference's magnitude is largest. *linear region*: share of samples where the "
        "model's |Fx| and |Fy| are at most 50 % of its own pure-slip peaks at that "
        "load and speed (the paper's rule).\n",
        '## All wheels\n', summary_table(comparison, 'all'),
    ]
    for wheel in comparison.wheels:
        parts += [f'## {wheel}\n', summary_table(comparison, wheel)]
    parts += truth_section(comparison.input_errors)
    if comparison.recorded_checks:
        parts += ['## Node outputs against the offline evaluation\n',
                  'Each recorded `W/force` against the library evaluation of the model that '
                  'was active at its stamp, over Fx, Fy, Fz and Mz.\n',
                  recorded_table(comparison)]
    switches = [(bag, r) for bag, records in comparison.records.items() for r in records]
    if switches:
        parts.append('## Model switches recorded by the replay\n')
        starts = {bag: records[0].from_stamp_ns for bag, records in comparison.records.items()
                  if records}
        parts += [f'- {Path(bag).name}: `{r.model}` from '
                  f'{(r.from_stamp_ns - starts[bag]) / NS_PER_S:.3f} s (stamp '
                  f'{r.from_stamp_ns / NS_PER_S:.3f} s)' for bag, r in switches]
        parts.append('')
    if comparison.notes:
        parts += ['## Notes\n'] + [f'- {note}' for note in comparison.notes] + ['']
    parts.append('## Figures\n')
    parts += [f'![{name}]({name})\n' for name in figures]
    return '\n'.join(parts)


def _window_text(comparison: Comparison) -> str:
    """Return ``', stamped from A s to B s of each bag'`` for a time window, else ``''``."""
    if comparison.window is None:
        return ''
    start, until = comparison.window
    end = 'its end' if until is None else f'{until:g} s'
    return f", stamped from {start:g} s to {end} after each bag's first sample"


def metrics_csv(comparison: Comparison) -> str:
    """Return ``metrics.csv``: one row per scope, model and component."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator='\n')
    writer.writerow(CSV_COLUMNS)
    for row in comparison.rows:
        writer.writerow([f'{row[c]:.6g}' if isinstance(row[c], float) else row[c]
                         for c in CSV_COLUMNS])
    return buffer.getvalue()


def _clean(value: Any) -> Any:
    """Return ``value`` with NaN and infinities as None (strict JSON)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value


def metrics_json(comparison: Comparison) -> str:
    """Return ``metrics.json``: the rows, the node-output checks and the notes."""
    document = {
        'bags': [str(b) for b in comparison.bags], 'reference': comparison.reference,
        'models': comparison.labels, 'wheels': comparison.wheels,
        'rows': comparison.rows, 'recorded_checks': comparison.recorded_checks,
        'model_records': {bag: [{'from_stamp_ns': r.from_stamp_ns, 'model': r.model}
                                for r in records]
                          for bag, records in comparison.records.items()},
        'notes': comparison.notes, 'window': comparison.window,
        'input_errors': comparison.input_errors,
    }
    return json.dumps(_clean(document), indent=2, allow_nan=False) + '\n'


def _legend_below(figure: 'plt.Figure', ax: 'plt.Axes') -> None:
    """Put the legend of ``ax``'s lines below every plot, where it covers no data."""
    handles, labels = ax.get_legend_handles_labels()
    renderer = figure.canvas.get_renderer()
    # One row if it fits the figure's width, else as many columns as do.
    for columns in range(len(labels), 0, -1):
        legend = figure.legend(handles, labels, loc='outside lower center', ncol=columns,
                               fontsize=8, frameon=False)
        if columns == 1 or legend.get_window_extent(renderer).width <= figure.bbox.width:
            return
        legend.remove()


def load_bands(series: Sequence[WheelSeries]) -> List[np.ndarray]:
    """Return the band edges of the loads, N: equal shares of all samples, none empty."""
    loads = np.concatenate([s.samples.normal_load[s.has_reference] for s in series])
    if loads.size == 0:
        return []
    edges = np.quantile(loads, np.linspace(0.0, 1.0, LOAD_BANDS + 1))
    # With few distinct loads a band between two quantiles can hold no sample at all.
    return [edges[i:i + 2] for i in range(LOAD_BANDS) if edges[i + 1] > edges[i]
            and np.any((loads >= edges[i]) & (loads <= edges[i + 1]))] \
        or [np.array([loads.min(), loads.max()])]


def plot_force_vs_slip(comparison: Comparison, models: Dict[str, TireModel],
                       target: Path) -> Path:
    """Plot Fx against kappa and Fy against alpha per load band, samples and curves."""
    series = list(comparison.series.values())
    bands = load_bands(series)
    figure, axes = plt.subplots(2, max(len(bands), 1), figsize=(4.2 * max(len(bands), 1), 7),
                                squeeze=False, layout='constrained')
    fields = {name: np.concatenate([getattr(s.samples, name)[s.has_reference]
                                    for s in series])
              for name in ('slip_ratio', 'slip_angle', 'normal_load', 'speed')}
    reference = {c: np.concatenate([s.reference[c][s.has_reference] for s in series])
                 for c in ('fx', 'fy')}
    for column, (low, high) in enumerate(bands):
        inside = (fields['normal_load'] >= low) & (fields['normal_load'] <= high)
        load = float(np.median(fields['normal_load'][inside]))
        speed = float(np.median(fields['speed'][inside]))
        for row, (slip, force, label) in enumerate((
                ('slip_ratio', 'fx', 'slip ratio κ [-]'),
                ('slip_angle', 'fy', 'slip angle α [rad]'))):
            ax = axes[row][column]
            x = fields[slip][inside]
            ax.plot(x, reference[force][inside], '.', color='0.6', markersize=2,
                    label=f'{comparison.reference} (samples)')
            span = max(float(np.max(np.abs(x), initial=0.0)) * 1.1, 0.02)
            grid = np.linspace(-span, span, 201)
            for name, model in models.items():
                kappa, alpha = (grid, 0.0) if slip == 'slip_ratio' else (0.0, grid)
                curve = component(model.forces(kappa, alpha, load, speed), force)
                ax.plot(grid, curve, '-', linewidth=1.4, label=name)
            ax.set_xlabel(label)
            ax.locator_params(axis='x', nbins=5)
            ax.set_ylabel(f'{force.upper()[0]}{force[1]} [N]')
            ax.set_title(f'Fz {low:.0f}–{high:.0f} N (curves at {load:.0f} N)', fontsize=9)
            ax.grid(True, alpha=0.3)
    _legend_below(figure, axes[0][0])
    figure.suptitle('Force against slip per load band: samples and pure-slip curves')
    save_figure(figure, target)
    return target


def plot_time_series(comparison: Comparison, out: Path) -> List[Path]:
    """Plot Fx and Fy per wheel over time, one figure per bag; return the paths."""
    written = []
    names = [Path(b).name for b in comparison.bags]
    for number, bag in enumerate(comparison.bags):
        stem = names[number] if names.count(names[number]) == 1 else f'{number}_{names[number]}'
        target = out / f'timeseries_{stem}.png'
        wheels = [w for w in comparison.wheels if np.any(comparison.series[w].bag == number)]
        figure, axes = plt.subplots(len(wheels), 2, figsize=(12, 2.3 * len(wheels) + 1),
                                    squeeze=False, sharex=True, layout='constrained')
        start = min(int(comparison.series[w].samples.stamp[comparison.series[w].bag ==
                                                           number][0]) for w in wheels)
        # The switches inside the plotted time (a --from window may start after some).
        records = [r for r in comparison.records.get(str(bag), [])[1:] if r.from_stamp_ns >= start]
        for row, wheel in enumerate(wheels):
            series = comparison.series[wheel]
            mine = series.bag == number
            time = (series.samples.stamp[mine] - start) / NS_PER_S
            for column, force in enumerate(('fx', 'fy')):
                ax = axes[row][column]
                ax.plot(time, series.reference[force][mine], '-', color='black',
                        linewidth=2.2, alpha=0.5, label=comparison.reference)
                for label in comparison.labels:
                    ax.plot(time, component(series.forces[label], force)[mine], '-',
                            linewidth=1.0, label=label)
                if series.node is not None and comparison.reference != 'recorded':
                    ax.plot(time, series.node[force][mine], ':', color='black',
                            linewidth=1.4, label='node output (W/force)')
                for record in records:
                    ax.axvline((record.from_stamp_ns - start) / NS_PER_S, color='red',
                               linestyle='--', linewidth=1.0)
                ax.set_ylabel(f'{wheel}\n{force.upper()[0]}{force[1]} [N]', fontsize=8)
                ax.grid(True, alpha=0.3)
        for record in records:
            axes[0][0].annotate(f'→ {record.model}', ((record.from_stamp_ns - start)
                                                      / NS_PER_S, 1.0),
                                xycoords=('data', 'axes fraction'), fontsize=7, color='red',
                                va='bottom')
        axes[-1][0].set_xlabel('time [s]')
        axes[-1][1].set_xlabel('time [s]')
        _legend_below(figure, axes[0][1])
        figure.suptitle(f'{names[number]}: forces per wheel (reference {comparison.reference})')
        save_figure(figure, target)
        written.append(target)
    return written


def plot_errors(comparison: Comparison, target: Path) -> Path:
    """Plot histograms of each model's Fx and Fy errors over all wheels."""
    figure, axes = plt.subplots(1, 2, figsize=(11, 3.8), layout='constrained')
    for column, force in enumerate(('fx', 'fy')):
        ax = axes[column]
        errors = {label: np.concatenate([
            (component(s.forces[label], force) - s.reference[force])[s.has_reference]
            for s in comparison.series.values()]) for label in comparison.labels}
        every = np.concatenate(list(errors.values()))
        if every.size == 0:
            continue
        # One set of bins for every model, so the heights compare.
        bins = np.linspace(every.min(), every.max() + 1e-9, 81)
        for label, values in errors.items():
            ax.hist(values, bins=bins, histtype='step', linewidth=1.4, label=label)
        ax.set_xlabel(f'{force.upper()[0]}{force[1]} error, model − {comparison.reference} '
                      f'[{_UNITS[force]}]')
        ax.set_ylabel('samples')
        ax.grid(True, alpha=0.3)
    _legend_below(figure, axes[0])
    figure.suptitle('Error distributions, all wheels')
    save_figure(figure, target)
    return target
