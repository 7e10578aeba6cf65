"""
Fit data from estimated bags whose reference is the forces observed from the car's motion.

A bag made by ``tire_force_estimate`` holds, stamped with each joint_states stamp, every
wheel's ``W/slip``, ``W/load``, ``W/velocity``, the axles' ``AXLE/observed_force``
(force.y, vehicle frame) and, where a wheel's torque is known, ``W/observed_force``
(force.x, wheel frame); its copied ``/joint_states`` gives the steering angles. An
instant is used when all four wheels have a sample (paired as the node pairs them) and
both axle forces are observed there. The car's geometry (wheel positions from the CG,
wheelbase) and mass come from the estimator's params file that made the bag.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import reduce
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
from tire_force_node.bag import topics
from tire_force_node.bag.decode import KINDS, read_topics
from tire_force_node.bag.errors import BagError
from tire_force_node.bag.store import BagReader, deserialize, reading
from tire_force_node.comparison.bag_comparison import load_bag, Window
from tire_force_node.comparison.fleet import BagFailure, Progress
from tire_force_node.estimation.joints import JointReader
from tire_force_node.estimation.parameters import EstimatorConfig
from tire_force_node.fitting.bag_source import read_each
from tire_force_node.fitting.data import FitDataError
from tire_force_node.fitting.observed import (check_excitation, DEFAULT_MIN_SPEED,
                                              ObservedFitData, rolling_only,
                                              without_unobserved_fx)
from tire_force_node.messages import conversion, vehicle

#: What the topics of one instant give, per column of :class:`ObservedFitData`.
WHEEL_COLUMNS = ('slip_ratio', 'slip_angle', 'camber', 'normal_load', 'speed')


@dataclass
class ObservedColumns:
    """One bag's instants: (N,) stamps, (N, 4) wheel inputs, (N,) axle forces."""

    stamp: np.ndarray
    wheel: Dict[str, np.ndarray]
    steering: np.ndarray
    front: np.ndarray
    rear: np.ndarray
    wheel_fx: np.ndarray
    dropped: int


@dataclass(frozen=True)
class ObservedBagTask:
    """Reading one estimated bag for the observed-force fit, as sent to a worker."""

    config: EstimatorConfig
    namespace: str = ''
    joint_states: str = '/joint_states'
    speed: Optional[float] = None
    load_timeout: Optional[float] = None
    velocity_timeout: Optional[float] = None
    window: Optional[Window] = None

    def __call__(self, path: str, _: object = None) -> ObservedColumns:
        """Return the instants of the bag ``path``; raise ``BagError`` naming what is missing."""
        bag_path = Path(path)
        wheels = list(self.config.wheels)
        inputs = load_bag(bag_path, '', self.namespace, wheels, self.speed, self.load_timeout,
                          velocity_timeout=self.velocity_timeout, window=self.window)
        axle_topics = [topics.wheel_topic(self.namespace, a, 'observed_force')
                       for a in topics.AXLES]
        wheel_topics = [topics.wheel_topic(self.namespace, w, 'observed_force')
                        for w in wheels]
        with BagReader(bag_path) as bag:
            if not all(topic in bag.topics for topic in axle_topics):
                raise BagError(bag_path, f'no {" and ".join(axle_topics)}: the axle lateral '
                               'forces need the yaw inertia; estimate the bag with '
                               'vehicle.yaw_inertia > 0 (tire_force_estimate --params-file)')
            bag.require({self.joint_states: vehicle.JOINT_STATE}, 'the steering angles')
            wanted = {t: KINDS['force'] for t in axle_topics + wheel_topics if t in bag.topics}
            data = read_topics(bag, wanted, True, f'reading {bag_path.name}')
            steer_stamps, steering = _steering(bag, self.joint_states, self.config)
        samples = [inputs.samples[w] for w in wheels]
        axles = [data[t] for t in axle_topics]
        stamps = reduce(np.intersect1d, [s.stamp for s in samples]
                        + [a.stamp for a in axles] + [steer_stamps])
        dropped = max(len(s) for s in samples) - stamps.size

        def at(stamp: np.ndarray) -> np.ndarray:
            return np.searchsorted(stamp, stamps)
        wheel = {name: np.column_stack([getattr(s, name)[at(s.stamp)] for s in samples])
                 for name in WHEEL_COLUMNS}
        fx = np.full((stamps.size, len(wheels)), np.nan)
        for w, topic in enumerate(wheel_topics):
            if topic in data:
                found = np.searchsorted(data[topic].stamp, stamps)
                inside = found < len(data[topic])
                hit = np.zeros(stamps.size, bool)
                hit[inside] = data[topic].stamp[found[inside]] == stamps[inside]
                fx[hit, w] = data[topic].values['fx'][found[hit]]
        return ObservedColumns(stamps, wheel, steering[at(steer_stamps)],
                               axles[0].values['fy'][at(axles[0].stamp)],
                               axles[1].values['fy'][at(axles[1].stamp)], fx, dropped)


def _steering(bag: BagReader, topic: str, config: EstimatorConfig
              ) -> Tuple[np.ndarray, np.ndarray]:
    """Return the sorted joint_states stamps (ns) and road-wheel angles (N, 4), rad."""
    reader = JointReader(config)
    stamps: List[int] = []
    angles: List[np.ndarray] = []
    for _, _, raw in bag.messages([topic]):
        with reading(bag.path, topic):
            msg = deserialize(raw, bag.topics[topic])
        try:
            stamp, names, velocity, position = vehicle.joint_state_from_msg(msg)
        except conversion.InputError:
            continue  # the estimate wrote no sample for it either
        joints = reader.read(names, velocity, position)
        if joints.usable.all():
            stamps.append(stamp)
            angles.append(joints.steering)
    stamp_array = np.array(stamps, dtype=np.int64)
    order = np.argsort(stamp_array, kind='stable')
    steering = np.array(angles).reshape(-1, len(config.wheels))[order]
    stamp_array, first = np.unique(stamp_array[order], return_index=True)
    return stamp_array, steering[first]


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
    line) for a bag without the axle forces (no yaw inertia), without instants, or for
    data without lateral excitation (:func:`check_excitation`); a bag that cannot be read
    goes to ``failures`` when that is a list, as there. Instants with a wheel slower than
    ``min_speed`` (m/s) are left out (:func:`rolling_only`).
    """
    if len(config.wheels) != 4:
        raise FitDataError(f'--reference observed needs the four wheels of a car, the params '
                           f'file names {len(config.wheels)}: {", ".join(config.wheels)}')
    if not config['vehicle.yaw_inertia'] > 0.0:
        raise FitDataError('--reference observed: vehicle.yaw_inertia is 0 (unknown) in the '
                           'params file: the axle lateral forces are not observed without it')
    task = ObservedBagTask(config, namespace, joint_states, speed, load_timeout,
                           velocity_timeout, window)
    read, used, failed = read_each(task, paths, workers, scheduler, failures, progress)
    if not sum(bag.stamp.size for bag in read):
        raise FitDataError(f'{", ".join(used)}: no instant with the inputs of all four wheels '
                           'and both observed axle forces')

    def joined(name: str) -> np.ndarray:
        return np.concatenate([getattr(bag, name) for bag in read])
    wheel = {name: np.concatenate([bag.wheel[name] for bag in read]) for name in WHEEL_COLUMNS}
    span = '' if window is None else ', {:g} s to {}'.format(
        window[0], 'the end' if window[1] is None else f'{window[1]:g} s')
    notes = [f'left out (failed): {f.error}' for f in failed]
    dropped = sum(bag.dropped for bag in read)
    if dropped:
        notes.append(f'{dropped} instant(s) without a sample of every wheel or both observed '
                     'axle forces (not fitted)')
    reference = float(config['vehicle.reference_to_cg'])
    data = ObservedFitData(
        source=f'bag {", ".join(used)} (observed axle and wheel forces{span})',
        slip_ratio=wheel['slip_ratio'], slip_angle=wheel['slip_angle'],
        wheel_load=wheel['normal_load'], wheel_speed=wheel['speed'], camber=wheel['camber'],
        steering=joined('steering'), x=np.asarray(config.x) - reference,
        y=np.asarray(config.y), cg_to_front_axle=float(config['vehicle.cg_to_front_axle']),
        wheelbase=float(config['vehicle.wheelbase']), front=joined('front'),
        rear=joined('rear'), wheel_fx=joined('wheel_fx'), notes=tuple(notes))
    data = without_unobserved_fx(rolling_only(data, min_speed))
    if not len(data.front):
        raise FitDataError(f'{", ".join(used)}: no instant with every wheel at {min_speed:g} '
                           'm/s or faster (--min-speed)')
    check_excitation(data, float(config.mass))
    return data
