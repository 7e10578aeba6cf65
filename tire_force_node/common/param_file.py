"""
Read and write the node's ROS 2 parameter YAML files (``--ros-args --params-file``).

The format is the standard ROS 2 one::

    tire_force_node:             # node name; '/**' (any node) is accepted too
      ros__parameters:
        model: modified_dugoff
        modified_dugoff:         # ROS flattens this to modified_dugoff.mu0, ...
          mu0: 0.83
          ...

ROS flattens nested keys to dotted names (``<model>.<param>``), which is how the node
declares each model parameter; dotted keys written directly are accepted as well. A
wheel's or axle's own values sit under its name (``rear_axle: {mf61: {LKY: 0.8}}``:
``rear_axle.mf61.LKY``, :mod:`tire_force_node.common.wheel_parameters`). Numbers
are always written as floats (``80000.0``), because ROS types a parameter by the YAML value
and the node declares the model parameters as doubles. Only the parameters of the selected
``model`` are read; sections of other models and the node's own parameters are ignored.
"""

from __future__ import annotations

import math
import re
from typing import Any, Dict, List, Mapping, Optional, Tuple

from tire_force_node.common.atomic_write import PathLike, write_text
from tire_force_node.models import model_class, TireModel
import yaml

DEFAULT_NODE_NAME = 'tire_force_node'
ROS_PARAMETERS = 'ros__parameters'
MODEL_KEY = 'model'
#: Node keys that match every node (ROS wildcards).
WILDCARDS = ('/**', '**')


class ParamsFileError(ValueError):
    """A parameter file that cannot be read or does not describe a valid model."""


class _RosLoader(yaml.SafeLoader):
    """
    SafeLoader that also reads ``1e-5`` (no dot) as a float.

    PyYAML (YAML 1.1) reads it as a string, while the ROS parameter parser reads it as a
    double; this keeps the two in agreement.
    """


_RosLoader.add_implicit_resolver(
    'tag:yaml.org,2002:float',
    re.compile(r'^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$'),
    list('-+0123456789'))


def params_document(model_name: str, params: Mapping[str, Any],
                    node_name: str = DEFAULT_NODE_NAME,
                    overrides: Optional[Mapping[str, Mapping[str, Any]]] = None
                    ) -> Dict[str, Any]:
    """
    Return the params-file structure for ``model_name`` with ``params`` (validated).

    ``params`` may be partial: the missing parameters take the model's defaults, so the
    document always holds every parameter of the model. ``overrides`` {scope: {parameter:
    value}} adds a wheel's or axle's own values (``rear_axle: {mf61: {LKY: 0.8}}``, which
    ROS reads as ``rear_axle.mf61.LKY``), each scope's set validated over ``params``.
    Raises ``ValueError`` naming the unknown model or the parameter out of range.
    """
    model = model_class(model_name)(**dict(params))
    document: Dict[str, Any] = {MODEL_KEY: model_name, model_name: _typed(model)}
    for scope, own in (overrides or {}).items():
        scoped = model.with_parameters(**dict(own))
        document[scope] = {model_name: {name: _typed(scoped)[name] for name in own}}
    return {node_name: {ROS_PARAMETERS: document}}


def _typed(model: TireModel) -> Dict[str, Any]:
    """Return the model's parameters as the file holds them: numbers as floats."""
    return {spec.name: model.parameters[spec.name] if spec.kind == 'string'
            else float(model.parameters[spec.name]) for spec in model.PARAMETERS}


def write_params_file(path: PathLike, model_name: str, params: Mapping[str, Any],
                      node_name: str = DEFAULT_NODE_NAME, comment: str = '',
                      overrides: Optional[Mapping[str, Mapping[str, Any]]] = None) -> None:
    """
    Write a params file for ``model_name`` with ``params`` to ``path``, atomically.

    Everything is validated before anything is written, so a bad value leaves any previous
    file untouched. ``comment`` lines (e.g. where the values came from) are written as YAML
    comments at the top; ``overrides`` as for :func:`params_document`.
    """
    document = params_document(model_name, params, node_name, overrides)
    header = ''.join(f'# {line}'.rstrip() + '\n' for line in comment.splitlines())
    body = yaml.safe_dump(document, default_flow_style=False, sort_keys=False)
    write_text(path, header + body)


def load_params_yaml(path: PathLike) -> Any:
    """Return the parsed YAML of ``path``; raise ``ParamsFileError`` naming the file."""
    try:
        with open(path, encoding='utf-8') as stream:
            return yaml.load(stream, Loader=_RosLoader)  # a SafeLoader: no object tags
    except OSError as exc:
        raise ParamsFileError(f'{path}: cannot read parameter file: {exc.strerror}') from None
    except yaml.YAMLError as exc:
        raise ParamsFileError(f'{path}: not valid YAML: {exc}') from None


def _node_entries(path: PathLike, tree: Any, prefix: str = '') -> List[Tuple[str, Any]]:
    """Return (fully qualified node key, ros__parameters) for every node in ``tree``."""
    if not isinstance(tree, dict):
        where = f'under {prefix!r}' if prefix else 'at the top level'
        raise ParamsFileError(f'{path}: expected a mapping of node names {where}, '
                              f'got {type(tree).__name__}')
    entries = []
    for key, value in tree.items():
        name = f'{prefix}/{key}' if prefix and not str(key).startswith('/') else str(key)
        if isinstance(value, dict) and ROS_PARAMETERS in value:
            entries.append((name, value[ROS_PARAMETERS]))
        elif isinstance(value, dict):
            entries.extend(_node_entries(path, value, name))
        else:
            raise ParamsFileError(f'{path}: key {name!r} is neither a node with '
                                  f'{ROS_PARAMETERS!r} nor a namespace')
    return entries


def _matches(key: str, node_name: str) -> bool:
    """Say whether the node key ``key`` of a file applies to the node ``node_name``."""
    if key in WILDCARDS:
        return True
    wanted = node_name.lstrip('/')
    key = key.lstrip('/')
    if key.startswith('**/'):
        return wanted == key[3:] or wanted.endswith('/' + key[3:])
    return key == wanted or ('/' not in wanted and key.rsplit('/', 1)[-1] == wanted)


def _flatten(path: PathLike, node_key: str, tree: Any, prefix: str = '') -> Dict[str, Any]:
    """Return the dotted-name parameters of one node's ``ros__parameters`` mapping."""
    if not isinstance(tree, dict):
        raise ParamsFileError(f'{path}: {node_key}.{ROS_PARAMETERS}{prefix and "." + prefix} '
                              f'must be a mapping, got {type(tree).__name__}')
    flat: Dict[str, Any] = {}
    for key, value in tree.items():
        name = f'{prefix}.{key}' if prefix else str(key)
        if isinstance(value, dict):
            flat.update(_flatten(path, node_key, value, name))
        else:
            flat[name] = value
    return flat


def read_node_parameters(path: PathLike, node_name: Optional[str] = None) -> Dict[str, Any]:
    """
    Return the parameters a node would get from ``path``, by dotted name.

    With ``node_name`` given, the wildcard entries (``/**``) apply first and the entries of
    that node override them, as in ROS. With ``node_name=None`` the file must describe a
    single node (plus wildcards), whatever its name. Raises ``ParamsFileError``.
    """
    entries = _node_entries(path, load_params_yaml(path))
    if not entries:
        raise ParamsFileError(f'{path}: no node entry with {ROS_PARAMETERS!r}')
    if node_name is None:
        named = sorted({key for key, _ in entries if key not in WILDCARDS})
        if len(named) > 1:
            raise ParamsFileError(f'{path}: parameters for several nodes '
                                  f'({", ".join(named)}); say which node to read')
        node_name = named[0] if named else DEFAULT_NODE_NAME
    chosen = [(key, params) for key, params in entries if _matches(key, node_name)]
    if not chosen:
        raise ParamsFileError(f'{path}: no parameters for node {node_name!r} '
                              f'(entries: {", ".join(key for key, _ in entries)})')
    merged: Dict[str, Any] = {}
    for key, params in sorted(chosen, key=lambda entry: entry[0] not in WILDCARDS):
        merged.update(_flatten(path, key, params))
    return merged


def model_parameters_from_file(path: PathLike, node_name: Optional[str] = None
                               ) -> Tuple[str, Dict[str, Any]]:
    """
    Return (model name, that model's parameters from the file) without validating values.

    Raises ``ParamsFileError`` naming the file and key when ``model`` is missing or unknown.
    """
    flat = read_node_parameters(path, node_name)
    if MODEL_KEY not in flat:
        raise ParamsFileError(f'{path}: key {ROS_PARAMETERS}.{MODEL_KEY} is missing '
                              '(the name of the tire model)')
    name = flat[MODEL_KEY]
    try:
        model_class(name)
    except ValueError as exc:
        raise ParamsFileError(f'{path}: key {ROS_PARAMETERS}.{MODEL_KEY}: {exc}') from None
    prefix = f'{name}.'
    return name, {key[len(prefix):]: value for key, value in flat.items()
                  if key.startswith(prefix)}


def model_from_params_file(path: PathLike, node_name: Optional[str] = None
                           ) -> Tuple[str, TireModel]:
    """
    Return (model name, model built from the file's values over the model's defaults).

    Raises ``ParamsFileError`` naming the file and the key of an unknown parameter or of
    a value of the wrong type or out of range.
    """
    name, values = model_parameters_from_file(path, node_name)
    cls = model_class(name)
    specs = {spec.name: spec for spec in cls.PARAMETERS}
    for key, value in values.items():
        where = f'{path}: key {ROS_PARAMETERS}.{name}.{key}'
        if key not in specs:
            raise ParamsFileError(f'{where}: unknown parameter of model {name!r}; '
                                  f'known: {", ".join(specs)}')
        if isinstance(value, float) and not math.isfinite(value):
            raise ParamsFileError(f'{where}: must be finite, got {value!r}')
        try:
            specs[key].validate(value)
        except ValueError as exc:
            raise ParamsFileError(f'{where}: {exc}') from None
    try:
        return name, cls(**values)
    except ValueError as exc:  # relations between parameters
        raise ParamsFileError(f'{path}: parameters of model {name!r}: {exc}') from None


def overrides_from_params_file(path: PathLike, node_name: Optional[str] = None
                               ) -> Dict[str, Any]:
    """
    Return the file's wheel and axle overrides of its model: {``SCOPE.MODEL.PARAM``: value}.

    Each scope's set (its overrides over the file's shared values) is validated as the
    node validates it (:mod:`tire_force_node.common.wheel_parameters` resolves them per
    wheel). Raises ``ParamsFileError`` naming the key.
    """
    name, shared = model_parameters_from_file(path, node_name)
    specs = {spec.name: spec for spec in model_class(name).PARAMETERS}
    found: Dict[str, Any] = {}
    for key, value in read_node_parameters(path, node_name).items():
        parts = key.split('.')
        if len(parts) != 3 or parts[1] != name:
            continue
        where = f'{path}: key {ROS_PARAMETERS}.{key}'
        if parts[2] not in specs:
            raise ParamsFileError(f'{where}: unknown parameter of model {name!r}; '
                                  f'known: {", ".join(specs)}')
        try:
            specs[parts[2]].validate(value)
        except ValueError as exc:
            raise ParamsFileError(f'{where}: {exc}') from None
        found[key] = value
    for scope in dict.fromkeys(key.split('.')[0] for key in found):
        own = {key.split('.')[2]: v for key, v in found.items() if key.startswith(scope + '.')}
        try:
            model_class(name)(**{**shared, **own})
        except ValueError as exc:
            raise ParamsFileError(f'{path}: parameters of {scope}.{name}: {exc}') from None
    return found
