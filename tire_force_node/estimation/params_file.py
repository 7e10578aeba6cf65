"""
The estimator's parameters read from a ROS 2 params YAML, as the node would get them.

The file is the one the node is started with (``--params-file``): a ``tire_slip_estimator:``
section (or ``/**:``, or ``/namespace/tire_slip_estimator:``) with ``ros__parameters`` and
nested keys (``vehicle: {mass: 1600.0}`` is ``vehicle.mass``), read by
:func:`tire_force_node.common.param_file.read_node_parameters` as for the force node. Values
are held to ROS's typing, so a file that works offline works live: a floating-point
parameter needs a decimal point (``1600.0``), ``joint_sign`` a whole number.
"""

from __future__ import annotations

from typing import Any, Dict, List, Tuple

from tire_force_node.common.atomic_write import PathLike
from tire_force_node.common.param_file import ParamsFileError, read_node_parameters, \
    ROS_PARAMETERS
from tire_force_node.estimation.parameters import (build_config, check_wheels, EstimatorConfig,
                                                   GLOBALS, Spec, specs_for)

NODE_NAME = 'tire_slip_estimator'
#: rclpy's own parameter: known to every node, not the estimator's.
ROS_OWN = ('use_sim_time',)


def _ros_type_error(spec: Spec, value: Any) -> str:
    """Return why ROS would refuse ``value`` for ``spec``'s type, or ``''``."""
    if spec.kind == 'float' and isinstance(value, int) and not isinstance(value, bool):
        return f'must be a floating-point value (write {value}.0): ROS parameters are typed'
    if spec.kind == 'int' and isinstance(value, float):
        return f'must be a whole number (write {value:g}): ROS parameters are typed'
    return ''


def values_from_params_file(path: PathLike, node_name: str = NODE_NAME
                            ) -> Tuple[Dict[str, Any], List[str]]:
    """
    Return (the estimator's values in the file, the names of the other keys ignored).

    Raises ``ParamsFileError`` naming the file and the key of a value ROS would refuse.
    """
    flat = read_node_parameters(path, node_name)
    try:
        wheels = check_wheels(flat.get('wheels', GLOBALS['wheels'].default))
    except ValueError as error:
        raise ParamsFileError(f'{path}: key {ROS_PARAMETERS}.{error}') from None
    specs = specs_for(wheels)
    values, ignored = {}, []
    for name, value in flat.items():
        spec = specs.get(name)
        if spec is None:
            if name not in ROS_OWN:
                ignored.append(name)
            continue
        problem = _ros_type_error(spec, value)
        if problem:
            raise ParamsFileError(f'{path}: key {ROS_PARAMETERS}.{name}: {problem}')
        values[name] = value
    return values, ignored


def config_from_params_file(path: PathLike, node_name: str = NODE_NAME
                            ) -> Tuple[EstimatorConfig, List[str]]:
    """
    Return (the config of the file's values over the defaults, the keys ignored).

    Raises ``ParamsFileError`` naming the file and the parameter that is not valid.
    """
    values, ignored = values_from_params_file(path, node_name)
    try:
        return build_config(values), ignored
    except ValueError as error:
        raise ParamsFileError(f'{path}: key {ROS_PARAMETERS}.{error}') from None
