"""``tire_force_paper``: reproduce the paper's Figs. 1-4 and its comparison as a table."""

from __future__ import annotations

import argparse
import csv
import io
from pathlib import Path
import sys
from typing import List, Optional, Sequence

from tire_force_node.common.atomic_write import write_text
from tire_force_node.common.plotting import plt, save_figure
from tire_force_node.models import make_model
from tire_force_node.paper import study

FIGURES = (
    ('fig1_dugoff_fx.png', 'dugoff', 'braking'),
    ('fig2_dugoff_fy.png', 'dugoff', 'cornering'),
    ('fig3_modified_dugoff_fx.png', 'modified_dugoff', 'braking'),
    ('fig4_modified_dugoff_fy.png', 'modified_dugoff', 'cornering'),
)
_TITLES = {'dugoff': 'Dugoff', 'modified_dugoff': 'Modified Dugoff'}
_FORCE_LABELS = {'fx': 'longitudinal force |Fx| [N]', 'fy': 'lateral force |Fy| [N]'}


def plot_figure(model_name: str, sweep_name: str, target: Path) -> None:
    """Plot MF (solid) against ``model_name`` (dotted) at every load for one sweep."""
    sweep = study.sweeps()[sweep_name]
    reference = make_model(study.REFERENCE)
    model = make_model(model_name)
    figure, axes = plt.subplots(figsize=(6.4, 4.2))
    for load, color in zip(study.LOADS, ('tab:blue', 'tab:orange', 'tab:green')):
        axes.plot(sweep.slip, study.plotted_force(reference, sweep, load), '-', color=color,
                  label=f'Magic Formula, Fz = {load:.0f} N')
        axes.plot(sweep.slip, study.plotted_force(model, sweep, load), ':', color=color,
                  linewidth=2.0, label=f'{_TITLES[model_name]}, Fz = {load:.0f} N')
    axes.set_xlabel(sweep.slip_label)
    axes.set_ylabel(_FORCE_LABELS[sweep.force])
    axes.set_title(f'{_TITLES[model_name]} vs Magic Formula, {sweep_name}')
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize=7, ncol=2)
    save_figure(figure, target)


def table_markdown(rows: Sequence[study.Row]) -> str:
    """Return the comparison as a Markdown table (forces in N)."""
    lines = ['| model | sweep | Fz [N] | RMSE [N] | max err [N] | RMSE linear [N] | '
             'max err linear [N] | peak [N] | MF peak [N] | peak err [%] |',
             '|---|---|---:|---:|---:|---:|---:|---:|---:|---:|']
    for r in rows:
        lines.append(f'| {r.model} | {r.sweep} | {r.load:.0f} | {r.rmse:.0f} | '
                     f'{r.max_error:.0f} | {r.rmse_linear:.0f} | {r.max_error_linear:.0f} | '
                     f'{r.peak:.0f} | {r.reference_peak:.0f} | {r.peak_error_percent:+.1f} |')
    return '\n'.join(lines) + '\n'


def table_csv(rows: Sequence[study.Row]) -> str:
    """Return the comparison as CSV with a header of study.COLUMNS."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator='\n')
    writer.writerow(study.COLUMNS)
    for row in rows:
        writer.writerow([f'{v:.6g}' if isinstance(v, float) else v
                         for v in study.row_values(row)])
    return buffer.getvalue()


def write_report(out: Path) -> List[Path]:
    """Write the four figures and the table (``paper_table.md``, ``.csv``) into ``out``."""
    written = []
    for filename, model_name, sweep_name in FIGURES:
        plot_figure(model_name, sweep_name, out / filename)
        written.append(out / filename)
    rows = study.compare()
    header = (f'Each model against the Magic Formula (Bakker 1987 table); u = {study.SPEED} '
              f'm/s; linear region: slips before MF reaches {study.LINEAR_SHARE:.0%} of its '
              'peak.\n\n')
    write_text(out / 'paper_table.md', header + table_markdown(rows))
    write_text(out / 'paper_table.csv', table_csv(rows))
    return written + [out / 'paper_table.md', out / 'paper_table.csv']


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the reproduction; return the process exit code."""
    parser = argparse.ArgumentParser(
        prog='tire_force_paper',
        description="Reproduce the paper's Figs. 1-4 (PNG) and its comparison table "
                    '(Markdown, CSV): Dugoff and modified Dugoff against the Magic Formula '
                    'at 4000, 6000 and 8000 N.')
    parser.add_argument('--out', type=Path, default=Path('out/paper'),
                        help='output folder (default: out/paper)')
    args = parser.parse_args(argv)
    try:
        written = write_report(args.out)
    except OSError as error:
        print(f'tire_force_paper: cannot write to {args.out}: {error}', file=sys.stderr)
        return 1
    for path in written:
        print(path)
    return 0


if __name__ == '__main__':
    sys.exit(main())
