"""
Fit data from estimated bags whose reference is the forces observed from the car's motion.

Each bag's instants are read by the comparison's reader
(:class:`tire_force_node.comparison.observed_bag.ObservedBagTask`: every wheel's inputs
paired as the node pairs them, the steering angles, the observed axle and wheel forces)
and the instants of all bags fitted together: one set of parameters for all of them.
"""

from __future__ import annotations

from typing import List, Optional, Sequence

from tire_force_node.comparison.bag_comparison import Window
from tire_force_node.comparison.fleet import BagFailure, Progress
from tire_force_node.comparison.observed_bag import check_car, instants_of, ObservedBagTask
from tire_force_node.estimation.parameters import EstimatorConfig
from tire_force_node.fitting.bag_source import read_each
from tire_force_node.fitting.data import FitDataError
from tire_force_node.fitting.observed import (check_excitation, DEFAULT_MIN_SPEED,
                                              ObservedFitData, rolling_only,
                                              without_unobserved_fx)


def read_observed_bags(paths: Sequence[str], config: EstimatorConfig, namespace: str = '',
                       joint_states: str = '/joint_states', speed: Optional[float] = None,
                       load_timeout: Optional[float] = None,
                       velocity_timeout: Optional[float] = None,
                       window: Optional[Window] = None, workers: int = 1,
                       scheduler: Optional[str] = None,
                       failures: Optional[List[BagFailure]] = None,
                       progress: Optional[Progress] = None,
                       min_speed: float = DEFAULT_MIN_SPEED) -> ObservedFitData:
    """
    Return the observed-force fit data of the estimated bags, all bags together.

    The pairing settings and ``window`` are those of
    :func:`tire_force_node.fitting.bag_source.read_bags`. Raises ``FitDataError`` (one
    line) for a car without a yaw inertia, a bag without the axle forces (estimated
    without one), without instants, or for data without lateral excitation
    (:func:`check_excitation`); a bag that cannot be read goes to ``failures`` when that
    is a list, as there. Instants with a wheel slower than ``min_speed`` (m/s) are left out
    (:func:`rolling_only`).
    """
    try:
        check_car(config, '--reference observed')
    except ValueError as error:
        raise FitDataError(str(error)) from None
    task = ObservedBagTask(config, namespace, joint_states, speed, load_timeout,
                           velocity_timeout, window)
    read, used, failed = read_each(task, paths, workers, scheduler, failures, progress)
    if not sum(bag.stamp.size for bag in read):
        raise FitDataError(f'{", ".join(used)}: no instant with the inputs of all four wheels '
                           'and both observed axle forces')
    span = '' if window is None else ', {:g} s to {}'.format(
        window[0], 'the end' if window[1] is None else f'{window[1]:g} s')
    notes = [f'left out (failed): {f.error}' for f in failed]
    dropped = sum(bag.dropped for bag in read)
    if dropped:
        notes.append(f'{dropped} instant(s) without a sample of every wheel or both observed '
                     'axle forces (not fitted)')
    data = instants_of(read, config, f'bag {", ".join(used)} (observed axle and wheel '
                       f'forces{span})', notes, ObservedFitData)
    data = without_unobserved_fx(rolling_only(data, min_speed))
    if not len(data.front):
        raise FitDataError(f'{", ".join(used)}: no instant with every wheel at {min_speed:g} '
                           'm/s or faster (--min-speed)')
    check_excitation(data, float(config.mass))
    return data
