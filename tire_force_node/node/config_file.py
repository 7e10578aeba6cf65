r"""
Render ``config/tire_force_node.yaml`` and ``docs/node_parameters.md`` from the parameter specs.

Both list every node parameter at its default with its meaning, unit and range, generated
from the same specs the node declares its parameters from
(:class:`tire_force_node.node.parameters.ParameterTable`), so they stay complete when a model
is added. Regenerate them with::

    python -m tire_force_node.node.write_reference config/tire_force_node.yaml --markdown \
        docs/node_parameters.md
"""

from __future__ import annotations

import math
import textwrap
from typing import Any, Dict, Iterable, List, Sequence, Tuple

from rcl_interfaces.msg import ParameterDescriptor
from tire_force_node.node.parameters import DEFAULT_WHEELS, ParameterTable
import yaml

REGENERATE = ('python -m tire_force_node.node.write_reference config/tire_force_node.yaml '
              '--markdown docs/node_parameters.md')
HEADER = f"""\
# Parameters of tire_force_node, each at its default, with its meaning, unit and range.
# Generated from the parameter specs by
#   {REGENERATE}
# Start the node with it:
#   tire_force_node --ros-args --params-file config/tire_force_node.yaml
# Floating-point values need a decimal point (1.0, not 1): ROS parameters are typed.
# A wheel W or an axle (front_axle, rear_axle: four wheels) may override any model parameter
#   for itself: W.MODEL.PARAM, e.g. rear_left.mf61.tir_file (wheel beats axle beats shared).
"""
#: rclpy's own parameter, listed so the file holds every parameter a user sets.
USE_SIM_TIME = ('use_sim_time', False, ParameterDescriptor(
    description='Use /clock (simulation or bag time) instead of the system clock: '
                'diagnostics stamps and period, arrival times of unstamped messages'))
WIDTH = 99


def scalar(value: Any) -> str:
    """Return a value as YAML text that ROS reads back with the same type."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f'no YAML for the non-finite default {value!r}')
        text = repr(value)
        mantissa, _, exponent = text.partition('e')
        # 1e-05 is a string in YAML 1.1; 1.0e-05 is a float everywhere.
        return (mantissa if '.' in mantissa else mantissa + '.0') + (
            f'e{exponent}' if exponent else '')
    if isinstance(value, str):
        return yaml.safe_dump(value, default_flow_style=True, width=1000).split('\n')[0]
    if isinstance(value, (list, tuple)):
        return '[' + ', '.join(scalar(v) for v in value) + ']'
    raise TypeError(f'no YAML for {value!r}')


def _comment(text: str, indent: str) -> List[str]:
    return textwrap.wrap(text, width=WIDTH, initial_indent=indent + '# ',
                         subsequent_indent=indent + '#   ')


def section(node_key: str, entries: Iterable[Tuple[str, Any, ParameterDescriptor]],
            flat: bool = False) -> List[str]:
    """
    Return the YAML lines of one node's section: ``node_key:``, ``ros__parameters:``.

    ``entries`` are (dotted name, default, descriptor); each value is preceded by its
    description as a comment, and dotted names are nested one level (``group: leaf:``),
    or with ``flat`` written as they are (``group.leaf:``, which every ROS parser reads
    as the same name and no merge of two sections' groups can drop).
    """
    top: List[tuple] = []
    groups: Dict[str, List[tuple]] = {}
    for name, default, descriptor in entries:
        group, dot, leaf = name.partition('.')
        if dot and not flat:
            groups.setdefault(group, []).append((leaf, default, descriptor))
        else:
            top.append((name, default, descriptor))
    lines = [f'{node_key}:', '  ros__parameters:']
    for name, default, descriptor in top:
        lines += _comment(descriptor.description, '    ')
        lines.append(f'    {name}: {scalar(default)}')
    for group, grouped in groups.items():
        lines.append(f'    {group}:')
        for name, default, descriptor in grouped:
            lines += _comment(descriptor.description, '      ')
            lines.append(f'      {name}: {scalar(default)}')
    return lines


def render(wheels: Sequence[str] = DEFAULT_WHEELS) -> str:
    """Return the YAML text of every parameter of a node with ``wheels``."""
    entries = [USE_SIM_TIME, *ParameterTable(wheels).declarations()]
    return '\n'.join([HEADER.rstrip('\n'), *section('/**', entries)]) + '\n'


def _type_name(value: Any) -> str:
    if isinstance(value, bool):
        return 'bool'
    if isinstance(value, int):
        return 'integer'
    if isinstance(value, float):
        return 'double'
    return 'string[]' if isinstance(value, (list, tuple)) else 'string'


def render_markdown(wheels: Sequence[str] = DEFAULT_WHEELS) -> str:
    """Return the Markdown reference table of every parameter of a node with ``wheels``."""
    rows = (USE_SIM_TIME, *ParameterTable(wheels).declarations())
    lines = ['# tire_force_node parameters', '',
             f'Generated from the parameter specs by `{REGENERATE}`; a test fails when this page',
             "or `config/tire_force_node.yaml` is stale. Each row is also the parameter's",
             '`ParameterDescriptor` (`ros2 param describe`). Wheel parameters are shown for the',
             'default wheels.', '',
             'Any model parameter `MODEL.PARAM` below may also be given for one wheel W',
             '(`W.MODEL.PARAM`, e.g. `rear_left.mf61.tir_file`) or, with four wheels, for an',
             'axle (`front_axle.MODEL.PARAM`, `rear_axle.MODEL.PARAM`): the wheel takes its',
             "own value, else its axle's, else the shared one. Such an override exists only",
             'where it is given (params file, `-p`, `ros2 param set`); `ros2 param delete`',
             'removes it. See [the node page](node.md#per-wheel-and-per-axle-parameters).', '',
             *markdown_table(rows)]
    return '\n'.join(lines) + '\n'


def markdown_table(entries: Iterable[Tuple[str, Any, ParameterDescriptor]]) -> List[str]:
    """Return the Markdown table lines of (name, default, descriptor) entries."""
    lines = ['| parameter | type | default | at runtime | meaning, unit and allowed values |',
             '|---|---|---|---|---|']
    for name, default, descriptor in entries:
        runtime = 'read-only' if descriptor.read_only else 'yes'
        text = descriptor.description.replace('|', '\\|')
        lines.append(f'| `{name}` | {_type_name(default)} | `{scalar(default)}` | {runtime} '
                     f'| {text} |')
    return lines
