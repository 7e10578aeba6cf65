"""
Plots of a fit: the measured curves against the start, fitted and baseline models.

Data with sweep curves (a reference sweep) are drawn as force over slip, one panel per
sweep, one colour per load, one line style per model. Other data (CSV, bags) are drawn as
predicted over measured force, for Fx and Fy.
"""

from __future__ import annotations

from typing import Dict, List, Sequence, Tuple

import numpy as np
from tire_force_node.common.atomic_write import PathLike
from tire_force_node.common.plotting import plt, save_figure
from tire_force_node.fitting.data import Curve, FitData
from tire_force_node.models import TireModel

_STYLES = (':', '--', '-.', (0, (1, 1)), (0, (5, 1, 1, 1)))
_FORCES = {'fx': 'Fx', 'fy': 'Fy'}


def plot_fit(data: FitData, models: Sequence[Tuple[str, TireModel]], target: PathLike,
             title: str) -> None:
    """Write the plot of ``data`` against ``models`` ((label, model) pairs) as PNG."""
    predictions = [(label, data.predict(model)) for label, model in models]
    if data.curves:
        figure = _curves(data, predictions)
    else:
        figure = _scatter(data, predictions)
    figure.suptitle(title, fontsize=10)
    save_figure(figure, target)


def _curves(data: FitData, predictions: List[Tuple[str, Tuple[np.ndarray, ...]]]
            ) -> 'plt.Figure':
    panels: Dict[str, List[Curve]] = {}
    for curve in data.curves:
        panels.setdefault(curve.sweep, []).append(curve)
    figure, axes = plt.subplots(1, len(panels), figsize=(6.0 * len(panels), 4.6),
                                squeeze=False)
    loads = sorted({curve.load for curve in data.curves})
    colors = dict(zip(loads, plt.rcParams['axes.prop_cycle'].by_key()['color']))
    for axis, (sweep, curves) in zip(axes[0], panels.items()):
        for curve in curves:
            color = colors.get(curve.load, 'k')
            measured = getattr(data, curve.force)[curve.indices]
            axis.plot(curve.axis, _shown(curve, measured), '-', color=color, linewidth=1.6,
                      label=f'{data.label}, Fz = {curve.load:g} N')
            for (_, forces), style in zip(predictions, _STYLES):
                force = forces[0 if curve.force == 'fx' else 1][curve.indices]
                axis.plot(curve.axis, _shown(curve, force), linestyle=style, color=color,
                          linewidth=1.4)
        for (label, _), style in zip(predictions, _STYLES):  # legend entries, in black
            axis.plot([], [], linestyle=style, color='k', linewidth=1.4, label=label)
        name = _FORCES[curves[0].force]
        axis.set_xlabel(curves[0].axis_label)
        axis.set_ylabel(f'|{name}| [N]' if curves[0].magnitude else f'{name} [N]')
        axis.set_title(sweep)
        axis.grid(True, alpha=0.3)
        axis.legend(fontsize=7)
    return figure


def _shown(curve: Curve, force: np.ndarray) -> np.ndarray:
    return np.abs(force) if curve.magnitude else force


def _scatter(data: FitData, predictions: List[Tuple[str, Tuple[np.ndarray, ...]]]
             ) -> 'plt.Figure':
    figure, axes = plt.subplots(1, 2, figsize=(11.0, 4.8))
    for axis, index, name in zip(axes, (0, 1), ('fx', 'fy')):
        measured = getattr(data, name)
        mask = np.isfinite(measured)
        for (label, forces), marker in zip(predictions, 'o.x+^'):
            axis.plot(measured[mask], forces[index][mask], marker, markersize=2.5,
                      alpha=0.5, label=label)
        if mask.any():
            low, high = float(measured[mask].min()), float(measured[mask].max())
            axis.plot([low, high], [low, high], 'k-', linewidth=0.8, label='predicted = measured')
        axis.set_xlabel(f'{data.label} {_FORCES[name]} [N]')
        axis.set_ylabel(f'predicted {_FORCES[name]} [N]')
        axis.grid(True, alpha=0.3)
        axis.legend(fontsize=7)
    return figure
