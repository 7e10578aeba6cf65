"""
A wheel's or axle's parameter override set at runtime, before the node has declared it.

The node declares an override (``rear_left.mf61.tir_file``) only where one is given, so
``ros2 param set`` of a new one finds no parameter. The parameter services hand such a set
here: the whole set is first checked against the node's state as one change (nothing is
declared or set when any value is refused: one line names it), then its declared
parameters are set atomically and the new overrides declared with their values. The node's
single-threaded executor answers no message in between, so a message sees the state before
or the state after, never half of it.
"""

from __future__ import annotations

from typing import Callable, List, Optional

from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter
from tire_force_node.common.text import one_line
from tire_force_node.node.parameters import NodeState, ParameterTable

#: Returns the descriptor of a new (undeclared) override, or None for any other name.
Declarable = Callable[[str], Optional[ParameterDescriptor]]


def set_with_new_overrides(node: Node, table: ParameterTable, state: NodeState,
                           declarable: Declarable, parameters: List[Parameter]
                           ) -> Optional[SetParametersResult]:
    """
    Set ``parameters`` holding a new override, all or nothing; None when none is new.

    A new override given no value (``ros2 param delete`` of an unset one) is left to rclpy
    (not declared).
    """
    new = [(p, declarable(p.name)) for p in parameters
           if p.type_ != Parameter.Type.NOT_SET]
    new = [(p, descriptor) for p, descriptor in new if descriptor is not None]
    if not new:
        return None
    changes = {p.name: p.value for p in parameters if table.manages(p.name)}
    try:
        table.update(state, changes)  # a dry run: the node's callbacks check it again
    except ValueError as error:
        return SetParametersResult(successful=False, reason=one_line(str(error)))
    names = {p.name for p, _ in new}
    rest = [p for p in parameters if p.name not in names]
    if rest:
        result = node.set_parameters_atomically(rest)
        if not result.successful:
            return result
    try:
        node.declare_parameters('', [(p.name, p.value, d) for p, d in new])
    except ParameterException as error:  # refused by rclpy's own checks
        return SetParametersResult(successful=False, reason=one_line(str(error)))
    return SetParametersResult(successful=True)
