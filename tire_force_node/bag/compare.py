"""
``tire_force_compare``: evaluate every tire model on recorded inputs and compare them.

Reads one or more bags (the node's input topics per wheel), evaluates each model (and each
``--variant``, a parameter file as the node loads it) on every sample, and compares them
with a reference: a model (default ``magic_formula``), ``measured`` (the ``W/measured_force``
topic) or ``recorded`` (the node's ``W/force`` outputs). Writes ``report.md``,
``metrics.csv``, ``metrics.json`` and PNG plots into ``--out``. When a bag holds the node's
outputs, they are checked against the offline evaluation of the model that was active.
Needs no ROS installation (no rclpy).
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
from typing import Dict, List, Optional, Sequence, Tuple

from tire_force_node.bag import comparison as comparing
from tire_force_node.bag.errors import (BagError, fail, interrupted, sigterm_as_interrupt,
                                        ToolError, warn)
from tire_force_node.bag.options import (add_window_options, finite, namespace, ToolParser,
                                         wheel_list, window_of)
from tire_force_node.bag.report import write_report
from tire_force_node.bag.store import atomic_directory, check_output_dir
from tire_force_node.common.param_file import model_from_params_file, ParamsFileError
from tire_force_node.models import make_model, MODEL_NAMES, TireModel

TOOL = 'tire_force_compare'


def parse_args(argv: Optional[Sequence[str]]) -> argparse.Namespace:
    """Parse the command line."""
    parser = ToolParser(prog=TOOL, description=__doc__.strip().split('\n')[0].split(': ', 1)[1])
    parser.add_argument('bags', nargs='+', type=Path, metavar='BAG',
                        help='bag directories (or .db3/.mcap files); several give one '
                        'combined report')
    parser.add_argument('--out', type=Path, required=True,
                        help='report folder (created; a previous report there is replaced)')
    parser.add_argument('--reference', default='magic_formula',
                        help='a model name or --variant label, "measured" or "recorded" '
                        '(default magic_formula)')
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
    return parser.parse_args(argv)


def _variants(specs: Sequence[str]) -> Dict[str, TireModel]:
    variants = {}
    for spec in specs:
        label, sep, path = spec.partition('=')
        label = label.strip()
        if not sep or not label or not path:
            raise ToolError(f'--variant {spec!r}: expected LABEL=PATH.yaml')
        if label in variants or label in MODEL_NAMES or label in (comparing.MEASURED,
                                                                  comparing.RECORDED):
            raise ToolError(f'--variant {spec!r}: label {label!r} is taken; choose another')
        _, model = model_from_params_file(path)
        variants[label] = model
    return variants


def choose_models(args: argparse.Namespace) -> Tuple[Dict[str, TireModel], Optional[TireModel]]:
    """Return ({label: model} to compare, the reference model or None)."""
    names = [n.strip() for n in args.models.split(',') if n.strip()]
    unknown = [n for n in names if n not in MODEL_NAMES]
    if unknown or not names:
        raise ToolError(f'--models: unknown {", ".join(unknown) or "(none given)"}; valid: '
                        f'{", ".join(MODEL_NAMES)}')
    candidates: Dict[str, TireModel] = {name: make_model(name) for name in names}
    candidates.update(_variants(args.variant))
    reference = args.reference
    if reference in (comparing.MEASURED, comparing.RECORDED):
        return candidates, None
    if reference in candidates:
        reference_model = candidates.pop(reference)
    elif reference in MODEL_NAMES:
        reference_model = make_model(reference)
    else:
        raise ToolError(f'--reference {reference!r}: not a model, a --variant label, '
                        f'{comparing.MEASURED!r} or {comparing.RECORDED!r}; models: '
                        f'{", ".join(MODEL_NAMES)}')
    if not candidates:
        raise ToolError('nothing to compare: every model is the reference')
    return candidates, reference_model


def run(args: argparse.Namespace) -> Tuple[comparing.Comparison, List[Path]]:
    """Run the comparison described by ``args``; return it and the files written."""
    window = window_of(args)
    models, reference_model = choose_models(args)
    out = args.out
    if out.exists() and out.is_dir() and not any(out.iterdir()):
        out.rmdir()  # an empty folder: nothing to keep
    check_output_dir(out, True, 'report.md', 'a comparison report')
    bags = [comparing.load_bag(path, args.reference, args.namespace, args.wheels, args.speed,
                               args.load_timeout, not args.no_fast, args.velocity_timeout,
                               window)
            for path in args.bags]
    result = comparing.evaluate(bags, models, args.reference, reference_model, window)
    for note in result.notes:
        warn(TOOL, note)
    curves = dict(models)
    if reference_model is not None:
        curves = {f'{args.reference} (reference)': reference_model, **curves}
    with atomic_directory(out) as staging:
        written = write_report(result, curves, staging)
    return result, [out / path.name for path in written]


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the tool; return the process exit code."""
    args = parse_args(argv)
    try:
        with sigterm_as_interrupt():
            result, written = run(args)
    except (BagError, ToolError, ParamsFileError, OSError, ValueError) as error:
        return fail(TOOL, error)
    except KeyboardInterrupt:  # the staged report is removed on the way out
        return interrupted(TOOL)
    for check in result.recorded_checks:
        print(f'{Path(check["bag"]).name} {check["wheel"]}: {check["compared"]} node outputs '
              f'against {", ".join(check["models"])}: largest difference '
              f'{check["max_difference"]:.3g}')
    print(f'report: {written[0]}')
    print(f'metrics: {written[1]} {written[2]}')
    print('plots: ' + ' '.join(str(p) for p in written[3:]))
    return 0


if __name__ == '__main__':
    sys.exit(main())
