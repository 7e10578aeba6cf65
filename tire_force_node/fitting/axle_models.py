"""
One parameter set per axle, fitted together: the front tyres' and the rear tyres'.

:class:`AxleModels` holds two models of one kind and shows the fit their parameters as
one model's, named ``front_axle.P`` and ``rear_axle.P`` (the names of the node's axle
overrides, :mod:`tire_force_node.common.wheel_parameters`), so the fit's machinery
(:mod:`tire_force_node.fitting.problem`) frees, bounds and reports them as any other.
The observed-force data give the first two wheels (front left, front right) the front set
and the last two the rear set, as the node does. :func:`axle_overrides` turns a fitted
pair into the params file's axle sections.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Dict, List, Mapping, Sequence, Tuple

from tire_force_node.common.wheel_parameters import AXLES
from tire_force_node.models import Parameter, TireModel


class AxleModels:
    """A front and a rear model of the same kind, as one set of ``AXLE.P`` parameters."""

    def __init__(self, front: TireModel, rear: TireModel) -> None:
        """Hold ``front`` and ``rear`` (the same model class)."""
        if type(front) is not type(rear):
            raise ValueError(f'front {front.NAME} and rear {rear.NAME}: one model per fit')
        self.front, self.rear = front, rear
        self.NAME = front.NAME
        self.PARAMETERS: Tuple[Parameter, ...] = tuple(
            replace(spec, name=f'{axle}.{spec.name}')
            for axle in AXLES for spec in front.PARAMETERS)

    @property
    def parameters(self) -> Dict[str, Any]:
        """Return every parameter by its ``AXLE.P`` name."""
        return {f'{axle}.{name}': value for axle, model in zip(AXLES, (self.front, self.rear))
                for name, value in model.parameters.items()}

    def with_parameters(self, **changes: Any) -> 'AxleModels':
        """Return the pair with ``AXLE.P`` values changed (each axle's model validates)."""
        split: Dict[str, Dict[str, Any]] = {axle: {} for axle in AXLES}
        for name, value in changes.items():
            axle, _, parameter = name.partition('.')
            if axle not in split:
                raise ValueError(f'{name}: not an axle parameter ({", ".join(AXLES)}.P)')
            split[axle][parameter] = value
        models = []
        for axle, model in zip(AXLES, (self.front, self.rear)):
            try:
                models.append(model.with_parameters(**split[axle]) if split[axle] else model)
            except ValueError as error:  # the library's reason starts with the parameter
                raise ValueError(f'{axle}.{error}') from None
        return AxleModels(*models)

    def wheel_models(self, wheels: int) -> List[TireModel]:
        """Return the model of each of a car's four wheels (front left, right; rear)."""
        if wheels != 4:
            raise ValueError(f'one set per axle needs four wheels, got {wheels}')
        return [self.front, self.front, self.rear, self.rear]

    def __repr__(self) -> str:
        """Return both axles' models."""
        return f'AxleModels(front={self.front!r}, rear={self.rear!r})'


def axle_names(names: Sequence[str]) -> List[str]:
    """Return parameter names for a per-axle fit: ``P`` stands for both axles' ``AXLE.P``."""
    out: List[str] = []
    for name in names:
        out += [name] if name.split('.')[0] in AXLES else [f'{a}.{name}' for a in AXLES]
    return list(dict.fromkeys(out))


def axle_bounds(given: Mapping[str, Any]) -> Dict[str, Any]:
    """Return ``--bounds`` for a per-axle fit: a bound of ``P`` binds both axles."""
    return {axle: bounds for name, bounds in given.items() for axle in axle_names([name])}


def axle_overrides(fitted: AxleModels, free: Sequence[str]) -> Dict[str, Dict[str, Any]]:
    """Return {axle: {P: fitted value}} of the ``free`` ``AXLE.P`` names, for the file."""
    values = fitted.parameters
    out: Dict[str, Dict[str, Any]] = {axle: {} for axle in AXLES}
    for name in free:
        axle, _, parameter = name.partition('.')
        out[axle][parameter] = values[name]
    return {axle: own for axle, own in out.items() if own}
