"""
Fit data from bags: the wheels' inputs paired as the node pairs them, with the measured forces.

Reuses the bag tools' reader (``tire_force_node.bag.comparison.load_bag`` with the
``measured`` reference): each slip message with its wheel's latest fresh load and speed,
and the ``W/measured_force`` message of the same stamp (Fx, Fy). Samples without a
measured force keep NaN forces and add no residual. The samples of every wheel and bag are
fitted together: one set of parameters for all of them.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np
from tire_force_node.bag.comparison import load_bag, MEASURED, Window
from tire_force_node.fitting.data import FitData, FitDataError, INPUTS, make_fit_data


def read_bags(paths: Sequence[str], namespace: str = '',
              wheels: Optional[Sequence[str]] = None, speed: Optional[float] = None,
              load_timeout: Optional[float] = None,
              velocity_timeout: Optional[float] = None,
              window: Optional[Window] = None) -> FitData:
    """
    Return the samples and measured forces of ``wheels`` (default: all found) in the bags.

    ``speed`` (m/s) stands in for a missing ``W/velocity`` or one more than
    ``velocity_timeout`` (s) older than the slip, and ``load_timeout`` (s) makes a slip
    without a fresh load stale, as the node's parameters of those names (None: the node's
    defaults; a bag made by the replay records the node's own, which are used instead, as
    in ``tire_force_compare``). ``window`` (from, until) keeps the samples stamped in
    [from, until) s after each bag's first sample, as ``tire_force_compare --from --until``.
    Raises ``tire_force_node.bag.errors.BagError`` naming the file and topic, or
    ``FitDataError``.
    """
    columns: Dict[str, List[np.ndarray]] = {name: [] for name in INPUTS + ('fx', 'fy')}
    stale = unmatched = 0
    used_wheels: List[str] = []
    for path in paths:
        bag = load_bag(Path(path), MEASURED, namespace, wheels, speed, load_timeout,
                       velocity_timeout=velocity_timeout, window=window)
        for wheel in bag.wheels:
            samples = bag.samples[wheel]
            index, measured = bag.reference[wheel]
            found = index >= 0
            for name in INPUTS:
                columns[name].append(getattr(samples, name))
            for name in ('fx', 'fy'):
                force = np.full(index.size, np.nan)
                force[found] = measured.values[name][index[found]]
                columns[name].append(force)
            stale += samples.stale
            unmatched += int(np.count_nonzero(~found))
            if wheel not in used_wheels:
                used_wheels.append(wheel)
    if not any(part.size for part in columns['normal_load']):
        raise FitDataError(f'{", ".join(map(str, paths))}: no slip message with a fresh load '
                           f'in wheels {", ".join(used_wheels)}')
    span = '' if window is None else ', {:g} s to {}'.format(
        window[0], 'the end' if window[1] is None else f'{window[1]:g} s')
    source = (f'bag {", ".join(map(str, paths))} (wheels {", ".join(used_wheels)}, '
              f'measured W/measured_force{span})')
    data = make_fit_data(source, {name: np.concatenate(parts)
                                  for name, parts in columns.items()})
    notes = list(data.notes)
    if stale:
        notes.append(f'{stale} slip message(s) without a fresh load (no sample, as in the '
                     'node)')
    if unmatched:
        notes.append(f'{unmatched} sample(s) without a W/measured_force of the same stamp '
                     '(not fitted)')
    return replace(data, notes=tuple(notes))
