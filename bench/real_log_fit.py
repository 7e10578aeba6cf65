"""
Models fitted to a real log's observed forces and ranked on its unseen part.

The AV-21 log of ../shared/real_data, as docs/your_car_log.md runs it: imported
(``tire_force_import``), calibrated (``tire_force_calibrate``), estimated with the
observed axle forces (``tire_force_estimate``); then every model fitted by
``tire_force_fit --reference observed`` on the first 60 % of the log and scored by its
``--score-from`` on the last 40 % against the observed axle lateral forces. Prints the
table: RMSE per axle, both axles together, and the ratio to the linear
cornering-stiffness-plus-offset tyre fitted the same way (the baseline).

    .venv/bin/python bench/real_log_fit.py [--work DIR] [--until S] [--estimated BAG CAR]
"""

import argparse
from dataclasses import dataclass
import math
from pathlib import Path
import sys
import tempfile
from typing import Dict, List, Optional, Sequence, Tuple

from tire_force_node.car_logs import calibrate, estimate, importer
from tire_force_node.fitting import cli
from tire_force_node.fitting.holdout import scores

REPO = Path(__file__).resolve().parents[1]
LOG = Path('iac_av21_lvms') / 'LVMS_23_01_04_B.csv'
#: The log's length, s (SOURCES.md): the fit's window is the first FIT_SHARE of it.
LOG_SECONDS = 671.6
FIT_SHARE = 0.6
BASELINE = 'linear'
#: The models and their fits' options: the Magic Formula with its own (fixed) coefficient
#: set, mf61 with the .tir file's lateral scaling factors free (from 1).
MF61_SCALING = ('LKY', 'LMUY', 'LCY', 'LEY', 'LHY', 'LVY')
FITS: Dict[str, Tuple[str, ...]] = {
    'linear': (),
    'dugoff': (),
    'modified_dugoff': (),
    'magic_formula': ('--set', 'coefficients=fixed'),
    'mf61': tuple(item for name in MF61_SCALING for item in ('--set', f'{name}=1'))
    + ('--free', ','.join(MF61_SCALING)),
}


@dataclass(frozen=True)
class Row:
    """One model's fit: what it fitted, what it held, and its held-out RMSEs (N)."""

    model: str
    free: Tuple[str, ...]
    weak: Tuple[str, ...]
    front: float
    rear: float
    samples: int

    @property
    def both(self) -> float:
        """Return the RMSE over both axles' forces, N."""
        return math.sqrt((self.front ** 2 + self.rear ** 2) / 2.0)


def shared_real_data() -> Optional[Path]:
    """Return ../shared/real_data (or /work/shared/real_data), None where absent."""
    return next((p for p in (REPO.parent / 'shared' / 'real_data',
                             Path('/work/shared/real_data')) if (p / LOG).is_file()), None)


def prepare(real: Path, work: Path) -> Tuple[Path, Path]:
    """Import, calibrate and estimate the log in ``work``; return (estimated bag, car file)."""
    bag, car, estimated = work / 'av21', work / 'av21_calibrated.yaml', work / 'av21_est'
    maps = REPO / 'config' / 'maps'
    steps = [(importer.main, [str(real / LOG), str(bag), '--map', str(maps / 'iac_av21.yaml')]),
             (calibrate.main, [str(bag), '--params-file', str(maps / 'iac_av21_car.yaml'),
                               '-o', str(car)]),
             (estimate.main, [str(bag), str(estimated), '--params-file', str(car)])]
    for step, argv in steps:
        if step(argv) != 0:
            raise RuntimeError(f'{step.__module__} {" ".join(argv)} failed')
    return estimated, car


def fit_and_score(estimated: Path, car: Path, work: Path, split: float,
                  end: Optional[float], models: Sequence[str]) -> List[Row]:
    """Fit each model before ``split`` s, score it from there to ``end``; return the rows."""
    rows = []
    for name in models:
        argv = ['--bag', str(estimated), '--reference', 'observed', '--params-file', str(car),
                '--model', name, '--until', f'{split:g}', '--score-from', f'{split:g}',
                '-o', str(work / f'fit_{name}.yaml'), '--report', str(work / f'fit_{name}.md'),
                *FITS[name]]
        if end is not None:
            argv += ['--score-until', f'{end:g}']
        args = cli.build_parser().parse_args(argv)
        result, _ = cli.run(args)
        held_out = cli.held_out_data(args)
        errors = scores(held_out, [(name, result.fitted)])[name]
        rows.append(Row(name, result.free, tuple(n for n, _ in result.weak),
                        errors['front axle Fy'][1], errors['rear axle Fy'][1],
                        errors['front axle Fy'][0]))
    return rows


def table(rows: Sequence[Row]) -> str:
    """Return the Markdown table of the rows, ratios to the baseline's both-axle RMSE."""
    base = next((row.both for row in rows if row.model == BASELINE), math.nan)
    lines = ['| model | fitted | weak (drawn to start) | front RMSE [N] | rear RMSE [N] | '
             f'both [N] | × {BASELINE} |', '|---|---|---|---:|---:|---:|---:|']
    for row in rows:
        lines.append(f'| {row.model} | {", ".join(row.free)} | {", ".join(row.weak) or "–"} | '
                     f'{row.front:.0f} | {row.rear:.0f} | {row.both:.0f} | '
                     f'{row.both / base:.3f} |')
    return '\n'.join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the whole chain and print the table; 1 without the shared log."""
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n')[0])
    parser.add_argument('--work', type=Path, help='keep the bags and fits here (default: a '
                        'temporary folder)')
    parser.add_argument('--until', type=float, default=LOG_SECONDS, metavar='S',
                        help='use the log up to S s only: the fit its first 60 %%, the score '
                        'the rest (default: all of it, %(default)g s)')
    parser.add_argument('--models', default=','.join(FITS), metavar='A,B',
                        help='models (default: %(default)s)')
    parser.add_argument('--estimated', nargs=2, type=Path, metavar=('BAG', 'CAR.yaml'),
                        help='the log already estimated (as docs/your_car_log.md steps 1-3 '
                        'make it) and its calibrated car file: skip those steps')
    args = parser.parse_args(argv)
    real = shared_real_data()
    if real is None and args.estimated is None:
        print(f'no {LOG} in ../shared/real_data: nothing to fit')
        return 1
    models = [name.strip() for name in args.models.split(',') if name.strip()]
    with tempfile.TemporaryDirectory() as scratch:
        work = args.work or Path(scratch)
        work.mkdir(parents=True, exist_ok=True)
        estimated, car = args.estimated or prepare(real, work)
        split = FIT_SHARE * args.until
        end = None if args.until >= LOG_SECONDS else args.until
        rows = fit_and_score(estimated, car, work, split, end, models)
    print(f'fitted on 0-{split:g} s, scored on {split:g}-{args.until:g} s '
          f'({rows[0].samples} instants), against the observed axle forces:\n')
    print(table(rows))
    return 0


if __name__ == '__main__':
    sys.exit(main())
