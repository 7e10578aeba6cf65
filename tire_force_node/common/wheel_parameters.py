"""
Per-wheel and per-axle model parameters: which value of ``MODEL.PARAM`` each wheel takes.

The node's parameters hold one shared set per model (``mf61.tir_file``) and, under a wheel
W of its ``wheels`` or an axle, overrides of the same names: ``rear_left.mf61.tir_file``,
``front_axle.magic_formula.dy``. A wheel's value of ``MODEL.PARAM`` is its own override,
else its axle's, else the shared one (else the model's default). With four wheels (the
estimator's roles: front left, front right, rear left, rear right) the first two are
``front_axle`` and the last two ``rear_axle``; other wheel counts have no axles.

Pure Python over the models' specs: the node (:mod:`tire_force_node.node.parameters`), the
comparison's ``--variant`` (:func:`wheel_models_from_values`) and the fit's per-axle output
share this one resolution.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Tuple

from tire_force_node.models import MODEL_CLASSES, TireModel

AXLES = ('front_axle', 'rear_axle')


@dataclass(frozen=True)
class Override:
    """An override name parsed: ``scope`` (a wheel or an axle), ``model``, ``parameter``."""

    scope: str
    model: str
    parameter: str

    @property
    def shared(self) -> str:
        """Return the name of the shared parameter it overrides: ``model.parameter``."""
        return f'{self.model}.{self.parameter}'


def axles_of(wheels: Sequence[str]) -> Dict[str, str]:
    """Return {wheel: axle} (four wheels: the first two front, the last two rear), or {}."""
    if len(wheels) != 4:
        return {}
    return dict(zip(wheels, (AXLES[0], AXLES[0], AXLES[1], AXLES[1])))


def parse_override(name: str, wheels: Sequence[str]) -> Optional[Override]:
    """Return the override ``name`` is for a node with ``wheels``, or None if it is none."""
    parts = name.split('.')
    if len(parts) != 3:
        return None
    scope, model, parameter = parts
    if scope not in wheels and scope not in set(axles_of(wheels).values()):
        return None
    if model not in MODEL_CLASSES or parameter not in {
            spec.name for spec in MODEL_CLASSES[model].PARAMETERS}:
        return None
    return Override(scope, model, parameter)


def wheel_values(values: Mapping[str, Any], model: str, wheel: str,
                 axle: Optional[str]) -> Dict[str, Any]:
    """Return the values of ``model`` for ``wheel``: wheel, else axle, else shared (given)."""
    out: Dict[str, Any] = {}
    scopes = [f'{wheel}.', f'{axle}.' if axle else None, '']
    for spec in MODEL_CLASSES[model].PARAMETERS:
        for scope in scopes:
            if scope is not None and f'{scope}{model}.{spec.name}' in values:
                out[spec.name] = values[f'{scope}{model}.{spec.name}']
                break
    return out


def overridden(values: Mapping[str, Any], model: str, wheels: Sequence[str]
               ) -> Tuple[str, ...]:
    """Return the wheels with an override (own or axle's) of a parameter of ``model``."""
    axles = axles_of(wheels)
    scopes = {name.split('.')[0] for name in values
              if (o := parse_override(name, wheels)) is not None and o.model == model}
    return tuple(w for w in wheels if w in scopes or axles.get(w) in scopes)


def wheel_models(values: Mapping[str, Any], model: str, wheels: Sequence[str],
                 shared: TireModel, build: Callable[[str, Dict[str, Any]], TireModel]
                 ) -> Dict[str, TireModel]:
    """
    Return {wheel: model object} of ``model`` for every wheel.

    A wheel without an override gets ``shared`` itself; the others ``build(wheel, kwargs)``
    of their resolved values, one object for wheels whose values are equal (an axle's
    two wheels), so each set is built and checked once.
    """
    axles = axles_of(wheels)
    out = {wheel: shared for wheel in wheels}
    built: Dict[Tuple[Tuple[str, Any], ...], TireModel] = {}
    for wheel in overridden(values, model, wheels):
        kwargs = wheel_values(values, model, wheel, axles.get(wheel))
        key = tuple(sorted(kwargs.items()))
        if key not in built:
            built[key] = build(wheel, kwargs)
        out[wheel] = built[key]
    return out


def wheel_models_from_values(values: Mapping[str, Any], model: str,
                             wheels: Sequence[str], shared: TireModel
                             ) -> Dict[str, TireModel]:
    """Return the models of ``wheels`` that differ from ``shared`` (the library builds them)."""
    def build(wheel: str, kwargs: Dict[str, Any]) -> TireModel:
        try:
            return MODEL_CLASSES[model](**kwargs)
        except ValueError as error:
            raise ValueError(f'{wheel}.{model}: {error}') from None
    return {w: m for w, m in wheel_models(values, model, wheels, shared, build).items()
            if m is not shared}
