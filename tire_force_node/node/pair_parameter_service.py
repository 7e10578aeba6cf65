"""
The parameter services of a node of the pair, so that the pair's one file loads into either.

``ros2 param load /tire_slip_estimator vehicle_pair.yaml`` sends the parameters of EVERY
section of the file to the one node (rclpy's ``parameter_dict_from_yaml_file`` without
target nodes), and rclpy answers each of the partner's parameters with "parameter not
declared": dozens of failure lines that hide a real one. These services answer a parameter
that is not this node's but is one its partner declares with ``successful`` and the reason
``ignored: a parameter of /ns/tire_force_node, not of this node`` (nothing is set, no
parameter event), and a read-only parameter given its current value with ``unchanged
(read-only)``. Every other request is rclpy's own: a misspelt name still fails as "not
declared", a read-only one given a new value still fails, and the on-set callbacks
validate the rest. A force node's new wheel or axle override (not declared until it is
first given) is set through :mod:`tire_force_node.node.runtime_overrides`.
"""

from __future__ import annotations

from typing import Any, Callable, Collection, Iterator, List, Optional, Sequence

from rcl_interfaces.msg import SetParametersResult
from rclpy.exceptions import ParameterNotDeclaredException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_service import ParameterService
from tire_force_node.common.param_file import DEFAULT_NODE_NAME as FORCE_NODE
from tire_force_node.estimation.parameters import specs_for
from tire_force_node.estimation.params_file import NODE_NAME as ESTIMATOR
from tire_force_node.node.parameters import ParameterTable

#: Sets a list of parameters holding one to declare first and returns the result, or
#: returns None when the list holds none (then rclpy sets it as usual).
NewSetter = Callable[[List[Parameter]], Optional[SetParametersResult]]


def _plain(value: Any) -> Any:
    """Return ``value`` with sequences as lists, so a tuple and a list of it compare equal."""
    return list(value) if isinstance(value, (list, tuple)) or hasattr(value, 'tolist') \
        else value


class PairParameterService(ParameterService):
    """rclpy's parameter services, knowing the pair partner's parameter names."""

    def __init__(self, node: Node, partner: str, partner_names: Collection[str],
                 set_new: Optional[NewSetter] = None) -> None:
        """
        Create the six standard parameter services of ``node``.

        :param partner: the partner node's name (in the same namespace).
        :param partner_names: the parameters the partner declares (tested with ``in``).
        :param set_new: sets a list holding a parameter to declare first (else None).
        """
        self._partner = f'{node.get_namespace().rstrip("/")}/{partner}'
        self._partner_names = partner_names
        self._set_new = set_new or (lambda parameters: None)
        super().__init__(node)

    def _skip_reason(self, node: Node, parameter: Parameter) -> str:
        """Return why ``parameter`` is answered without setting it, or ``''``."""
        if not node.has_parameter(parameter.name):
            if parameter.name in self._partner_names:
                return f'ignored: a parameter of {self._partner}, not of this node'
            return ''
        if (node.describe_parameter(parameter.name).read_only
                and _plain(node.get_parameter(parameter.name).value)
                == _plain(parameter.value)):
            return 'unchanged (read-only)'
        return ''

    def _set_parameters_callback(self, request, response):
        node = self._get_node()
        for message in request.parameters:
            parameter = Parameter.from_parameter_msg(message)
            reason = self._skip_reason(node, parameter)
            if reason:
                response.results.append(SetParametersResult(successful=True, reason=reason))
                continue
            try:
                result = self._set_new([parameter]) or \
                    node.set_parameters_atomically([parameter])
            except ParameterNotDeclaredException as error:
                result = SetParametersResult(successful=False, reason=str(error))
            response.results.append(result)
        return response

    def _set_parameters_atomically_callback(self, request, response):
        node = self._get_node()
        parameters = [Parameter.from_parameter_msg(p) for p in request.parameters]
        skipped: List[str] = []
        kept = []
        for parameter in parameters:
            (skipped if self._skip_reason(node, parameter) else kept).append(parameter)
        note = (f"{len(skipped)} not set: the partner's or read-only and unchanged"
                if skipped else '')
        if not kept:
            response.result = SetParametersResult(successful=True, reason=note)
            return response
        try:
            response.result = self._set_new(kept) or node.set_parameters_atomically(kept)
        except ParameterNotDeclaredException as error:
            response.result = SetParametersResult(successful=False, reason=str(error))
        if note:
            response.result.reason = '; '.join(filter(None, (response.result.reason, note)))
        return response


class _ForceNodeNames(Collection[str]):
    """The force node's parameter names: its declarations and any wheel or axle override."""

    def __init__(self, table: ParameterTable) -> None:
        self._table = table
        self._names = [name for name, _, _ in table.declarations()]

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and self._table.manages(name)

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)


def estimator_services(node: Node, wheels: Sequence[str]) -> PairParameterService:
    """Return the parameter services of an estimator with ``wheels``."""
    return PairParameterService(node, FORCE_NODE, _ForceNodeNames(ParameterTable(wheels)))


def force_node_services(node: Node, wheels: Sequence[str],
                        set_new: Optional[NewSetter] = None) -> PairParameterService:
    """
    Return the parameter services of a force node with ``wheels`` (``set_new``: its overrides).

    A force node of other than four wheels has no estimator partner (the estimator needs
    four): it knows no partner's names then, and answers as rclpy does.
    """
    names = specs_for(wheels) if len(wheels) == 4 else ()
    return PairParameterService(node, ESTIMATOR, names, set_new)
