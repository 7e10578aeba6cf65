"""
A fit scored on data it has not seen: the held-out window's errors, models side by side.

``tire_force_fit --score-from S [--score-until U]`` reads the window [S, U) of the same
bags with the same settings as the fit's data, and reports each model's errors there:
against the observed forces (axle lateral forces, wheel Fx) or, for measured forces, per
load band. The fitted parameters are those of the fit window only.
"""

from __future__ import annotations

import math
from typing import Dict, Optional, Sequence, Tuple

from tire_force_node.fitting.data import FitData
from tire_force_node.fitting.observed import ObservedFitData
from tire_force_node.fitting.observed_report import error_table, observed_errors
from tire_force_node.fitting.report import Band, band_errors, error_tables, load_bands
from tire_force_node.models import TireModel

#: {model label: {row: (count, RMSE N, max |error| N)}}, rows as the observed report's.
Scores = Dict[str, Dict[str, Tuple[int, float, float]]]


def scores(data: FitData, models: Sequence[Tuple[str, TireModel]]) -> Scores:
    """
    Return each model's errors on ``data`` by label.

    Observed data: the rows of :data:`~tire_force_node.fitting.observed_report.ROWS`;
    measured data: ``Fx`` and ``Fy`` over all samples.
    """
    if isinstance(data, ObservedFitData):
        return {label: observed_errors(model, data) for label, model in models}
    every = [Band(-math.inf, math.inf, 'all loads', closed=True)]
    out: Scores = {}
    for label, model in models:
        errors = band_errors(model, data, every)[0]
        out[label] = {f'F{force[1]}': (int(getattr(errors, f'count_{force}')),
                                       errors.value('rmse', force), errors.value('max', force))
                      for force in ('fx', 'fy')}
    return out


def holdout_section(data: FitData, models: Sequence[Tuple[str, TireModel]],
                    edges: Optional[Sequence[float]] = None) -> str:
    """Return the report's Markdown section of ``models`` scored on the held-out ``data``."""
    title = f'## Held out: {data.source}\n\nNot seen by the fit. '
    if isinstance(data, ObservedFitData):
        return title + error_table(models, data)
    bands = load_bands(data.normal_load, edges)
    return title + error_tables(bands, [(label, band_errors(model, data, bands))
                                        for label, model in models])
