"""A model as sent to a worker process: its name and parameter values, rebuilt there once."""

from __future__ import annotations

from functools import lru_cache
from typing import Any, Tuple

from tire_force_node.models import make_model, TireModel

#: A model as sent to a worker: (name, ((parameter, value), ...)); rebuilt there.
ModelSpec = Tuple[str, Tuple[Tuple[str, Any], ...]]


def model_spec(model: TireModel) -> ModelSpec:
    """Return the picklable spec of ``model`` (its name and every parameter value)."""
    return model.NAME, tuple(sorted(model.parameters.items()))


@lru_cache(maxsize=None)
def built(spec: ModelSpec) -> TireModel:
    """Return the model of ``spec``, built once per process (a .tir file is read once)."""
    return make_model(spec[0], **dict(spec[1]))
