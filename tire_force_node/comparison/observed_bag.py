"""
The instants of an estimated bag with the forces observed from the car's motion.

A bag made by ``tire_force_estimate`` holds, stamped with each joint_states stamp, every
wheel's ``W/slip``, ``W/load``, ``W/velocity``, the axles' ``AXLE/observed_force``
(force.y, vehicle frame), the totals ``vehicle/observed_force`` (m f_x + D on force.x,
m f_y on force.y, I_z r' on torque.z) and, where a wheel's torque is known,
``W/observed_force`` (force.x, wheel frame); its copied ``/joint_states`` gives the
steering angles. An instant is used when all four wheels have a sample (paired as the node
pairs them, :func:`tire_force_node.comparison.bag_comparison.load_bag`) and both axle
forces are observed there. The car's geometry (wheel positions from the CG, wheelbase),
mass and yaw inertia come from the estimator's params file that made the bag. The one
reader of ``tire_force_fit --reference observed`` and ``tire_force_compare --reference
observed``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import reduce
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
from tire_force_node.bag import topics
from tire_force_node.bag.decode import KINDS, read_topics, TopicData
from tire_force_node.bag.errors import BagError
from tire_force_node.bag.joint_columns import joint_columns
from tire_force_node.bag.store import BagReader, deserialize, reading
from tire_force_node.comparison.bag_comparison import load_bag, Window
from tire_force_node.comparison.observed import ObservedInstants
from tire_force_node.estimation.joints import JointReader
from tire_force_node.estimation.parameters import EstimatorConfig
from tire_force_node.messages import conversion, vehicle

#: What the topics of one instant give, per column of :class:`ObservedInstants`.
WHEEL_COLUMNS = ('slip_ratio', 'slip_angle', 'camber', 'normal_load', 'speed')
#: The observed totals' columns (force topic columns): m f_x + D, m f_y, I_z r'.
VEHICLE_COLUMNS = ('fx', 'fy', 'mz')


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
    #: (N, 3) the observed totals, NaN where the bag has none.
    vehicle: Optional[np.ndarray] = None


def add_car_options(parser: Any) -> None:
    """Add ``--params-file`` and ``--joint-states`` (the car of ``--reference observed``)."""
    parser.add_argument('--params-file', metavar='CAR.yaml',
                        help='observed: the estimator params file the bags were estimated '
                        'with (geometry, mass, yaw inertia, wheel inertias), its '
                        'tire_slip_estimator or /** section')
    parser.add_argument('--joint-states', default='/joint_states', metavar='TOPIC',
                        help='observed: the JointState topic of the steering angles '
                        '(default: %(default)s)')


def check_car(config: EstimatorConfig, what: str) -> None:
    """Raise ``ValueError`` unless the car has four wheels and a yaw inertia (``what``: asker)."""
    if len(config.wheels) != 4:
        raise ValueError(f'{what} needs the four wheels of a car, the params file names '
                         f'{len(config.wheels)}: {", ".join(config.wheels)}')
    if not config['vehicle.yaw_inertia'] > 0.0:
        raise ValueError(f'{what}: vehicle.yaw_inertia is 0 (unknown) in the params file: '
                         'the axle lateral forces are not observed without it')


def value_at(data: TopicData, stamps: np.ndarray, column: str) -> np.ndarray:
    """Return ``column`` of ``data`` at each of ``stamps`` (sorted), NaN where it has none."""
    out = np.full(stamps.size, np.nan)
    found = np.searchsorted(data.stamp, stamps)
    inside = found < len(data)
    hit = np.zeros(stamps.size, bool)
    hit[inside] = data.stamp[found[inside]] == stamps[inside]
    out[hit] = data.values[column][found[hit]]
    return out


@dataclass(frozen=True)
class ObservedBagTask:
    """Reading one estimated bag's observed-force instants, as sent to a worker."""

    config: EstimatorConfig
    namespace: str = ''
    joint_states: str = '/joint_states'
    speed: Optional[float] = None
    load_timeout: Optional[float] = None
    velocity_timeout: Optional[float] = None
    window: Optional[Window] = None
    fast: bool = True

    def __call__(self, path: str, _: object = None) -> ObservedColumns:
        """Return the instants of the bag ``path``; raise ``BagError`` naming what is missing."""
        bag_path = Path(path)
        wheels = list(self.config.wheels)
        inputs = load_bag(bag_path, '', self.namespace, wheels, self.speed, self.load_timeout,
                          self.fast, self.velocity_timeout, self.window, outputs=False)
        axle_topics = [topics.wheel_topic(self.namespace, a, 'observed_force')
                       for a in topics.AXLES]
        wheel_topics = [topics.wheel_topic(self.namespace, w, 'observed_force')
                        for w in wheels]
        total = topics.wheel_topic(self.namespace, 'vehicle', 'observed_force')
        with BagReader(bag_path) as bag:
            if not all(topic in bag.topics for topic in axle_topics):
                raise BagError(bag_path, f'no {" and ".join(axle_topics)}: the axle lateral '
                               'forces need the yaw inertia; estimate the bag with '
                               'vehicle.yaw_inertia > 0 (tire_force_estimate --params-file)')
            bag.require({self.joint_states: vehicle.JOINT_STATE}, 'the steering angles')
            wanted = {t: KINDS['force'] for t in axle_topics + wheel_topics + [total]
                      if t in bag.topics}
            data = read_topics(bag, wanted, self.fast, f'reading {bag_path.name}')
            steer_stamps, steering = _steering(bag, self.joint_states, self.config,
                                               self.fast)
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
                fx[:, w] = value_at(data[topic], stamps, 'fx')
        totals = np.column_stack([value_at(data[total], stamps, c) if total in data
                                  else np.full(stamps.size, np.nan) for c in VEHICLE_COLUMNS])
        return ObservedColumns(stamps, wheel, steering[at(steer_stamps)],
                               axles[0].values['fy'][at(axles[0].stamp)],
                               axles[1].values['fy'][at(axles[1].stamp)], fx, dropped,
                               totals.reshape(stamps.size, len(VEHICLE_COLUMNS)))


def _steering(bag: BagReader, topic: str, config: EstimatorConfig, fast: bool = True
              ) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return the sorted joint_states stamps (ns) and road-wheel angles (N, 4), rad.

    ``fast``: in bulk where every message has the same names (``joint_columns``), else
    message by message; the same numbers.
    """
    reader = JointReader(config)
    bulk = joint_columns(bag, topic) if fast else None
    if bulk is not None:
        wheels = reader.read_columns(bulk.names, bulk.velocity, bulk.position)
        usable = wheels.usable.all(axis=1)
        stamp_array, steering = bulk.stamp[usable], wheels.steering[usable]
    else:
        stamp_array, steering = _steering_by_message(bag, topic, reader)
    order = np.argsort(stamp_array, kind='stable')
    steering = steering.reshape(-1, len(config.wheels))[order]
    stamp_array, first = np.unique(stamp_array[order], return_index=True)
    return stamp_array, steering[first]


def _steering_by_message(bag: BagReader, topic: str, reader: JointReader
                         ) -> Tuple[np.ndarray, np.ndarray]:
    """Return the joint_states stamps (ns) and road-wheel angles, in the bag's order."""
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
    return np.array(stamps, dtype=np.int64), np.array(angles)


def instants_of(read: Sequence[ObservedColumns], config: EstimatorConfig, source: str,
                notes: Sequence[str] = (), kind: Any = ObservedInstants) -> Any:
    """
    Return the instants of the bags' columns ``read``, all together, as a ``kind``.

    ``kind`` is :class:`ObservedInstants` or a subclass (the fit's data); the geometry is
    the car's of ``config``, with the wheel positions taken from its CG.
    """
    def joined(name: str) -> np.ndarray:
        return np.concatenate([getattr(bag, name) for bag in read])
    wheel = {name: np.concatenate([bag.wheel[name] for bag in read]) for name in WHEEL_COLUMNS}
    reference = float(config['vehicle.reference_to_cg'])
    return kind(
        source=source, slip_ratio=wheel['slip_ratio'], slip_angle=wheel['slip_angle'],
        wheel_load=wheel['normal_load'], wheel_speed=wheel['speed'], camber=wheel['camber'],
        steering=joined('steering'), x=np.asarray(config.x) - reference,
        y=np.asarray(config.y), cg_to_front_axle=float(config['vehicle.cg_to_front_axle']),
        wheelbase=float(config['vehicle.wheelbase']), front=joined('front'),
        rear=joined('rear'), wheel_fx=joined('wheel_fx'), notes=tuple(notes),
        vehicle=joined('vehicle'), wheels=tuple(config.wheels))
