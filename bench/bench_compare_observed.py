"""
Benchmark ``tire_force_compare --reference observed`` on a 10-minute log (not a test).

The log: the simulated car of the demo (``tire_force_make_bag SIM --scenario vehicle
--duration 600``: its drive with the slalom held to 10 min) estimated with the car file
(``tire_force_estimate SIM EST --params-file config/vehicle_pair.yaml``: slips, loads, speeds
and the observed forces), made once (about 10 min of one core, nearly all of it the
simulator's 1 kHz steps) and reused from ``--keep``.
Timed as a user runs it, a fresh process from its start to its exit, with every model, the
report and the plot: ``tire_force_compare EST --reference observed --params-file
config/vehicle_pair.yaml``. Baseline in the same run: the ``--reference measured``
comparison of the same bag (every model per wheel against ``W/measured_force``, its report
and plots). The runs alternate (``--repeat`` times, medians). Goal: the observed compare
under 10 s. The machine's load is printed before and after: the cores may be shared.

    .venv/bin/python bench/bench_compare_observed.py --keep /tmp/observed_bench  # the figure
    .venv/bin/python bench/bench_compare_observed.py --duration 20 --repeat 1      # smoke run
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from typing import List, Sequence, Tuple

from tire_force_node.common.share import executable

ROOT = Path(__file__).resolve().parents[1]
CAR = ROOT / 'config' / 'vehicle_pair.yaml'
GOAL_S = 10.0


def make(folder: Path, duration: float) -> Path:
    """Return the estimated log of ``duration`` s in ``folder``, made unless it exists."""
    simulated, estimated = folder / f'vehicle_{duration:g}s', folder / f'estimated_{duration:g}s'
    if not estimated.exists():
        if not simulated.exists():
            subprocess.run([str(executable('tire_force_make_bag')), str(simulated),
                            '--scenario', 'vehicle', '--duration', f'{duration:g}'],
                           check=True, capture_output=True)
        subprocess.run([str(executable('tire_force_estimate')), str(simulated), str(estimated),
                        '--params-file', str(CAR)], check=True, capture_output=True)
    return estimated


def compare_command(bag: Path, out: Path, reference: str) -> List[str]:
    """Return the compare's command line against ``reference`` (observed or measured)."""
    extra = ['--params-file', str(CAR)] if reference == 'observed' else []
    return [str(executable('tire_force_compare')), str(bag), '--reference', reference,
            *extra, '--out', str(out)]


def timed(command: Sequence[str]) -> Tuple[float, float]:
    """Return (wall-clock, CPU user + system) seconds of ``command`` (a fresh process)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def load() -> str:
    """Return the load averages (1, 5, 15 min)."""
    return ' '.join(f'{value:.2f}' for value in os.getloadavg())


def main() -> int:
    """Make or reuse the log, time both comparisons, print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n')[0])
    parser.add_argument('--duration', type=float, default=600.0,
                        help='length of the simulated log, s (default 600: 10 min)')
    parser.add_argument('--repeat', type=int, default=3,
                        help='timed runs of each command, medians reported (3)')
    parser.add_argument('--keep', type=Path,
                        help='folder of the logs, made there once and reused (default: a '
                        'temporary folder, removed)')
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        folder = args.keep or Path(scratch)
        folder.mkdir(parents=True, exist_ok=True)
        print(f'load average before: {load()}', flush=True)
        bag = make(folder, args.duration)
        observed: List[Tuple[float, float]] = []
        measured: List[Tuple[float, float]] = []
        for run in range(args.repeat):
            out = Path(scratch) / f'report_{run}'
            observed.append(timed(compare_command(bag, out / 'observed', 'observed')))
            measured.append(timed(compare_command(bag, out / 'measured', 'measured')))
        seen, base = (statistics.median(w for w, _ in runs) for runs in (observed, measured))
        seen_cpu, base_cpu = (statistics.median(c for _, c in runs)
                              for runs in (observed, measured))
        print(f'log: {bag} ({args.duration:g} s, '
              f'{sum(f.stat().st_size for f in bag.iterdir()) / 1e6:.0f} MB on disk)')
        print(f'tire_force_compare --reference observed: {seen:.2f} s wall, {seen_cpu:.2f} s '
              f'CPU (medians of {args.repeat}: {", ".join(f"{w:.2f}" for w, _ in observed)} '
              f's wall); goal < {GOAL_S:g} s: {"met" if seen < GOAL_S else "NOT met"}')
        print(f'baseline, --reference measured of the same log: {base:.2f} s wall, '
              f'{base_cpu:.2f} s CPU')
        print(f'observed / measured: {seen / base:.2f} wall, {seen_cpu / base_cpu:.2f} CPU')
        print(f'load average after: {load()}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
