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

A wheel's or an axle's override of a model parameter (``rear_left.mf61.tir_file``,
``front_axle.dugoff.mu0``; :mod:`tire_force_node.common.wheel_parameters` resolves them)
is checked as the shared one is and gives that wheel its own model object; an override
set to None (``ros2 param delete``) is removed, and the wheel takes the shared value again.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import re
from typing import Any, Dict, Iterator, Mapping, Optional, Sequence, Tuple

import numpy as np
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from tire_force_node.common.text import quote
from tire_force_node.common.wheel_parameters import (AXLES, Override, parse_override,
                                                     wheel_models)
from tire_force_node.models import model_class, MODEL_CLASSES, MODEL_NAMES
from tire_force_node.models.base import Parameter, TireModel

DEFAULT_WHEELS = ('front_left', 'front_right', 'rear_left', 'rear_right')
DEFAULT_MODEL = 'magic_formula'
NS_PER_S = 1_000_000_000
#: Wheel names become topic and parameter name parts, so they are plain identifiers.
WHEEL_NAME = re.compile(r'^[A-Za-z][A-Za-z0-9_]*$')
#: Parameter under each wheel's name giving the frame_id of its outputs.
FRAME_ID = 'frame_id'
#: Largest load_timeout and velocity_timeout, s (a day; their ns must fit an integer).
MAX_TIMEOUT_S = 86400.0
#: Largest input_depth and output_depth, messages: a queue's memory is depth x message size.
MAX_DEPTH = 1000
#: Bound of a model parameter whose spec range has an open (infinite) end: the node keeps
#: every number finite and far from overflow in the equations.
MODEL_VALUE_LIMIT = 1.0e9
#: Longest string parameter value, characters (a path: PATH_MAX).
MAX_STRING_CHARS = 4096
#: Longest W.frame_id, characters; it is copied into every output message.
MAX_FRAME_ID_CHARS = 256
#: A TF frame name: segments of letters, digits and _ (not starting with a digit) joined
#: by /, no leading / (tf2 refuses one), no empty segment.
FRAME_NAME = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$')
#: Longest wheel name and most wheels: each wheel costs topics, parameters and a status.
MAX_WHEEL_NAME_CHARS = 64
MAX_WHEELS = 64
#: Inputs (kappa, alpha rad, Fz N, u m/s, gamma rad) at which a new model must give finite
#: forces: a set whose model fails there would fail for every message.
PROBE_POINTS = ((0.0, -0.5, -0.1, 0.0, 0.1, 0.5, -1.0), (0.0, 0.1, 0.0, -0.05, 0.3, 0.0, 0.0),
                (4000.0, 4000.0, 1000.0, 8000.0, 4000.0, 2000.0, 4000.0),
                (15.0, 15.0, 5.0, 30.0, 0.5, 15.0, 15.0), (0.0, 0.0, 0.0, 0.02, -0.02, 0.0, 0.0))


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
            unit='m/s', minimum=0.0, maximum=150.0),
    Setting('load_timeout', 0.1,
            "Longest time in s a slip message's load may be older than the slip: the load of "
            'its own header stamp, else the latest one before it (by arrival time when a '
            'stamp is zero); without one the slip is stale',
            unit='s', minimum=0.0, maximum=MAX_TIMEOUT_S),
    Setting('velocity_timeout', 0.5,
            "Longest time in s a slip message's W/velocity may be older than the slip: the "
            'one of its own header stamp, else the latest one before it (by arrival time '
            'when a stamp is zero); without one the parameter speed is used and the slip '
            'counts as stale_velocity',
            unit='s', minimum=0.0, maximum=MAX_TIMEOUT_S),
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
            maximum=MAX_DEPTH),
    Setting('output_reliability', 'reliable',
            'QoS reliability of the W/force publishers (read-only)', read_only=True,
            choices=('reliable', 'best_effort')),
    Setting('output_depth', 10, 'QoS history depth (keep last) of each output publisher, '
            'messages (read-only)', unit='messages', read_only=True, minimum=1,
            maximum=MAX_DEPTH),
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
            from_value=setting.minimum, to_value=setting.maximum, step=0.0)]
        descriptor.additional_constraints = _range_text(setting.minimum, setting.maximum)
    descriptor.description = setting.description + (
        f'; allowed: {descriptor.additional_constraints}'
        if descriptor.additional_constraints else '')
    return descriptor


def model_parameter_descriptor(model: str, spec: Parameter) -> ParameterDescriptor:
    """
    Return the ``ParameterDescriptor`` of a model parameter spec.

    The description carries the model, the meaning, the unit and the exact range the node
    accepts (:func:`model_range`: the spec's, an infinite end replaced by
    ``MODEL_VALUE_LIMIT``); numeric specs get that ``FloatingPointRange`` (closed: an open
    end such as ``(0, 1e9]`` is then enforced by the library's validation).
    """
    if spec.kind not in ('float', 'string'):
        raise ValueError(f'{model}.{spec.name}: parameter kind {spec.kind!r} is not '
                         'supported by the node (float or string)')
    unit = spec.unit if spec.unit else 'dimensionless' if spec.kind == 'float' else ''
    allowed = model_range_text(spec)
    parts = [f'{model}: {spec.description}']
    if unit:
        parts.append(f'unit: {unit}')
    parts.append(f'allowed: {allowed}')
    descriptor = ParameterDescriptor(description='; '.join(parts),
                                     additional_constraints=allowed)
    if spec.kind == 'float':
        low, high = model_range(spec)
        descriptor.floating_point_range = [FloatingPointRange(
            from_value=low, to_value=high, step=0.0)]
    return descriptor


def model_range(spec: Parameter) -> Tuple[float, float]:
    """
    Return the (low, high) a numeric model parameter may take in the node: finite.

    A sentinel outside the spec's interval widens it (the ROS range must hold the
    default); the spec's own validation still refuses the values between.
    """
    low = spec.minimum if math.isfinite(spec.minimum) else -MODEL_VALUE_LIMIT
    high = spec.maximum if math.isfinite(spec.maximum) else MODEL_VALUE_LIMIT
    if spec.sentinel is not None:
        low, high = min(low, spec.sentinel), max(high, spec.sentinel)
    return low, high


def model_range_text(spec: Parameter) -> str:
    """Return the allowed values of a model parameter in the node, as text."""
    if spec.kind != 'float':
        return spec.range_text()
    low = spec.minimum if math.isfinite(spec.minimum) else -MODEL_VALUE_LIMIT
    high = spec.maximum if math.isfinite(spec.maximum) else MODEL_VALUE_LIMIT
    left = '[' if spec.minimum_inclusive or not math.isfinite(spec.minimum) else '('
    right = ']' if spec.maximum_inclusive or not math.isfinite(spec.maximum) else ')'
    text = f'{left}{low:g}, {high:g}{right}'
    if spec.sentinel is not None and not low <= spec.sentinel <= high:
        text += f' or {spec.sentinel:g}'
    return text


def check_wheels(wheels: Sequence[str]) -> Tuple[str, ...]:
    """Return the wheel names as a tuple, or raise ``ValueError`` saying what is wrong."""
    wheels = tuple(wheels)
    if not wheels:
        raise ValueError('wheels: at least one wheel name is needed')
    if len(wheels) > MAX_WHEELS:
        raise ValueError(f'wheels: at most {MAX_WHEELS} wheels, got {len(wheels)}')
    reserved = set(SETTINGS) | set(MODEL_CLASSES) | set(AXLES)
    for wheel in wheels:
        if (not isinstance(wheel, str) or len(wheel) > MAX_WHEEL_NAME_CHARS
                or not WHEEL_NAME.match(wheel)):
            raise ValueError(f'wheels: {quote(wheel)} is not a valid wheel name (a letter, '
                             f'then letters, digits or _; at most {MAX_WHEEL_NAME_CHARS})')
        if wheel in reserved:
            raise ValueError(f'wheels: {wheel!r} is reserved (a parameter, model or axle '
                             'name)')
    duplicates = sorted({w for w in wheels if wheels.count(w) > 1})
    if duplicates:
        raise ValueError(f'wheels: duplicate name(s) {", ".join(duplicates)}')
    return wheels


@dataclass(frozen=True)
class NodeState:
    """
    Everything a message is computed with, as one immutable snapshot.

    ``values`` holds every parameter the table manages (ROS name -> value, the overrides
    that are set); ``models`` one validated model object per model name, built from its
    shared ``<model>.*`` values; ``wheel_models`` per wheel and model name the object that
    wheel is computed with (the shared one unless the wheel or its axle overrides it).
    """

    values: Mapping[str, Any]
    models: Mapping[str, TireModel]
    wheel_models: Mapping[str, Mapping[str, TireModel]]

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

    def model_of(self, wheel: str) -> TireModel:
        """Return the active model object of ``wheel`` (its overrides applied)."""
        return self.wheel_models[wheel][self.values['model']]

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
        """Return whether ``name`` is one of this table's parameters (or an override)."""
        return (name in SETTINGS or name in self._model_specs or name in self._frame_ids
                or self.override(name) is not None)

    def override(self, name: str) -> Optional[Override]:
        """Return the wheel's or axle's override ``name`` is, or None."""
        return parse_override(name, self.wheels) if name.count('.') == 2 else None

    def override_descriptor(self, name: str) -> ParameterDescriptor:
        """
        Return the descriptor of the override ``name``: the shared one's, dynamically typed.

        Dynamic typing lets ``ros2 param delete`` remove it (a static parameter cannot be
        undeclared); the values are still checked as the shared parameter's.
        """
        found = self.override(name)
        model, spec = self._model_specs[found.shared]
        descriptor = model_parameter_descriptor(model, spec)
        descriptor.description = (f'{found.scope} only (unset: the shared {found.shared}); '
                                  + descriptor.description)
        descriptor.dynamic_typing = True
        return descriptor

    def declarations(self) -> Iterator[Tuple[str, Any, ParameterDescriptor]]:
        """Yield (name, default, descriptor) of every parameter, ``wheels`` first."""
        for setting in NODE_SETTINGS:
            yield setting.name, setting.default, setting_descriptor(setting)
        for name, wheel in self._frame_ids.items():
            yield name, wheel, ParameterDescriptor(
                description=f'frame_id of the {wheel}/force outputs; allowed: {FRAME_RULE}',
                additional_constraints=FRAME_RULE)
        for name, (model, spec) in self._model_specs.items():
            yield name, spec.default, model_parameter_descriptor(model, spec)

    def defaults(self) -> Dict[str, Any]:
        """Return every parameter's default value by ROS name."""
        return {name: default for name, default, _ in self.declarations()}

    def check_value(self, name: str, value: Any) -> None:
        """Check one value on its own; raise ``ValueError`` starting with the ROS name."""
        if isinstance(value, str) and len(value) > MAX_STRING_CHARS:
            raise ValueError(f'{name}: at most {MAX_STRING_CHARS} characters, got '
                             f'{len(value)}')
        found = self.override(name) if name not in self._model_specs else None
        if found is not None and value is None:
            return  # an override removed
        if name in self._model_specs or found is not None:
            spec = self._model_specs[found.shared if found else name][1]
            try:
                spec.validate(value)
            except ValueError as error:
                raise ValueError(f'{name}: {error}') from None
            if spec.kind == 'float':
                low, high = model_range(spec)
                if not low <= value <= high:
                    raise ValueError(f'{name}: must be in {model_range_text(spec)}, '
                                     f'got {value!r}')
        elif name in self._frame_ids:
            check_frame_id(name, value)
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
        for name in changes:
            found = self.override(name)
            if found is not None:
                touched.add(found.model)
                if changes[name] is None:
                    values.pop(name, None)
        kept = {m: obj for m, obj in state.models.items() if m not in touched}
        return self._state(values, kept, [m for m in MODEL_CLASSES if m in touched],
                           state.wheel_models)

    def _state(self, values: Dict[str, Any], kept: Dict[str, TireModel],
               rebuild: Sequence[str],
               kept_wheels: Optional[Mapping[str, Mapping[str, TireModel]]] = None
               ) -> NodeState:
        for name, value in values.items():
            self.check_value(name, value)
        models = dict(kept)
        per_wheel = {w: dict((kept_wheels or {}).get(w, {})) for w in self.wheels}
        for model in rebuild:
            models[model] = self.build_model(model, values)
            for wheel, built in wheel_models(values, model, self.wheels, models[model],
                                             self._build_for(model)).items():
                per_wheel[wheel][model] = built
        return NodeState(values=values, models={m: models[m] for m in MODEL_CLASSES},
                         wheel_models={w: {m: per_wheel[w][m] for m in MODEL_CLASSES}
                                       for w in self.wheels})

    def _build_for(self, model: str) -> Any:
        """Return the builder of a wheel's ``model`` from its resolved values."""
        def build(wheel: str, kwargs: Dict[str, Any]) -> TireModel:
            try:
                return self._checked_model(model, kwargs)
            except ValueError as error:
                raise ValueError(f'{wheel}.{error}') from None
        return build

    def model_kwargs(self, model: str, values: Mapping[str, Any]) -> Dict[str, Any]:
        """Return the keyword arguments of model ``model`` from the ROS ``values``."""
        return {spec.name: values[model_parameter_name(model, spec.name)]
                for spec in MODEL_CLASSES[model].PARAMETERS}

    def build_model(self, model: str, values: Mapping[str, Any]) -> TireModel:
        """Build model ``model`` from the ROS ``values``; ``ValueError`` names the model."""
        return self._checked_model(model, self.model_kwargs(model, values))

    @staticmethod
    def _checked_model(model: str, kwargs: Mapping[str, Any]) -> TireModel:
        try:
            built = MODEL_CLASSES[model](**kwargs)
        except ValueError as error:
            raise ValueError(f'{model}: {error}') from None
        except Exception as error:  # a library failure refuses the values, never escapes
            raise ValueError(f'{model}: {type(error).__name__}: {error}') from None
        check_probe_points(built)
        return built


def check_probe_points(model: TireModel) -> None:
    """Raise ``ValueError`` when ``model`` gives a non-finite force at a probe point."""
    inputs = np.array(PROBE_POINTS, dtype=float)
    try:
        with np.errstate(all='ignore'):  # a non-finite result is the answer, not a warning
            results = np.array(model.forces(*inputs), dtype=float)
    except Exception as error:  # any failure of the equations refuses the set
        raise ValueError(f'{model.NAME}: these parameters fail at the probe inputs '
                         f'({type(error).__name__}: {str(error)[:80]})') from None
    bad = ~np.isfinite(results).all(axis=0)
    if bad.any():
        point = inputs[:, int(np.argmax(bad))]
        raise ValueError(f'{model.NAME}: these parameters give non-finite forces at '
                         f'kappa {point[0]:g}, alpha {point[1]:g} rad, Fz {point[2]:g} N, '
                         f'u {point[3]:g} m/s, gamma {point[4]:g} rad')


FRAME_RULE = (f'a TF frame name of at most {MAX_FRAME_ID_CHARS} characters: letters, '
              'digits, _ and / between names, no leading /')


def check_frame_id(name: str, value: Any) -> None:
    """Raise ``ValueError`` unless ``value`` is a TF frame name (see ``FRAME_RULE``)."""
    if (not isinstance(value, str) or len(value) > MAX_FRAME_ID_CHARS
            or not FRAME_NAME.match(value)):
        raise ValueError(f'{name}: must be {FRAME_RULE}, got {quote(value)}')


def _check_setting(setting: Setting, value: Any) -> None:
    name = setting.name
    if setting.choices and value not in setting.choices:
        raise ValueError(f'{name}: must be one of {", ".join(setting.choices)}, '
                         f'got {quote(value)}')
    if isinstance(setting.default, bool) or setting.choices:
        return
    if isinstance(setting.default, (int, float)):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f'{name}: must be a number, got {quote(value)}')
        low = -math.inf if setting.minimum is None else setting.minimum
        high = math.inf if setting.maximum is None else setting.maximum
        if not (math.isfinite(value) and low <= value <= high):
            raise ValueError(f'{name}: must be a finite number in '
                             f'{_range_text(setting.minimum, setting.maximum)}, got {value!r}')
