"""
Models ranked against the forces observed from the car's motion (``--reference observed``).

Each bag's work (:class:`ObservedCompareTask`) reads its instants with the fit's reader
(:class:`tire_force_node.comparison.observed_bag.ObservedBagTask`), evaluates every model
once over the four wheels (:class:`tire_force_node.comparison.observed.ObservedInstants`)
and returns small tables (:class:`ObservedBagResult`): per quantity and model the error
sums (``metrics.ErrorSums``) of

* each axle's lateral force (N) against the observed one;
* the accelerations the model predicts against the measured ones: ``a_y = sum Fy / m``
  against ``m f_y / m`` (``vehicle/observed_force`` force.y), ``r' = M / I_z`` against
  ``I_z r' / I_z`` (its torque.z), ``a_x = (sum Fx - D) / m`` against ``f_x`` (its force.x
  less D: the drag the observation added, so the error is ``(sum Fx - force.x) / m``);
* each observed wheel Fx (N);

and the plot's data: the observed axle forces' occupied cells against the axle's mean slip
angle, and per slip-angle bin the sums of the observed and each model's axle force. With
``measured`` the bag's ``W/measured_force`` of the four wheels is set against the observed
forces as if it were a model (a wheel force transducer's, or the simulator's true forces):
how well the observation recovers them. The tables of many bags merge exactly.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
import math
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from tire_force_node.bag import topics
from tire_force_node.bag.decode import KINDS, read_topics
from tire_force_node.bag.errors import BagError, ToolError
from tire_force_node.bag.store import BagReader
from tire_force_node.common.wheel_parameters import wheel_models_from_values
from tire_force_node.comparison.decimate import occupied_cells
from tire_force_node.comparison.metrics import error_stats, ErrorSums, merge
from tire_force_node.comparison.model_spec import built, ModelSpec
from tire_force_node.comparison.observed import (excitation_problem, lateral_sum_squares,
                                                 ObservedInstants)
from tire_force_node.comparison.observed_bag import instants_of, ObservedBagTask, value_at
from tire_force_node.comparison.summary import FORCE_CELL, SLIP_CELLS
from tire_force_node.models import TireModel

OBSERVED = 'observed'
#: The label of the bags' own W/measured_force set against the observed forces.
MEASURED_LABEL = 'measured (W/measured_force)'
#: The compared quantities: key, name, unit.
QUANTITIES = (('front', 'front axle Fy', 'N'), ('rear', 'rear axle Fy', 'N'),
              ('a_y', 'a_y', 'm/s²'), ('yaw_acceleration', "r'", 'rad/s²'),
              ('a_x', 'a_x', 'm/s²'), ('wheel_fx', 'wheel Fx', 'N'))
AXLES = ('front', 'rear')
#: Width of the plot's slip-angle bins, rad.
SLIP_BIN = 0.002
#: (bins, instants, sum of force N) of one axle's force per slip-angle bin.
Curve = Tuple[np.ndarray, np.ndarray, np.ndarray]


@dataclass(frozen=True)
class Car:
    """What the accelerations need: mass kg, yaw inertia kg m^2, 1/2 rho CdA kg/m."""

    mass: float
    yaw_inertia: float
    drag: float


@dataclass
class ObservedBagResult:
    """One bag's comparison against the observed forces as small tables (see module)."""

    path: str
    labels: List[str]
    instants: int
    #: (instants, sum of squares N^2) of the observed lateral force: the excitation.
    lateral: Tuple[int, float]
    #: (quantity, label) -> error sums, model minus observed.
    sums: Dict[Tuple[str, str], ErrorSums]
    #: quantity -> (count, sum of squares) of the observed or measured value (its scale).
    scale: Dict[str, Tuple[int, float]]
    #: axle -> occupied (slip angle, observed force) cells (``decimate.occupied_cells``).
    cells: Dict[str, np.ndarray]
    #: (axle, 'observed' or a label) -> the force per slip-angle bin.
    curves: Dict[Tuple[str, str], Curve]
    notes: List[str] = field(default_factory=list)
    seconds: float = 0.0


def _binned(slip: np.ndarray, force: np.ndarray) -> Curve:
    """Return the bins of ``slip`` (rad), their counts and force sums (finite values only)."""
    used = np.isfinite(slip) & np.isfinite(force)
    key = np.floor(slip[used] / SLIP_BIN).astype(np.int64)
    bins, where = np.unique(key, return_inverse=True)
    return bins, np.bincount(where, minlength=bins.size).astype(np.int64), \
        np.bincount(where, force[used], minlength=bins.size)


def merge_curves(parts: Sequence[Curve]) -> Curve:
    """Return the curve of all parts' instants."""
    bins = np.unique(np.concatenate([p[0] for p in parts]))
    counts = np.zeros(bins.size, np.int64)
    sums = np.zeros(bins.size)
    for part_bins, part_counts, part_sums in parts:
        index = np.searchsorted(bins, part_bins)
        counts[index] += part_counts
        sums[index] += part_sums
    return bins, counts, sums


def predicted(data: ObservedInstants, car: Car,
              forces: Tuple[np.ndarray, np.ndarray, np.ndarray]) -> Dict[str, np.ndarray]:
    """Return every quantity of wheel forces ``forces`` (Fx, Fy, Mz (N, 4)) at ``data``."""
    sum_x, sum_y, moment = data.body_sums(*forces)
    front, rear = data.single_track(sum_y, moment)
    return {'front': front, 'rear': rear, 'a_y': sum_y / car.mass,
            'yaw_acceleration': moment / car.yaw_inertia,
            'a_x': (sum_x - _drag(data, car)) / car.mass, 'wheel_fx': forces[0]}


def _drag(data: ObservedInstants, car: Car) -> np.ndarray:
    """Return the drag D = 1/2 rho CdA v |v| of each instant (v: the wheels' mean speed), N."""
    speed = data.wheel_speed.mean(axis=1)
    return car.drag * speed * np.abs(speed)


def observed_values(data: ObservedInstants, car: Car) -> Dict[str, np.ndarray]:
    """Return every quantity as observed or measured at ``data`` (NaN where absent)."""
    totals = data.vehicle if data.vehicle is not None \
        else np.full((len(data.front), 3), np.nan)
    return {'front': data.front, 'rear': data.rear, 'a_y': totals[:, 1] / car.mass,
            'yaw_acceleration': totals[:, 2] / car.yaw_inertia,
            'a_x': (totals[:, 0] - _drag(data, car)) / car.mass,
            'wheel_fx': data.wheel_fx}


def bag_tables(path: str, data: ObservedInstants,
               candidates: Mapping[str, Tuple[np.ndarray, np.ndarray, np.ndarray]],
               car: Car, notes: Sequence[str] = ()) -> ObservedBagResult:
    """Return the tables of ``candidates`` ({label: wheel Fx, Fy, Mz (N, 4)}) at ``data``."""
    observed = observed_values(data, car)
    sums: Dict[Tuple[str, str], ErrorSums] = {}
    slips = dict(zip(AXLES, data.axle_slip_angles()))
    curves = {(axle, OBSERVED): _binned(slips[axle], observed[axle]) for axle in AXLES}
    for label, forces in candidates.items():
        values = predicted(data, car, forces)
        for key, _, _ in QUANTITIES:
            used = np.isfinite(observed[key]) & np.isfinite(values[key])
            sums[key, label] = error_stats(values[key][used], observed[key][used])
        for axle in AXLES:
            curves[axle, label] = _binned(slips[axle], values[axle])
    scale = {}
    for key, _, _ in QUANTITIES:
        value = observed[key][np.isfinite(observed[key])]
        scale[key] = (int(value.size), float(np.einsum('i,i->', value, value)))
    cells = {}
    for axle in AXLES:
        used = np.isfinite(slips[axle]) & np.isfinite(observed[axle])
        cells[axle] = occupied_cells(np.zeros(int(used.sum()), np.int64), slips[axle][used],
                                     SLIP_CELLS['fy'][1], observed[axle][used], FORCE_CELL)
    return ObservedBagResult(path, list(candidates), len(data.front),
                             lateral_sum_squares(data.front, data.rear), sums, scale, cells,
                             curves, list(notes))


@dataclass(frozen=True)
class ObservedCompareTask:
    """One bag's comparison against the observed forces, as sent to a worker."""

    reader: ObservedBagTask
    models: Tuple[Tuple[str, ModelSpec], ...]
    car: Car
    #: Also set the bag's W/measured_force against the observed forces.
    measured: bool = False
    #: Threads evaluating the models (the cores a bag has to itself; no result changes).
    threads: int = 1
    #: Per label its variant's wheel and axle overrides ((SCOPE.MODEL.PARAM, value), ...).
    overrides: Tuple[Tuple[str, Tuple[Tuple[str, Any], ...]], ...] = ()

    def _wheel_models(self, label: str, spec: ModelSpec) -> Union[TireModel, List[TireModel]]:
        """Return the label's model, or its model per wheel where it has overrides."""
        shared = built(spec)
        found = dict(self.overrides).get(label)
        if not found:
            return shared
        wheels = self.reader.config.wheels
        own = wheel_models_from_values(
            {**{f'{shared.NAME}.{k}': v for k, v in shared.parameters.items()}, **dict(found)},
            shared.NAME, wheels, shared)
        return [own.get(wheel, shared) for wheel in wheels]

    def __call__(self, path: str, _: object = None) -> ObservedBagResult:
        """Read the bag ``path`` and return its tables; raise ``BagError`` if unusable."""
        columns = self.reader(path)
        if not columns.stamp.size:
            raise BagError(path, 'no instant with the inputs of all four wheels and both '
                           'observed axle forces')
        data = instants_of([columns], self.reader.config, path)
        with ThreadPoolExecutor(max(self.threads, 1)) as pool:  # numpy leaves the GIL
            candidates = dict(zip([label for label, _ in self.models], pool.map(
                lambda item: data.wheel_forces(self._wheel_models(*item)), self.models)))
        if self.measured:
            candidates[MEASURED_LABEL] = self._measured(path, columns.stamp)
        notes = [f'{path}: {columns.dropped} instant(s) without a sample of every wheel or '
                 'both observed axle forces (not compared)'] if columns.dropped else []
        return bag_tables(path, data, candidates, self.car, notes)

    def _measured(self, path: str, stamps: np.ndarray
                  ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the bag's W/measured_force (Fx, Fy, Mz (N, 4)) at ``stamps``, NaN absent."""
        wheels = self.reader.config.wheels
        wanted = {topics.wheel_topic(self.reader.namespace, w, 'measured_force'): w
                  for w in wheels}
        with BagReader(Path(path)) as bag:
            bag.require({t: topics.TOPIC_TYPES['measured_force'] for t in wanted},
                        'the measured forces (--with-measured)')
            data = read_topics(bag, {t: KINDS['force'] for t in wanted}, self.reader.fast,
                               f'reading {Path(path).name}')
        out = tuple(np.full((stamps.size, len(wheels)), np.nan) for _ in range(3))
        for w, topic in enumerate(wanted):
            for column, name in zip(out, ('fx', 'fy', 'mz')):
                column[:, w] = value_at(data[topic], stamps, name)
        return out


@dataclass
class ObservedSummary:
    """The report's tables over the bags (see :func:`merge_observed`)."""

    bags: List[str]
    labels: List[str]
    instants: int
    #: (scope 'all' or a bag, quantity, label) -> error sums.
    sums: Dict[Tuple[str, str, str], ErrorSums]
    scale: Dict[str, Tuple[int, float]]
    cells: Dict[str, np.ndarray]
    curves: Dict[Tuple[str, str], Curve]
    notes: List[str]
    failed: List[Tuple[str, str]] = field(default_factory=list)
    window: Optional[Tuple[float, Optional[float]]] = None
    reference: str = OBSERVED
    #: The tool's output lines of node-output checks: none against observed forces.
    recorded_checks: List[Dict[str, object]] = field(default_factory=list)

    def ranked(self) -> List[str]:
        """Return the labels by the RMSE of both axles' lateral forces, best first."""
        def both(label: str) -> float:
            total = merge(self.sums['all', axle, label] for axle in AXLES)
            return total.rmse if total.count else math.inf
        return sorted(self.labels, key=both)


def merge_observed(results: Sequence[ObservedBagResult], mass: float,
                   failed: Sequence[Tuple[str, str]] = (),
                   window: Optional[Tuple[float, Optional[float]]] = None) -> ObservedSummary:
    """
    Return the tables over ``results`` (in the bags' order), or raise ``ToolError``.

    Refused (one line) when the observed lateral forces of all bags together excite no
    tyre parameter (``observed.excitation_problem``): a ranking there means nothing.
    """
    count = sum(r.lateral[0] for r in results)
    squares = math.fsum(r.lateral[1] for r in results)
    problem = excitation_problem(', '.join(r.path for r in results), count, squares, mass)
    if problem:
        raise ToolError(problem)
    labels = results[0].labels
    sums: Dict[Tuple[str, str, str], ErrorSums] = {}
    for key, _, _ in QUANTITIES:
        for label in labels:
            sums['all', key, label] = merge(r.sums[key, label] for r in results)
            for r in results:
                sums[r.path, key, label] = r.sums[key, label]
    scale = {key: (sum(r.scale[key][0] for r in results),
                   math.fsum(r.scale[key][1] for r in results)) for key, _, _ in QUANTITIES}
    return ObservedSummary(
        [r.path for r in results], list(labels), sum(r.instants for r in results), sums,
        scale, {axle: np.unique(np.concatenate([r.cells[axle] for r in results]))
                for axle in AXLES},
        {key: merge_curves([r.curves[key] for r in results]) for key in results[0].curves},
        [n for r in results for n in r.notes], list(failed), window)
