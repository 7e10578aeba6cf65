"""
The estimator node's ROS parameters: descriptors from the estimation room's specs.

Every :class:`tire_force_node.estimation.parameters.Spec` becomes a declared parameter with
a ``ParameterDescriptor`` (description with unit and allowed values, a floating-point or
integer range where the spec has finite ends). Validation stays in the estimation room:
:func:`tire_force_node.estimation.build_config` checks a whole set, so the node and the
offline tool accept exactly the same values.
"""

from __future__ import annotations

import math
import sys

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from tire_force_node.estimation.parameters import Spec

_FLOAT_MAX = sys.float_info.max


def descriptor(spec: Spec) -> ParameterDescriptor:
    """Return the descriptor of ``spec``: its meaning, unit and allowed values."""
    allowed = spec.range_text()
    parts = [spec.description] + ([f'unit: {spec.unit}'] if spec.unit else []) + \
        [f'allowed: {allowed}']
    result = ParameterDescriptor(description='; '.join(parts), additional_constraints=allowed,
                                 read_only=spec.read_only)
    finite = math.isfinite(spec.minimum) or math.isfinite(spec.maximum)
    if spec.kind == 'float' and finite:
        result.floating_point_range = [FloatingPointRange(
            from_value=spec.minimum if math.isfinite(spec.minimum) else -_FLOAT_MAX,
            to_value=spec.maximum if math.isfinite(spec.maximum) else _FLOAT_MAX, step=0.0)]
    elif spec.kind == 'int' and spec.choices:
        # -1 and 1 only: the step between them (rclpy checks from_value + n * step).
        low, high = min(spec.choices), max(spec.choices)
        result.integer_range = [IntegerRange(from_value=low, to_value=high,
                                             step=(high - low) if len(spec.choices) == 2 else 1)]
    return result
