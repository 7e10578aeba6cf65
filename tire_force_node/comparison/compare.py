"""
``tire_force_compare``: evaluate every tire model on recorded inputs and compare them.

Reads one or more bags (the node's input topics per wheel), evaluates each model (and each
``--variant``, a parameter file as the node loads it) on every sample, and compares them
with a reference: a model (default ``magic_formula``), ``measured`` (the ``W/measured_force``
topic), ``recorded`` (the node's ``W/force`` outputs) or ``observed`` (the forces observed
from the car's motion by ``tire_force_estimate``: per axle and model the lateral force and
the accelerations it predicts, :mod:`tire_force_node.comparison.observed_compare`; needs
``--params-file``, the car). Writes ``report.md``,
``metrics.csv``, ``fleet.csv``, ``metrics.json`` and PNG plots into ``--out``. When a bag
holds the node's outputs, they are checked against the offline evaluation of the model that
was active. Several bags run in ``--workers`` processes or on a Dask cluster
(``--scheduler``); each bag's finished tables wait in ``OUT.partial/`` until the report is
written, so a re-run after an interruption or a failed bag redoes only what is missing.
Needs no ROS installation (no rclpy).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, replace
from pathlib import Path
import sys
from typing import Any, Dict, List, Optional, Sequence, Tuple

from tire_force_node.bag import topics
from tire_force_node.bag.errors import (BagError, fail, interrupted, sigterm_as_interrupt,
                                        ToolError, warn)
from tire_force_node.bag.options import (add_window_options, finite, fleet_options, namespace,
                                         ToolParser, wheel_list, window_of)
from tire_force_node.bag.store import atomic_directory, BagReader, check_output_dir
from tire_force_node.common.param_file import (model_from_params_file,
                                               overrides_from_params_file, ParamsFileError)
from tire_force_node.common.wheel_parameters import wheel_models_from_values
from tire_force_node.comparison import bag_comparison as comparing
from tire_force_node.comparison import observed_compare as observing
from tire_force_node.comparison.fleet import BagFailure, Part, ResultCache, run_each
from tire_force_node.comparison.model_spec import built, model_spec, ModelSpec
from tire_force_node.comparison.observed_bag import add_car_options, check_car, ObservedBagTask
from tire_force_node.comparison.observed_report import write_observed_report
from tire_force_node.comparison.report import write_report
from tire_force_node.comparison.summary import BagResult, merge_parts, merge_results
from tire_force_node.estimation.params_file import config_from_params_file
from tire_force_node.models import make_model, MODEL_NAMES, TireModel

TOOL = 'tire_force_compare'
#: Messages from which a bag is worth splitting into wheel parts (~1 s of work per part).
SPLIT_MESSAGES = 400_000


def parse_args(argv: Optional[Sequence[str]]) -> argparse.Namespace:
    """Parse the command line."""
    parser = ToolParser(prog=TOOL, description=__doc__.strip().split('\n')[0].split(': ', 1)[1])
    parser.add_argument('bags', nargs='+', type=Path, metavar='BAG',
                        help='bag directories (or .db3/.mcap files); several give one '
                        'combined report')
    parser.add_argument('--out', type=Path, required=True,
                        help='report folder (created; a previous report there is replaced)')
    parser.add_argument('--reference', default='magic_formula',
                        help='a model name or --variant label, "measured", "recorded" or '
                        '"observed" (the axle forces observed from the car\'s motion in a '
                        'bag of tire_force_estimate; needs --params-file) (default '
                        'magic_formula)')
    add_car_options(parser)
    parser.add_argument('--with-measured', action='store_true',
                        help="observed: also set the bags' W/measured_force (four wheels) "
                        'against the observed forces, as if a model: how well the '
                        'observation recovers measured (or simulated true) forces')
    parser.add_argument('--models', default=','.join(MODEL_NAMES),
                        help='comma-separated models to compare (default: all)')
    parser.add_argument('--variant', action='append', default=[], metavar='LABEL=PARAMS',
                        help='also compare the model of a node parameter file (as written '
                        'by tire_force_fit); repeatable')
    parser.add_argument('--namespace', type=namespace, default='',
                        help='topic namespace, e.g. /car (default: none)')
    parser.add_argument('--wheels', type=wheel_list,
                        help='comma-separated wheels (default: every W with a W/slip topic)')
    # The node's own ranges (node.parameters.SETTINGS): finite, >= 0.
    parser.add_argument('--speed', type=finite(0.0, 'm/s'),
                        help="the node's speed parameter, m/s, for wheels without W/velocity "
                        f'(default {comparing.DEFAULT_SPEED:g}); a bag made by '
                        "tire_force_replay records the node's own, which is used instead "
                        '(with a warning when it differs)')
    parser.add_argument('--load-timeout', type=finite(0.0, 's'),
                        help="the node's load_timeout, s (default "
                        f'{comparing.DEFAULT_LOAD_TIMEOUT:g}); a replayed bag records the '
                        "node's own, used instead as for --speed")
    parser.add_argument('--velocity-timeout', type=finite(0.0, 's'),
                        help="the node's velocity_timeout, s: an older W/velocity gives "
                        f'the --speed (default {comparing.DEFAULT_VELOCITY_TIMEOUT:g}); a '
                        "replayed bag records the node's own, used instead as for --speed")
    parser.add_argument('--no-fast', action='store_true',
                        help='decode every message with the generic deserializer')
    add_window_options(parser)
    fleet_options(parser, 'bags compared at once', 'the workers must see the bag paths')
    parser.add_argument('--whole-bags', action='store_true',
                        help='compare each bag in one process, also when there are fewer '
                        "bags than --workers (by default a long bag's wheels are then split "
                        'over processes; whole, its models share the cores as threads: '
                        'slower, less memory)')
    parser.add_argument('--fresh', action='store_true',
                        help="ignore a previous run's finished bags in OUT.partial/")
    return parser.parse_args(argv)


#: A variant's wheel and axle overrides: ((``SCOPE.MODEL.PARAM``, value), ...).
Overrides = Tuple[Tuple[str, Any], ...]


def _variants(specs: Sequence[str]) -> Tuple[Dict[str, TireModel], Dict[str, Overrides]]:
    """Return each variant's shared model and its wheel and axle overrides, by label."""
    variants, overrides = {}, {}
    for spec in specs:
        label, sep, path = spec.partition('=')
        label = label.strip()
        if not sep or not label or not path:
            raise ToolError(f'--variant {spec!r}: expected LABEL=PATH.yaml')
        if label in variants or label in MODEL_NAMES or label in (
                comparing.MEASURED, comparing.RECORDED, observing.OBSERVED):
            raise ToolError(f'--variant {spec!r}: label {label!r} is taken; choose another')
        _, model = model_from_params_file(path)
        variants[label] = model
        found = overrides_from_params_file(path)
        if found:
            overrides[label] = tuple(sorted(found.items()))
    return variants, overrides


def choose_models(args: argparse.Namespace
                  ) -> Tuple[Dict[str, TireModel], Optional[TireModel], Dict[str, Overrides]]:
    """Return ({label: model} to compare, the reference model or None, the overrides)."""
    names = [n.strip() for n in args.models.split(',') if n.strip()]
    unknown = [n for n in names if n not in MODEL_NAMES]
    # --models '' with --with-measured: the measured forces alone against the observed ones.
    if unknown or not (names or args.with_measured):
        raise ToolError(f'--models: unknown {", ".join(unknown) or "(none given)"}; valid: '
                        f'{", ".join(MODEL_NAMES)}')
    candidates: Dict[str, TireModel] = {name: make_model(name) for name in names}
    variants, overrides = _variants(args.variant)
    candidates.update(variants)
    reference = args.reference
    if reference in (comparing.MEASURED, comparing.RECORDED, observing.OBSERVED):
        return candidates, None, overrides
    if reference in candidates:
        reference_model = candidates.pop(reference)
    elif reference in MODEL_NAMES:
        reference_model = make_model(reference)
    else:
        raise ToolError(f'--reference {reference!r}: not a model, a --variant label, '
                        f'{comparing.MEASURED!r}, {comparing.RECORDED!r} or '
                        f'{observing.OBSERVED!r}; models: '
                        f'{", ".join(MODEL_NAMES)}')
    if not candidates:
        raise ToolError('nothing to compare: every model is the reference')
    return candidates, reference_model, overrides


@dataclass(frozen=True)
class CompareTask:
    """One bag's comparison, as sent to a worker: the settings and the models' specs."""

    reference: str
    models: Tuple[Tuple[str, ModelSpec], ...]
    reference_model: Optional[ModelSpec]
    namespace: str = ''
    wheels: Optional[Tuple[str, ...]] = None
    speed: Optional[float] = None
    load_timeout: Optional[float] = None
    velocity_timeout: Optional[float] = None
    fast: bool = True
    window: Optional[comparing.Window] = None
    #: Threads evaluating a bag's models (the cores a bag has to itself; no result changes).
    threads: int = 1
    #: Draw a whole bag's time series in its work (else with the report's other figures).
    draw: bool = True
    #: Per label (or the reference's name) its variant's wheel and axle overrides.
    overrides: Tuple[Tuple[str, Overrides], ...] = ()

    def __call__(self, path: str, wheels: Optional[Tuple[str, ...]] = None) -> BagResult:
        """Read the bag ``path`` (only ``wheels``: a part of it) and return its tables."""
        whole = wheels is None
        bag = comparing.load_bag(Path(path), self.reference, self.namespace,
                                 self.wheels if whole else wheels, self.speed,
                                 self.load_timeout, self.fast, self.velocity_timeout,
                                 self.window, require_samples=whole)
        models = {label: built(spec) for label, spec in self.models}
        reference = built(self.reference_model) if self.reference_model else None
        shared = {**models, self.reference: reference}
        # Resolved as the node resolves them, over the bag's wheels (a whole bag's:
        # plan_parts keeps a bag with overrides whole).
        wheel_models = {label: wheel_models_from_values(
            {**{f'{shared[label].NAME}.{k}': v for k, v in shared[label].parameters.items()},
             **dict(found)}, shared[label].NAME, bag.wheels, shared[label])
            for label, found in self.overrides if shared.get(label) is not None}
        return comparing.summarize(bag, models, self.reference, reference,
                                   draw=whole and self.draw,
                                   threads=self.threads, wheel_models=wheel_models)


def plan_parts(paths: Sequence[str], args: argparse.Namespace,
               keep_whole: bool = False) -> List[List[Part]]:
    """
    Return the work per bag: one part, or parts of its wheels (``keep_whole``: one part).

    Split when there are fewer bags than --workers (unless ``--whole-bags``), so one long
    bag (``SPLIT_MESSAGES`` or more) still reads and evaluates on every core of this
    machine; the parts' tables merge into exactly the bag's own (``summary.merge_parts``).
    Each part's process holds its own interpreter and part of the bag.
    """
    per_bag = args.workers // len(paths)
    # A window is cut from the bag's first sample: the whole bag's, never a part's.
    if args.scheduler is not None or per_bag < 2 or args.whole_bags or \
            window_of(args) is not None or keep_whole:
        return [[(path, None)] for path in paths]
    plan: List[List[Part]] = []
    for path in paths:
        try:
            with BagReader(path) as bag:
                wheels = args.wheels or topics.wheels_in(list(bag.topics), args.namespace) \
                    or list(topics.DEFAULT_WHEELS)
                if sum(bag.counts.values()) < SPLIT_MESSAGES:
                    wheels = []
        except BagError:
            wheels = []  # the bag's own work reports it
        count = min(per_bag, len(wheels))
        # Runs of neighbouring wheels, so the parts put together keep the wheels' order.
        plan.append([(path, tuple(wheels[i * len(wheels) // count:
                                         (i + 1) * len(wheels) // count]))
                     for i in range(count)] if count > 1 else [(path, None)])
    return plan


def whole_bag(group: Sequence[Any]) -> Any:
    """Return a bag's result from its parts' (merged, figure left to draw) or a failure."""
    failures = [o for o in group if isinstance(o, BagFailure)]
    if failures or len(group) == 1:
        return failures[0] if failures else group[0]
    result = merge_parts(group)
    if not result.samples:
        return BagFailure(result.path, str(BagError(
            result.path, f'{comparing.NO_SAMPLES} (see --load-timeout)')))
    return result


def _progress(done: int, total: int, path: str, what: str) -> None:
    print(f'{TOOL}: [{done}/{total}] {Path(path).name}: {what}', file=sys.stderr, flush=True)


def check_options(args: argparse.Namespace) -> None:
    """Raise ``ToolError`` for options that do not go with ``--reference``."""
    observed = args.reference == observing.OBSERVED
    for given, option in ((args.params_file, '--params-file'),
                          (args.with_measured, '--with-measured'),
                          (args.joint_states != '/joint_states', '--joint-states')):
        if given and not observed:
            raise ToolError(f'{option} is for --reference {observing.OBSERVED}')
    if observed and not args.params_file:
        raise ToolError(f'--reference {observing.OBSERVED} needs --params-file CAR.yaml: the '
                        'estimator parameters the bags were estimated with (geometry, mass, '
                        'yaw inertia)')
    if observed and args.wheels:
        raise ToolError(f'--reference {observing.OBSERVED} compares the four wheels of the '
                        '--params-file; --wheels does not apply')


def _prepare_out(out: Path) -> None:
    """Check that ``out`` may be (re)written: absent, empty or a previous report."""
    if out.exists() and out.is_dir() and not any(out.iterdir()):
        out.rmdir()  # an empty folder: nothing to keep
    check_output_dir(out, True, 'report.md', 'a comparison report')


def _split(outcomes: Sequence[Any]) -> Tuple[List[Any], List[Tuple[str, str]]]:
    """Return the bags' results and (path, error) of the failed; raise if all failed."""
    failed = [(o.path, o.error) for o in outcomes if isinstance(o, BagFailure)]
    results = [o for o in outcomes if not isinstance(o, BagFailure)]
    if not results:
        raise ToolError('; '.join(error for _, error in failed) if len(failed) == 1 else
                        f'every bag failed ({len(failed)}): ' +
                        '; '.join(error for _, error in failed))
    return results, failed


def run_observed(args: argparse.Namespace, models: Dict[str, TireModel],
                 overrides: Dict[str, Overrides]
                 ) -> Tuple[observing.ObservedSummary, List[Path]]:
    """Run the comparison against the observed forces; return it and the files written."""
    window = window_of(args)
    config, _ = config_from_params_file(args.params_file)
    try:
        check_car(config, f'--reference {observing.OBSERVED}')
    except ValueError as error:
        raise ToolError(str(error)) from None
    _prepare_out(args.out)
    reader = ObservedBagTask(config, args.namespace, args.joint_states, args.speed,
                             args.load_timeout, args.velocity_timeout, window, not args.no_fast)
    car = observing.Car(float(config.mass), float(config['vehicle.yaw_inertia']),
                        0.5 * config['vehicle.air_density'] * config['vehicle.drag_area'])
    task = observing.ObservedCompareTask(
        reader, tuple((label, model_spec(m)) for label, m in models.items()), car,
        args.with_measured, overrides=tuple(sorted(overrides.items())))
    cache = ResultCache(args.out.with_name(args.out.name + '.partial'), task)
    if args.fresh:
        cache.remove()
    paths = [str(path) for path in args.bags]
    if args.scheduler is None and args.workers > len(paths):
        # Keyed before: the threads change no table. Fewer bags than cores: each bag's
        # models share the idle ones.
        task = replace(task, threads=args.workers // len(paths))
    results, failed = _split(run_each(task, [(path, None) for path in paths], args.workers,
                                      args.scheduler, cache,
                                      _progress if len(paths) > 1 else None))
    try:
        summary = observing.merge_observed(results, float(config.mass), failed, window)
    except ToolError:
        cache.remove()  # refused input: nothing to resume
        raise
    for note in summary.notes:
        warn(TOOL, note)
    with atomic_directory(args.out) as staging:
        written = write_observed_report(summary, staging)
    if not failed:
        cache.remove()
    return summary, [args.out / path.name for path in written]


def run(args: argparse.Namespace) -> Tuple[Any, List[Path]]:
    """Run the comparison described by ``args``; return it and the files written."""
    check_options(args)
    models, reference_model, overrides = choose_models(args)
    if args.reference == observing.OBSERVED:
        return run_observed(args, models, overrides)
    window = window_of(args)
    out = args.out
    _prepare_out(out)
    task = CompareTask(args.reference,
                       tuple((label, model_spec(m)) for label, m in models.items()),
                       model_spec(reference_model) if reference_model else None,
                       args.namespace,
                       tuple(args.wheels) if args.wheels else None, args.speed,
                       args.load_timeout, args.velocity_timeout, not args.no_fast, window,
                       overrides=tuple(sorted(overrides.items())))
    # Keyed before the threads and drawing are set: they change no table, so a run with
    # other --workers reuses it.
    cache = ResultCache(out.with_name(out.name + '.partial'), task)
    if args.fresh:
        cache.remove()
    paths = [str(path) for path in args.bags]
    plan = plan_parts(paths, args, keep_whole=bool(overrides))  # an axle needs its wheels
    count = sum(len(parts) for parts in plan)
    if args.scheduler is None and (args.workers == 1 or count == 1):
        # The work runs in this process: its figure is drawn beside the report's others.
        task = replace(task, draw=False)
    if args.scheduler is None and args.workers > count:
        # Fewer parts than cores: each part's models share the idle ones.
        task = replace(task, threads=args.workers // count)
    done = iter(run_each(task, [part for parts in plan for part in parts], args.workers,
                         args.scheduler, cache, _progress if len(paths) > 1 else None))
    results, failed = _split([whole_bag([next(done) for _ in parts]) for parts in plan])
    summary = merge_results(results, failed, window)
    for note in summary.notes:
        warn(TOOL, note)
    curves = dict(models)
    if reference_model is not None:
        curves = {f'{args.reference} (reference)': reference_model, **curves}
    with atomic_directory(out) as staging:
        written = write_report(summary, curves, staging, args.workers)
    if not failed:
        cache.remove()  # the report holds everything now
    return summary, [out / path.name for path in written]


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the tool; return the process exit code (1 if any bag failed)."""
    args = parse_args(argv)
    try:
        with sigterm_as_interrupt():
            summary, written = run(args)
    except (BagError, ToolError, ParamsFileError, OSError, ValueError) as error:
        return fail(TOOL, error)
    except KeyboardInterrupt:  # the staged report is removed on the way out
        return interrupted(TOOL)
    for check in summary.recorded_checks:
        print(f'{Path(check["bag"]).name} {check["wheel"]}: {check["compared"]} node outputs '
              f'against {", ".join(check["models"])}: largest difference '
              f'{check["max_difference"]:.3g}')
    print(f'report: {written[0]}')
    print(f'metrics: {written[1]} {written[2]} {written[3]}')
    print('plots: ' + ' '.join(str(p) for p in written[4:]))
    for bag, error in summary.failed:
        fail(TOOL, ToolError(error))
    if summary.failed:
        return fail(TOOL, ToolError(
            f'{len(summary.failed)} of {len(summary.failed) + len(summary.bags)} bags failed '
            f"(listed above and in the report's Failed bags); the report covers the other "
            f'{len(summary.bags)}; their results wait in '
            f'{args.out.with_name(args.out.name + ".partial")}, so a re-run redoes only the '
            'failed ones'))
    return 0


if __name__ == '__main__':
    sys.exit(main())
