"""
The node's ROS parameters: its own settings and every model parameter, validated together.

Generic over :data:`tire_force_node.models.MODEL_CLASSES`: every ``Parameter`` spec in a
model class's ``PARAMETERS`` becomes the ROS parameter ``<model>.<param>`` (for example
``dugoff.mu0``) with a ``ParameterDescriptor`` built from the spec (description with unit and
range, a ``FloatingPointRange`` where the range has a finite end, the choices of string
parameters). Nothing here knows any one model's equations or parameter names.

:class:`ParameterTable` turns a complete set of values into a :class:`NodeState` (every model
object built and validated by the library) and applies a set of changes to a state all or
nothing: either every change is valid and a new state comes back, or ``ValueError`` names
the first bad parameter and the old state is untouched. The node builds the new state in its
on-set-parameters callback and swaps it in once rclpy has accepted the set.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import re
import sys
from typing import Any, Dict, Iterator, Mapping, Optional, Sequence, Tuple

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

from tire_force_node.models import model_class, MODEL_CLASSES, MODEL_NAMES
from tire_force_node.models.base import Parameter, TireModel

DEFAULT_WHEELS = ('front_left', 'front_right', 'rear_left', 'rear_right')
DEFAULT_MODEL = 'magic_formula'
NS_PER_S = 1_000_000_000
#: Wheel names become topic and parameter name parts, so they are plain identifiers.
WHEEL_NAME = re.compile(r'^[A-Za-z][A-Za-z0-9_]*$')
#: Parameter under each wheel's name giving the frame_id of its outputs.
FRAME_ID = 'frame_id'
# Descriptor ranges must be finite numbers; an open end of a spec range becomes this.
_FLOAT_MAX = sys.float_info.max


@dataclass(frozen=True)
class Setting:
    """
    One of the node's own parameters (not a model parameter).

    The ROS type follows the Python type of ``default`` (bool, int, float, str, list of str).
    ``minimum``/``maximum`` bound numbers (inclusive), ``choices`` bound strings; ``unit``
    is the short unit of a number for ``--help`` (the description names it too).
    """

    name: str
    default: Any
    description: str
    unit: str = ''
    read_only: bool = False
    minimum: Optional[float] = None
    maximum: Optional[float] = None
    choices: Tuple[str, ...] = ()


NODE_SETTINGS: Tuple[Setting, ...] = (
    Setting('wheels', list(DEFAULT_WHEELS),
            'Wheel names W (read-only). Each wheel has the inputs W/slip, W/load, W/velocity, '
            'the output W/force and the parameter W.frame_id', read_only=True),
    Setting('model', DEFAULT_MODEL, 'Tire model published on W/force, changeable at runtime',
            choices=MODEL_NAMES),
    Setting('publish_all_models', False,
            'Also publish W/force/<model> for every model, for side-by-side comparison'),
    Setting('speed', 15.0,
            'Wheel-plane speed u in m/s used for a slip message when its wheel has no '
            'W/velocity within velocity_timeout of it (none yet, or only older ones)',
            unit='m/s', minimum=0.0),
    Setting('load_timeout', 0.1,
            "Longest time in s between a slip message and its wheel's latest load (by header "
            'stamps; by arrival time when a stamp is zero); older loads make the slip stale',
            unit='s', minimum=0.0),
    Setting('velocity_timeout', 0.5,
            "Longest time in s between a slip message and its wheel's latest W/velocity (by "
            'header stamps; by arrival time when a stamp is zero); with an older one the '
            'parameter speed is used and the slip counts as stale_velocity',
            unit='s', minimum=0.0),
    Setting('batch_size', 2,
            'Most slip messages answered by one model call. Slips of different wheels wait '
            'until the batch holds batch_size (or one per wheel), a wheel sends its next '
            'slip, a parameter changes, or 1 ms has passed since the first. 1 answers each '
            'slip at once; the number of wheels answers a whole estimator cycle with one '
            'call (least CPU, longest wait for the first wheel)',
            unit='slips', minimum=1, maximum=1000),
    Setting('input_reliability', 'best_effort',
            'QoS reliability of the input subscriptions (read-only). best_effort with '
            'input_depth 5 is the sensor-data profile and matches reliable and best-effort '
            'publishers',
            read_only=True, choices=('best_effort', 'reliable')),
    Setting('input_depth', 5, 'QoS history depth (keep last) of each input subscription, '
            'messages (read-only)', unit='messages', read_only=True, minimum=1,
            maximum=100000),
    Setting('output_reliability', 'reliable',
            'QoS reliability of the W/force publishers (read-only)', read_only=True,
            choices=('reliable', 'best_effort')),
    Setting('output_depth', 10, 'QoS history depth (keep last) of each output publisher, '
            'messages (read-only)', unit='messages', read_only=True, minimum=1,
            maximum=100000),
)
SETTINGS: Dict[str, Setting] = {s.name: s for s in NODE_SETTINGS}


def model_parameter_name(model: str, parameter: str) -> str:
    """Return the ROS name of a model parameter: ``<model>.<parameter>``."""
    return f'{model}.{parameter}'


def frame_id_name(wheel: str) -> str:
    """Return the ROS name of a wheel's output frame parameter: ``<wheel>.frame_id``."""
    return f'{wheel}.{FRAME_ID}'


def _range_text(minimum: Optional[float], maximum: Optional[float]) -> str:
    low = '-inf' if minimum is None else f'{minimum:g}'
    high = 'inf' if maximum is None else f'{maximum:g}'
    return f'[{low}, {high}]'


def setting_descriptor(setting: Setting) -> ParameterDescriptor:
    """Return the descriptor of a node setting; the description ends with what is allowed."""
    descriptor = ParameterDescriptor(read_only=setting.read_only)
    if setting.choices:
        descriptor.additional_constraints = 'one of ' + ', '.join(setting.choices)
    elif isinstance(setting.default, int) and not isinstance(setting.default, bool):
        descriptor.integer_range = [IntegerRange(
            from_value=int(setting.minimum), to_value=int(setting.maximum), step=1)]
        descriptor.additional_constraints = _range_text(setting.minimum, setting.maximum)
    elif isinstance(setting.default, float):
        descriptor.floating_point_range = [FloatingPointRange(
            from_value=-_FLOAT_MAX if setting.minimum is None else setting.minimum,
            to_value=_FLOAT_MAX if setting.maximum is None else setting.maximum, step=0.0)]
        descriptor.additional_constraints = _range_text(setting.minimum, setting.maximum)
    descriptor.description = setting.description + (
        f'; allowed: {descriptor.additional_constraints}'
        if descriptor.additional_constraints else '')
    return descriptor


def model_parameter_descriptor(model: str, spec: Parameter) -> ParameterDescriptor:
    """
    Return the ``ParameterDescriptor`` of a model parameter spec.

    The description carries the model, the meaning, the unit and the exact range (open ends
    included); numeric specs with a finite end get a ``FloatingPointRange`` (closed: an open
    end such as ``(0, inf)`` is then enforced by the library's validation).
    """
    if spec.kind not in ('float', 'string'):
        raise ValueError(f'{model}.{spec.name}: parameter kind {spec.kind!r} is not '
                         'supported by the node (float or string)')
    unit = spec.unit if spec.unit else 'dimensionless' if spec.kind == 'float' else ''
    allowed = spec.range_text()
    parts = [f'{model}: {spec.description}']
    if unit:
        parts.append(f'unit: {unit}')
    parts.append(f'allowed: {allowed}')
    descriptor = ParameterDescriptor(description='; '.join(parts),
                                     additional_constraints=allowed)
    finite_low, finite_high = math.isfinite(spec.minimum), math.isfinite(spec.maximum)
    if spec.kind == 'float' and (finite_low or finite_high):
        descriptor.floating_point_range = [FloatingPointRange(
            from_value=spec.minimum if finite_low else -_FLOAT_MAX,
            to_value=spec.maximum if finite_high else _FLOAT_MAX, step=0.0)]
    return descriptor


def check_wheels(wheels: Sequence[str]) -> Tuple[str, ...]:
    """Return the wheel names as a tuple, or raise ``ValueError`` saying what is wrong."""
    wheels = tuple(wheels)
    if not wheels:
        raise ValueError('wheels: at least one wheel name is needed')
    reserved = set(SETTINGS) | set(MODEL_CLASSES)
    for wheel in wheels:
        if not isinstance(wheel, str) or not WHEEL_NAME.match(wheel):
            raise ValueError(f'wheels: {wheel!r} is not a valid wheel name (a letter, then '
                             'letters, digits or _)')
        if wheel in reserved:
            raise ValueError(f'wheels: {wheel!r} is reserved (a parameter or model name)')
    duplicates = sorted({w for w in wheels if wheels.count(w) > 1})
    if duplicates:
        raise ValueError(f'wheels: duplicate name(s) {", ".join(duplicates)}')
    return wheels


@dataclass(frozen=True)
class NodeState:
    """
    Everything a message is computed with, as one immutable snapshot.

    ``values`` holds every parameter the table manages (ROS name -> value); ``models`` one
    validated model object per model name, built from its ``<model>.*`` values.
    """

    values: Mapping[str, Any]
    models: Mapping[str, TireModel]

    @property
    def active(self) -> str:
        """Return the name of the model published on ``W/force``."""
        return self.values['model']

    @property
    def model(self) -> TireModel:
        """Return the active model object."""
        return self.models[self.values['model']]

    @property
    def speed(self) -> float:
        """Return the default wheel-plane speed, m/s."""
        return self.values['speed']

    @property
    def load_timeout_ns(self) -> int:
        """Return the load timeout in integer nanoseconds."""
        return int(round(self.values['load_timeout'] * NS_PER_S))

    @property
    def velocity_timeout_ns(self) -> int:
        """Return the velocity timeout in integer nanoseconds."""
        return int(round(self.values['velocity_timeout'] * NS_PER_S))

    @property
    def batch_size(self) -> int:
        """Return the most slips answered by one model call."""
        return self.values['batch_size']

    @property
    def publish_all_models(self) -> bool:
        """Return whether ``W/force/<model>`` is published for every model."""
        return self.values['publish_all_models']

    def frame_id(self, wheel: str) -> str:
        """Return the frame_id of a wheel's outputs."""
        return self.values[frame_id_name(wheel)]


class ParameterTable:
    """The managed ROS parameters of a node with the given wheels, and their validation."""

    def __init__(self, wheels: Sequence[str]) -> None:
        """Make the table for ``wheels`` (checked with :func:`check_wheels`)."""
        self.wheels = check_wheels(wheels)
        self._model_specs: Dict[str, Tuple[str, Parameter]] = {
            model_parameter_name(model, spec.name): (model, spec)
            for model, cls in MODEL_CLASSES.items() for spec in cls.PARAMETERS}
        self._frame_ids = {frame_id_name(w): w for w in self.wheels}

    def manages(self, name: str) -> bool:
        """Return whether ``name`` is one of this table's parameters."""
        return name in SETTINGS or name in self._model_specs or name in self._frame_ids

    def declarations(self) -> Iterator[Tuple[str, Any, ParameterDescriptor]]:
        """Yield (name, default, descriptor) of every parameter, ``wheels`` first."""
        for setting in NODE_SETTINGS:
            yield setting.name, setting.default, setting_descriptor(setting)
        for name, wheel in self._frame_ids.items():
            yield name, wheel, ParameterDescriptor(
                description=f'frame_id of the {wheel}/force outputs (a non-empty string)')
        for name, (model, spec) in self._model_specs.items():
            yield name, spec.default, model_parameter_descriptor(model, spec)

    def defaults(self) -> Dict[str, Any]:
        """Return every parameter's default value by ROS name."""
        return {name: default for name, default, _ in self.declarations()}

    def check_value(self, name: str, value: Any) -> None:
        """Check one value on its own; raise ``ValueError`` starting with the ROS name."""
        if name in self._model_specs:
            try:
                self._model_specs[name][1].validate(value)
            except ValueError as error:
                raise ValueError(f'{name}: {error}') from None
        elif name in self._frame_ids:
            if not isinstance(value, str) or not value:
                raise ValueError(f'{name}: must be a non-empty string, got {value!r}')
        elif name == 'wheels':
            check_wheels(value)
        elif name == 'model':
            try:
                model_class(value)
            except ValueError as error:
                raise ValueError(f'model: {error}') from None
        else:
            _check_setting(SETTINGS[name], value)

    def build(self, values: Mapping[str, Any]) -> NodeState:
        """Return the state for a complete set of ``values``; raise ``ValueError`` if bad."""
        missing = sorted(set(self.defaults()) - set(values))
        if missing:
            raise ValueError(f'missing parameter(s): {", ".join(missing)}')
        return self._state(dict(values), {}, list(MODEL_CLASSES))

    def update(self, state: NodeState, changes: Mapping[str, Any]) -> NodeState:
        """
        Return ``state`` with ``changes`` applied, all or nothing.

        Every changed value is checked, and every model with a changed parameter is rebuilt
        from all its values (so relations between parameters are checked too). Raises
        ``ValueError`` naming the first bad parameter; ``state`` itself never changes.
        """
        unknown = sorted(name for name in changes if not self.manages(name))
        if unknown:
            raise ValueError(f'unknown parameter(s): {", ".join(unknown)}')
        values = dict(state.values)
        values.update(changes)
        touched = {self._model_specs[n][0] for n in changes if n in self._model_specs}
        kept = {m: obj for m, obj in state.models.items() if m not in touched}
        return self._state(values, kept, [m for m in MODEL_CLASSES if m in touched])

    def _state(self, values: Dict[str, Any], kept: Dict[str, TireModel],
               rebuild: Sequence[str]) -> NodeState:
        for name, value in values.items():
            self.check_value(name, value)
        models = dict(kept)
        for model in rebuild:
            models[model] = self.build_model(model, values)
        return NodeState(values=values, models={m: models[m] for m in MODEL_CLASSES})

    def model_kwargs(self, model: str, values: Mapping[str, Any]) -> Dict[str, Any]:
        """Return the keyword arguments of model ``model`` from the ROS ``values``."""
        return {spec.name: values[model_parameter_name(model, spec.name)]
                for spec in MODEL_CLASSES[model].PARAMETERS}

    def build_model(self, model: str, values: Mapping[str, Any]) -> TireModel:
        """Build model ``model`` from the ROS ``values``; ``ValueError`` names the model."""
        try:
            return MODEL_CLASSES[model](**self.model_kwargs(model, values))
        except ValueError as error:
            raise ValueError(f'{model}: {error}') from None


def _check_setting(setting: Setting, value: Any) -> None:
    name = setting.name
    if setting.choices and value not in setting.choices:
        raise ValueError(f'{name}: must be one of {", ".join(setting.choices)}, '
                         f'got {value!r}')
    if isinstance(setting.default, bool) or setting.choices:
        return
    if isinstance(setting.default, (int, float)):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f'{name}: must be a number, got {value!r}')
        low = -math.inf if setting.minimum is None else setting.minimum
        high = math.inf if setting.maximum is None else setting.maximum
        if not (math.isfinite(value) and low <= value <= high):
            raise ValueError(f'{name}: must be a finite number in '
                             f'{_range_text(setting.minimum, setting.maximum)}, got {value!r}')
