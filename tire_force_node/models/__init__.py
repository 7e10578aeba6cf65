"""
Tire models: pure numpy, vectorized, no ROS.

Imports numpy and nothing of the package outside this room: every other room stands on it.

>>> from tire_force_node.models import make_model, MODEL_NAMES
>>> fx, fy, mz = make_model('dugoff', mu0=0.9).forces(-0.1, 0.02, 4000.0, speed=15.0)

Units and signs are documented in :mod:`tire_force_node.models.base`.
"""

from typing import Any, Dict, Type

from tire_force_node.models.base import (ForceResult, MAX_SLIP_ANGLE, MIN_SLIP_RATIO,
                                         Parameter, TireModel)
from tire_force_node.models.dugoff import Dugoff, ModifiedDugoff
from tire_force_node.models.linear import Linear
from tire_force_node.models.magic_formula import MagicFormula
from tire_force_node.models.mf52 import MF52
from tire_force_node.models.mf61 import MF61

MODEL_CLASSES: Dict[str, Type[TireModel]] = {
    cls.NAME: cls for cls in (MagicFormula, Dugoff, ModifiedDugoff, MF61, MF52, Linear)
}
#: Names accepted by :func:`make_model`, in the order they are documented.
MODEL_NAMES = tuple(MODEL_CLASSES)


def model_class(name: str) -> Type[TireModel]:
    """Return the model class called ``name``; raise ``ValueError`` listing valid names."""
    try:
        return MODEL_CLASSES[name]
    except (KeyError, TypeError):
        shown = repr(name) if len(repr(name)) <= 42 else f'{repr(name)[:40]}...'
        raise ValueError(f'unknown tire model {shown}; valid models: '
                         f'{", ".join(MODEL_NAMES)}') from None


def make_model(name: str, **parameters: Any) -> TireModel:
    """Return a model ``name`` with its defaults overridden by ``parameters`` (validated)."""
    return model_class(name)(**parameters)


__all__ = ['ForceResult', 'MAX_SLIP_ANGLE', 'MIN_SLIP_RATIO', 'MODEL_CLASSES', 'MODEL_NAMES',
           'Parameter', 'TireModel', 'make_model', 'model_class']
