"""Matplotlib set-up shared by the report writers: a headless backend and atomic saving."""

from __future__ import annotations

import matplotlib

matplotlib.use('Agg')  # reports are written on machines without a display

import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)

from tire_force_node.common.atomic_write import atomic_path, PathLike  # noqa: E402


def save_figure(figure: 'plt.Figure', target: PathLike) -> None:
    """Save ``figure`` as PNG to ``target`` atomically and close it."""
    with atomic_path(target) as tmp:
        figure.savefig(tmp, format='png', dpi=110, bbox_inches='tight')
    plt.close(figure)


__all__ = ['plt', 'save_figure']
