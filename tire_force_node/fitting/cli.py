"""
``tire_force_fit``: fit a tire model's parameters to data and write a node params file.

Data: a CSV of kappa, alpha, Fz, u, Fx, Fy (``--csv``), a reference model's sweep of
loads and slips (``--reference MODEL``), or the inputs in bags (``--bag``) with their
measured forces (``W/measured_force``) or, ``--reference observed``, the forces observed
from the car's motion by ``tire_force_estimate`` (axle lateral forces, wheel Fx; the car's
``--params-file`` gives its geometry). Weakly determined parameters of an observed-force
fit are reported and drawn toward their start values by a prior; ``--per-axle`` fits the
front and the rear tyres' sets apart and writes them as the node's axle overrides.
Prints the report (errors per load band before and after, fitted values with their
uncertainty) and writes the fitted model as a ROS 2 params file (``--output``) that
``tire_force_node --ros-args --params-file FILE`` loads as it is. The outputs (YAML,
``--report``, ``--plot``) are written all or none: nothing is written when the fit or any
one output fails.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import os
from pathlib import Path
import shutil
import sys
import tempfile
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from tire_force_node import paper
from tire_force_node.bag.errors import BagError, ToolError
from tire_force_node.bag.options import add_window_options, finite, fleet_options, window_of
from tire_force_node.common.atomic_write import write_text
from tire_force_node.common.param_file import (DEFAULT_NODE_NAME, model_from_params_file,
                                               ParamsFileError, write_params_file)
from tire_force_node.comparison import bag_comparison as comparing
from tire_force_node.comparison.bag_comparison import MEASURED
from tire_force_node.comparison.fleet import BagFailure
from tire_force_node.comparison.observed_bag import add_car_options
from tire_force_node.estimation.params_file import config_from_params_file
from tire_force_node.fitting.axle_models import (axle_bounds, axle_names, axle_overrides,
                                                 AxleModels)
from tire_force_node.fitting.bag_source import read_bags
from tire_force_node.fitting.data import (FitData, FitDataError, read_csv, reference_model,
                                          reference_sweep, SWEEPS)
from tire_force_node.fitting.holdout import holdout_section
from tire_force_node.fitting.observed import (DEFAULT_MIN_SPEED, mounting_overrides,
                                              ObservedFitData)
from tire_force_node.fitting.observed_bag import read_observed_bags
from tire_force_node.fitting.observed_report import observed_fit_report, plot_observed
from tire_force_node.fitting.plot import plot_fit
from tire_force_node.fitting.prior import fit_regularised
from tire_force_node.fitting.problem import (choose_free, fit, FitError, FitResult,
                                             FitSettings, LOSSES, parse_bounds,
                                             resolve_bounds, WEAK_RELATIVE_SIGMA, WEIGHTINGS)
from tire_force_node.fitting.report import fit_report, load_bands
from tire_force_node.models import make_model, MODEL_NAMES, TireModel

PROG = 'tire_force_fit'
#: ``--reference`` of a bag fit against the forces observed from the car's motion.
OBSERVED = 'observed'

#: One output file: what it is (for messages), the path the user gave, and a writer that
#: writes it to the path it is handed.
Output = Tuple[str, str, Callable[[Path], None]]


class OutputError(OSError):
    """An output file that cannot be written; the text names the path the user gave."""


def _names(text: str) -> List[str]:
    return [name.strip() for name in text.split(',') if name.strip()]


def _numbers(text: str) -> List[float]:
    try:
        return [float(v) for v in _names(text)]
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected comma-separated numbers, got {text!r}')


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    parser = argparse.ArgumentParser(
        prog=PROG, description=__doc__.strip().split('\n')[0].split(': ', 1)[1])
    parser.add_argument('--model', required=True, choices=MODEL_NAMES, help='model to fit')
    source = parser.add_argument_group('data (exactly one of --csv, --bag, --reference MODEL)')
    exclusive = source.add_mutually_exclusive_group()
    exclusive.add_argument('--csv', metavar='FILE',
                           help='CSV with a header: slip_ratio (kappa), slip_angle (alpha, '
                           'rad), normal_load (fz, N), speed (u, m/s), fx, fy (N), optional '
                           'camber (rad); empty or nan = not measured')
    exclusive.add_argument('--bag', action='append', metavar='BAG',
                           help="rosbag2 with the wheels' inputs and W/measured_force "
                           '(sqlite3 or mcap); repeatable: all bags are fitted together')
    source.add_argument('--reference', metavar='MODEL',
                        help='reference: a model name (its defaults) or a params YAML '
                        'file; its forces over --sweep at --loads are the data. With '
                        f'--bag: {MEASURED} (W/measured_force, the default) or {OBSERVED} '
                        "(the forces observed from the car's motion: AXLE/observed_force "
                        'and W/observed_force of tire_force_estimate; needs --params-file)')
    add_car_options(source)
    source.add_argument('--per-axle', action='store_true',
                        help=f'{OBSERVED}: fit one parameter set per axle (front and rear '
                        'tyres differ): the parameters front_axle.P and rear_axle.P, each '
                        "moving its own axle's forces; --free, --fix and --bounds of P "
                        'mean both axles. The YAML holds them as the axle overrides '
                        'front_axle.MODEL.P and rear_axle.MODEL.P the node, compare and '
                        'replay read')
    source.add_argument('--reference-set', action='append', default=[],
                        metavar='NAME=VALUE', help='set a parameter of the reference, e.g. '
                        'tir_file=my_tire.tir; repeatable')
    source.add_argument('--sweep', choices=SWEEPS, default='paper',
                        help='reference sweep: paper = braking slip 0..1 at alpha 0.035 '
                        'rad (Fx) and alpha 0..20 deg at zero slip (Fy); pure = kappa '
                        '-1..1 and alpha -20..20 deg; combined = kappa -1..1 at 9 slip '
                        'angles (default: %(default)s)')
    source.add_argument('--loads', type=_numbers, default=list(paper.LOADS),
                        metavar='FZ,FZ,...', help='reference loads, N, comma-separated '
                        f'(default: {",".join(f"{load:g}" for load in paper.LOADS)})')
    source.add_argument('--points', type=int, default=401, metavar='N',
                        help='samples per sweep curve (default: %(default)s)')
    source.add_argument('--speed', type=float, default=paper.SPEED, metavar='U',
                        help='reference speed u, m/s (default: %(default)g); for bags: the '
                        'speed of a wheel without W/velocity, as the node parameter speed')
    source.add_argument('--namespace', default='', metavar='NS',
                        help='topic namespace of the bags (default: none)')
    source.add_argument('--wheels', type=_names, metavar='A,B,...',
                        help='wheels of the bags to fit (default: every wheel found)')
    source.add_argument('--load-timeout', type=finite(0.0, 's'), metavar='SECONDS',
                        help='bags: a slip without a load stamped within this many s of it '
                        'is stale, as the node parameter load_timeout (default: '
                        f'{comparing.DEFAULT_LOAD_TIMEOUT:g}); a bag made by '
                        "tire_force_replay records the node's own, which is used instead")
    source.add_argument('--velocity-timeout', type=finite(0.0, 's'), metavar='SECONDS',
                        help='bags: a W/velocity stamped more than this many s from a slip '
                        'gives it the --speed instead, as the node parameter '
                        f'velocity_timeout (default: {comparing.DEFAULT_VELOCITY_TIMEOUT:g}); '
                        "a replayed bag records the node's own, used instead")
    add_window_options(source)
    source.add_argument('--min-speed', type=finite(0.0, 'm/s'), default=DEFAULT_MIN_SPEED,
                        metavar='M/S', help=f'{OBSERVED}: leave out the instants with a wheel '
                        "slower than this (their slip angles are the lateral velocity's "
                        'noise over v_x) (default: %(default)g)')
    source.add_argument('--score-from', type=finite(0.0, 's'), metavar='SECONDS',
                        help='bags: also score the fitted model (and its start, the '
                        '--baseline models) on the samples from this many s after the '
                        "bag's first one, read as the fit's data: a window the fit has not "
                        'seen when --until is at or before it')
    source.add_argument('--score-until', type=finite(0.0, 's', strict=True),
                        metavar='SECONDS', help='end of the scored window (default: the end)')
    fleet_options(source, 'bags: read at once', 'the fit itself runs here')
    params = parser.add_argument_group('parameters')
    params.add_argument('--start', dest='start_file', metavar='FILE',
                        help='start values from a params YAML file of the same model '
                        "(default: the model's defaults)")
    params.add_argument('--set', action='append', default=[], metavar='NAME=VALUE',
                        help='set a start (or fixed) value; repeatable')
    params.add_argument('--free', type=_names, metavar='A,B,...',
                        help='parameters to fit (default: every numeric parameter that '
                        'moves the measured forces and is not at its sentinel value, such '
                        'as mf61 pressure = 0)')
    params.add_argument('--fix', type=_names, default=[], metavar='A,B,...',
                        help='parameters to hold at their start values (default: none)')
    params.add_argument('--bounds', action='append', default=[], metavar='NAME=LOW:HIGH',
                        help='bounds of a free parameter, e.g. mu0=0.5:1.2 or mu0=:1.2; '
                        'repeatable (default: its allowed range, an open end at start '
                        '-/+ 10 |start|; an empty side keeps it)')
    solver = parser.add_argument_group('fit')
    solver.add_argument('--loss', choices=LOSSES, default='linear',
                        help='scipy least_squares loss (linear = ordinary least squares) '
                        '(default: %(default)s)')
    solver.add_argument('--f-scale', type=float, default=1.0, metavar='F',
                        help='robust loss margin, in residual units (N, or F/Fz) '
                        '(default: %(default)g)')
    solver.add_argument('--weighting', choices=WEIGHTINGS, default='none',
                        help='none: residuals in N; load: residuals divided by Fz '
                        '(default: %(default)s)')
    solver.add_argument('--max-relative-sigma', type=finite(0.0, '', strict=True),
                        metavar='R', help='fit with a prior toward the start values of 1 '
                        'sigma R |start| (1 where the start is 0): a parameter the data '
                        'determine less well than that stays near its start and is '
                        'reported as weakly determined; combinations the data determine '
                        f'are fitted (default: {WEAK_RELATIVE_SIGMA:g} with --reference '
                        f'{OBSERVED}, else off)')
    solver.add_argument('--max-evaluations', type=int, default=None, metavar='N',
                        help='most model evaluations (default: 100 per free parameter)')
    output = parser.add_argument_group('output')
    output.add_argument('--output', '-o', required=True, metavar='FILE.yaml',
                        help='params YAML to write (for tire_force_node --params-file)')
    output.add_argument('--node-name', default=DEFAULT_NODE_NAME, metavar='NAME',
                        help='node name key of the params YAML (default: %(default)s)')
    output.add_argument('--load-bands', type=_numbers, metavar='EDGES',
                        help='load band edges, N (default: one band per load when there '
                        'are few, else quartiles)')
    output.add_argument('--baseline', action='append', default=[], metavar='MODEL',
                        help='also report this model (name or params YAML); repeatable')
    output.add_argument('--report', metavar='FILE.md', help='also write the report here')
    output.add_argument('--plot', metavar='FILE.png', help='write a plot of the fit here')
    return parser


def _progress(done: int, total: int, name: str, what: str) -> None:
    print(f'{PROG}: [{done}/{total}] {name}: {what}', file=sys.stderr, flush=True)


def load_data(args: argparse.Namespace,
              failures: Optional[List[BagFailure]] = None) -> FitData:
    """
    Return the samples the arguments name.

    Bags that cannot be read are added to ``failures`` and the others used (None: any
    such bag is an error).
    """
    if args.csv:
        return read_csv(args.csv)
    window = window_of(args)
    if args.bag and args.reference == OBSERVED:
        try:
            config, _ = config_from_params_file(args.params_file)
        except ParamsFileError as error:
            raise FitDataError(str(error)) from None
        return read_observed_bags(args.bag, config, args.namespace, args.joint_states,
                                  args.speed, args.load_timeout, args.velocity_timeout,
                                  window, args.workers, args.scheduler, failures,
                                  _progress if len(args.bag) > 1 else None, args.min_speed)
    if args.bag:
        return read_bags(args.bag, args.namespace, args.wheels, args.speed,
                         args.load_timeout, args.velocity_timeout, window, args.workers,
                         args.scheduler, failures,
                         _progress if len(args.bag) > 1 else None)
    if window is not None:
        raise FitError('--from and --until cut bags (--bag) in time')
    label, model = reference_model(args.reference)
    if args.reference_set:
        model = with_settings(model, args.reference_set, '--reference-set')
        label += ' with ' + ', '.join(args.reference_set)
    return reference_sweep(model, label, args.sweep, args.loads, args.points, args.speed)


def check_sources(args: argparse.Namespace) -> None:
    """Raise ``FitError`` unless the arguments name exactly one data source."""
    if not (args.csv or args.bag or args.reference):
        raise FitError('name the data: --csv FILE, --bag BAG or --reference MODEL')
    if args.csv and args.reference:
        raise FitError('--reference and --csv are two data sources: give one')
    if args.bag and args.reference not in (None, MEASURED, OBSERVED):
        raise FitError(f'with --bag, --reference is {MEASURED} or {OBSERVED}, got '
                       f'{args.reference!r}')
    if args.reference == OBSERVED and not args.bag:
        raise FitError(f'--reference {OBSERVED} fits the forces observed in bags: give --bag')
    if args.reference == OBSERVED and not args.params_file:
        raise FitError(f'--reference {OBSERVED} needs --params-file CAR.yaml: the estimator '
                       'parameters the bags were estimated with (geometry, mass, yaw inertia)')
    if args.reference == OBSERVED and args.weighting != 'none':
        raise FitError(f'--reference {OBSERVED}: an axle force has no one wheel load; '
                       '--weighting load is for per-wheel forces')
    if args.params_file and args.reference != OBSERVED:
        raise FitError(f'--params-file is for --reference {OBSERVED}')
    if (args.score_from is not None or args.score_until is not None) and not args.bag:
        raise FitError('--score-from and --score-until score a window of bags: give --bag')
    if args.per_axle and args.reference != OBSERVED:
        raise FitError(f'--per-axle fits the axle forces observed in bags: give --bag and '
                       f'--reference {OBSERVED}')


def with_settings(model: TireModel, items: Sequence[str], option: str) -> TireModel:
    """Return ``model`` with the ``NAME=VALUE`` items of ``option`` applied (validated)."""
    specs = {spec.name: spec for spec in model.PARAMETERS}
    changes: Dict[str, Any] = {}
    for item in items:
        name, sep, text = item.partition('=')
        name = name.strip()
        if not sep or name not in specs:
            raise FitError(f'{option} {item!r}: expected NAME=VALUE with NAME a parameter '
                           f'of {model.NAME}: {", ".join(specs)}')
        if specs[name].kind == 'string':
            changes[name] = text.strip()
        else:
            try:
                changes[name] = float(text)
            except ValueError:
                raise FitError(f'{option} {item!r}: {name} needs a number') from None
    return model.with_parameters(**changes)


def start_model(args: argparse.Namespace) -> TireModel:
    """Return the model to start from: defaults, or --start, then every --set."""
    if args.start_file:  # (args.start is --from's)
        name, model = model_from_params_file(args.start_file)
        if name != args.model:
            raise FitError(f'{args.start_file}: holds model {name!r}, not {args.model!r}')
    else:
        model = make_model(args.model)
    return with_settings(model, args.set, '--set')


def run(args: argparse.Namespace, failures: Optional[List[BagFailure]] = None
        ) -> Tuple[FitResult, str]:
    """
    Fit as the arguments say and write the outputs; return (result, report text).

    ``failures``: as for ``load_data``.
    """
    check_sources(args)
    model = start_model(args)   # a bad --set fails before the bags are read
    data = load_data(args, failures)
    observed = isinstance(data, ObservedFitData)
    free_names, fixed, given = args.free, args.fix, parse_bounds(args.bounds)
    if args.per_axle:
        model = AxleModels(model, model)
        free_names = None if free_names is None else axle_names(free_names)
        fixed, given = axle_names(fixed), axle_bounds(given)
    free, notes = choose_free(model, data, free_names, fixed)
    bounds = resolve_bounds(model, free, given)
    settings = FitSettings(loss=args.loss, f_scale=args.f_scale, weighting=args.weighting,
                           max_evaluations=args.max_evaluations)
    limit = args.max_relative_sigma
    if limit is None and observed:
        limit = WEAK_RELATIVE_SIGMA
    result = fit(model, data, free, bounds, settings, notes) if limit is None \
        else fit_regularised(model, data, free, bounds, settings, notes, limit)
    baselines = [reference_model(spec) for spec in args.baseline]
    if observed:
        report = observed_fit_report(result, data, baselines)
    else:
        report = fit_report(result, data, load_bands(data.normal_load, args.load_bands),
                            baselines)
    held_out = held_out_data(args)
    if held_out is not None:
        report += '\n' + holdout_section(held_out, scored_models(result, baselines),
                                         args.load_bands)
    weak = ''.join(f'\nweakly determined: {name} ({why})'
                   for name, why in result.weak)
    comment = (f'{args.model} fitted by {PROG} to the {data.source}\n'
               f'free: {", ".join(result.free)}\n'
               f'RMS residual {result.rms_start:.4g} -> {result.rms:.4g} '
               f'({settings.describe()}){weak}')
    # The params file first: it is renamed last, so it exists only when the others do.
    if args.per_axle:  # the shared set at the start, each axle's fitted values its own
        shared = result.start.front.parameters
        overrides = axle_overrides(result.fitted, result.free)
        comment += '\none parameter set per axle: front_axle.* and rear_axle.* overrides'
    else:
        shared, overrides = result.fitted.parameters, None
    sides = mounting_overrides(data, result.fitted) if observed else {}
    if sides:  # the node evaluates each wheel as the fit did: right tyres mirrored
        overrides = {**(overrides or {}), **sides}
        comment += '\neach wheel mounted on its side, as fitted: W.MODEL.tyre_side overrides'
    outputs: List[Output] = [('params file', args.output, lambda path: write_params_file(
        path, args.model, shared, args.node_name, comment=comment, overrides=overrides))]
    if args.report:
        outputs.append(('report', args.report, lambda path: write_text(path, report)))
    if args.plot:
        models = baselines + [(f'{args.model} (start)', result.start),
                              (f'{args.model} (fitted)', result.fitted)]
        plot = plot_observed if observed else plot_fit
        outputs.append(('plot', args.plot, lambda path: plot(
            data, models, path, f'{args.model} fitted to the {data.source}')))
    write_all(outputs)
    return result, report


def held_out_data(args: argparse.Namespace) -> Optional[FitData]:
    """Return the data of ``--score-from``/``--score-until`` (None without them)."""
    if args.score_from is None and args.score_until is None:
        return None
    scored = copy.copy(args)
    scored.start, scored.until = args.score_from or 0.0, args.score_until
    return load_data(scored)


def scored_models(result: FitResult, baselines: Sequence[Tuple[str, TireModel]] = ()
                  ) -> List[Tuple[str, TireModel]]:
    """Return the models a fit's report sets side by side: baselines, start, fitted."""
    name = result.start.NAME
    return list(baselines) + [(f'{name} (start)', result.start),
                              (f'{name} (fitted)', result.fitted)]


def write_all(outputs: Sequence[Output]) -> None:
    """
    Write every output or none of them.

    Each writer writes its file into a staging folder beside its target; only when all
    have succeeded are the files renamed to their targets, the first output last. On a
    failure the staging folders and the folders made for the targets are removed, and an
    ``OutputError`` names the target the user gave.
    """
    made = sorted({folder for _, target, _ in outputs for folder in _missing_folders(target)},
                  key=lambda folder: len(folder.parts), reverse=True)
    staged: List[Tuple[str, Path, Path]] = []   # (what, staging folder, target)
    try:
        for what, target, write in outputs:
            path = Path(target)
            try:
                if path.is_dir():
                    raise OutputError('it is a folder')
                path.parent.mkdir(parents=True, exist_ok=True)
                folder = Path(tempfile.mkdtemp(prefix=f'.{path.name}.', suffix='.tmp',
                                               dir=path.parent))
                staged.append((what, folder, path))
                write(folder / path.name)   # the target's name: writers go by its suffix
            except OSError as error:
                raise OutputError(f'cannot write the {what} {target}: '
                                  f'{_reason(error, path)}') from None
        for what, folder, path in reversed(staged):
            try:
                os.replace(folder / path.name, path)
            except OSError as error:
                raise OutputError(f'cannot write the {what} {path}: '
                                  f'{_reason(error, path)}') from None
    except BaseException:
        for _, folder, _ in staged:
            shutil.rmtree(folder, ignore_errors=True)
        for folder in made:   # deepest first; one that holds a file stays
            with contextlib.suppress(OSError):
                folder.rmdir()
        raise
    for _, folder, _ in staged:
        folder.rmdir()


def _missing_folders(target: str) -> List[Path]:
    """Return the folders above ``target`` that do not exist yet, nearest first."""
    missing = []
    for folder in Path(target).parents:
        if folder.exists():
            break
        missing.append(folder)
    return missing


def _reason(error: OSError, target: Path) -> str:
    """Return why ``error`` happened; name its file only if that is a folder above ``target``."""
    reason = error.strerror or str(error)
    if error.filename is not None and Path(error.filename) in target.parents:
        return f'{reason}: {error.filename}'
    return reason


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the tool; return the process exit code (0 ok, 1 failed, 2 bad usage)."""
    args = build_parser().parse_args(argv)
    failures: List[BagFailure] = []
    try:
        _, report = run(args, failures)
    except (BagError, ToolError, FitError, FitDataError, ValueError, OSError) as error:
        print(f'{PROG}: error: {error}', file=sys.stderr)
        return 1
    print(report)
    print(f'wrote {args.output}', file=sys.stderr)
    for failure in failures:
        print(f'{PROG}: error: {failure.error}', file=sys.stderr)
    if failures:
        print(f'{PROG}: error: {len(failures)} of {len(args.bag)} bags failed and were left '
              'out of the fit (listed above and in the report notes)', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
