"""
The offline comparison: every model evaluated on a bag's recorded inputs, against a reference.

``load_bag`` reads one bag (inputs paired as the node pairs them, the reference topic, the
node's recorded outputs and the replay's record of the active model); ``summarize``
evaluates each model once over each wheel's samples (vectorized) and returns the bag's
small tables (``summary.BagResult``): error sums per wheel, linear-region counts, the
plots' decimated data. The reference is a model (any name or
variant), ``measured`` (``W/measured_force``) or ``recorded`` (the node's ``W/force``),
matched to the samples by stamp. When the bag holds the node's outputs, they are checked
against the offline evaluation of the model that was active at each stamp. A label (or the
reference) may give some wheels their own model (a variant's wheel and axle overrides).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from itertools import repeat
import json
import math
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from tire_force_node.bag import topics
from tire_force_node.bag.decode import KINDS, read_topics, TOPIC_KINDS, TopicData
from tire_force_node.bag.errors import BagError
from tire_force_node.bag.samples import match_stamps, pair_inputs, WheelSamples
from tire_force_node.bag.store import BagReader, deserialize, reading
from tire_force_node.common.wheel_parameters import wheel_models_from_values
from tire_force_node.comparison import truth
from tire_force_node.comparison.decimate import envelope, occupied_cells, SparseHistogram
from tire_force_node.comparison.metrics import (component, COMPONENTS, error_stats, ErrorSums,
                                                linear_region)
from tire_force_node.comparison.peaks import PeakGrid, sample_grid
from tire_force_node.comparison.report import time_series_png
from tire_force_node.comparison.summary import (BagResult, ERROR_BIN, FORCE_CELL, load_bin,
                                                LoadBins, SLIP_CELLS, WheelEnvelope)
from tire_force_node.messages.conversion import NS_PER_S
from tire_force_node.models import make_model, MODEL_NAMES, TireModel

MEASURED = 'measured'
NO_SAMPLES = 'no usable samples: every slip message was excluded or has no load within ' \
    'load_timeout'
RECORDED = 'recorded'
#: The node's defaults of its ``speed`` (m/s), ``load_timeout`` and ``velocity_timeout``
#: (s) parameters.
DEFAULT_SPEED = 15.0
DEFAULT_LOAD_TIMEOUT = 0.1
DEFAULT_VELOCITY_TIMEOUT = 0.5
#: Columns of a force topic, in conversion.wrench_from_msg order.
FORCE_COLUMNS = ('fx', 'fy', 'fz', 'mz')
#: A time window (from, until) in s from a bag's first sample; until None: to the end.
Window = Tuple[float, Optional[float]]


@dataclass(frozen=True)
class ModelRecord:
    """The node's model from ``from_stamp_ns`` on, as the replay recorded it."""

    from_stamp_ns: int
    model: str
    parameters: Mapping[str, Any]
    speed: Optional[float] = None
    load_timeout: Optional[float] = None
    #: None in a record made before the node had the parameter.
    velocity_timeout: Optional[float] = None
    #: The node's wheel and axle overrides of the model's parameters, and its wheels.
    overrides: Mapping[str, Any] = field(default_factory=dict)
    wheels: Tuple[str, ...] = ()

    def build(self) -> TireModel:
        """Return the model with the node's parameter values."""
        return make_model(self.model, **dict(self.parameters))

    def build_for(self, wheel: str) -> TireModel:
        """Return the model ``wheel`` was computed with: the node's overrides resolved."""
        shared = self.build()
        if not self.overrides:
            return shared
        values = {**{f'{self.model}.{k}': v for k, v in self.parameters.items()},
                  **self.overrides}
        return wheel_models_from_values(values, self.model, self.wheels, shared).get(
            wheel, shared)


@dataclass
class BagInputs:
    """What one bag gives the comparison."""

    path: Path
    wheels: List[str]
    samples: Dict[str, WheelSamples]
    #: Per wheel: (index of the reference message for each sample or -1, reference data).
    reference: Dict[str, Tuple[np.ndarray, TopicData]] = field(default_factory=dict)
    recorded: Dict[str, TopicData] = field(default_factory=dict)
    records: List[ModelRecord] = field(default_factory=list)
    #: Lines for the reader about this bag (e.g. an option the bag's record overrides, the
    #: messages a topic excluded).
    notes: List[str] = field(default_factory=list)
    #: Per wheel: the simulated truth (W/true_slip, W/true_load), when the bag has it.
    truth: Dict[str, Tuple[TopicData, TopicData]] = field(default_factory=dict)


def parse_model_records(path: Path, messages: Sequence[bytes]) -> List[ModelRecord]:
    """Return the replay's model records (std_msgs/String holding JSON), by stamp."""
    records = []
    for raw in messages:
        with reading(path, topics.MODEL_RECORD_TOPIC):
            text = deserialize(raw, topics.STRING).data
        try:
            item = json.loads(text)
            records.append(ModelRecord(int(item['from_stamp_ns']), str(item['model']),
                                       dict(item.get('parameters', {})),
                                       _setting(item, 'speed'), _setting(item, 'load_timeout'),
                                       _setting(item, 'velocity_timeout'),
                                       dict(item.get('overrides', {})),
                                       tuple(item.get('wheels', ()))))
        except (ValueError, KeyError, TypeError) as error:
            raise BagError(path, f'bad model record {text[:80]!r}: {error}',
                           topics.MODEL_RECORD_TOPIC) from None
    return sorted(records, key=lambda r: r.from_stamp_ns)


def _setting(item: Mapping[str, Any], name: str) -> Optional[float]:
    """Return a model record's ``speed`` or a timeout (None if absent); check it."""
    value = item.get(name)
    if value is None:
        return None
    value = float(value)
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f'{name} {value!r} is not a finite number >= 0')
    return value


def _node_setting(path: Path, name: str, given: Optional[float], recorded: Optional[float],
                  default: float, unit: str, notes: List[str]) -> float:
    """Return the value of the node's ``name`` to pair with: the bag's record first."""
    if recorded is None:
        return default if given is None else given
    if given is not None and given != recorded:
        option = '--' + name.replace('_', '-')
        notes.append(f'{path}: {option} {given:g} {unit} not used: the bag records the '
                     f"node's own {name} {recorded:g} {unit} ({topics.MODEL_RECORD_TOPIC})")
    return recorded


def load_bag(path: Path, reference: str, namespace: str = '',
             wheels: Optional[Sequence[str]] = None, speed: Optional[float] = None,
             load_timeout: Optional[float] = None, fast: bool = True,
             velocity_timeout: Optional[float] = None, window: Optional[Window] = None,
             require_samples: bool = True, outputs: bool = True) -> BagInputs:
    """
    Read one bag for the comparison; raise ``BagError`` naming the file and topic.

    ``speed`` (m/s), ``load_timeout`` and ``velocity_timeout`` (s) are the node's
    parameters used to pair the inputs (None: the node's defaults). A bag's model record
    (made by the replay) gives the node's own values, which take precedence: the pairing
    must follow what the node did; a note in ``notes`` says when a given value is not
    used. A record older than the node's ``velocity_timeout`` has none: it is paired as a
    bag without a record. ``window`` keeps only the samples stamped in [from, until) s
    after the bag's first sample (paired before the cut, so a sample's load may precede it).
    ``require_samples``: raise ``BagError`` when no wheel has a sample (off for a part of a
    bag's wheels: the whole bag is checked, ``NO_SAMPLES``; never with a window).
    ``outputs`` False leaves the node's ``W/force`` and the simulated truth unread (the
    inputs alone are wanted).
    """
    with BagReader(path) as bag:
        found = topics.wheels_in(list(bag.topics), namespace)
        chosen = list(wheels or found or topics.DEFAULT_WHEELS)
        kinds = ['slip', 'load']
        if reference == MEASURED:
            kinds.append('measured_force')
        if reference == RECORDED:
            kinds.append('force')
        bag.require(topics.expected_topics(namespace, chosen, kinds),
                    'the expected topics', '--namespace or --wheels')
        optional = [kind for kind in ('velocity', 'force') + truth.TRUTH_KINDS
                    if kind not in kinds and (outputs or kind == 'velocity')]
        wanted = {topic: KINDS[TOPIC_KINDS[kind]]
                  for kind in kinds + optional for wheel in chosen
                  for topic in [topics.wheel_topic(namespace, wheel, kind)]
                  if topic in bag.topics}
        data = read_topics(bag, wanted, fast, f'reading {path.name}')
        records = []
        if topics.MODEL_RECORD_TOPIC in bag.topics:
            bag.require_type(topics.MODEL_RECORD_TOPIC, topics.STRING)
            records = parse_model_records(
                path, [raw for _, _, raw in bag.messages([topics.MODEL_RECORD_TOPIC])])
    inputs = BagInputs(path, chosen, {}, records=records)
    first = records[0] if records else ModelRecord(0, '', {})
    speed = _node_setting(path, 'speed', speed, first.speed, DEFAULT_SPEED, 'm/s',
                          inputs.notes)
    load_timeout = _node_setting(path, 'load_timeout', load_timeout, first.load_timeout,
                                 DEFAULT_LOAD_TIMEOUT, 's', inputs.notes)
    velocity_timeout = _node_setting(path, 'velocity_timeout', velocity_timeout,
                                     first.velocity_timeout, DEFAULT_VELOCITY_TIMEOUT, 's',
                                     inputs.notes)
    for wheel in chosen:
        def topic(kind: str) -> Optional[TopicData]:
            return data.get(topics.wheel_topic(namespace, wheel, kind))
        inputs.samples[wheel] = pair_inputs(wheel, topic('slip'), topic('load'),
                                            topic('velocity'), load_timeout, speed,
                                            velocity_timeout)
        source = {MEASURED: 'measured_force', RECORDED: 'force'}.get(reference)
        if source:
            inputs.reference[wheel] = (match_stamps(inputs.samples[wheel], topic(source)),
                                       topic(source))
        if topic('force') is not None:
            inputs.recorded[wheel] = topic('force')
        if topic('true_slip') is not None and topic('true_load') is not None:
            inputs.truth[wheel] = (topic('true_slip'), topic('true_load'))
    # Only the counts of the topics are kept: the inputs' arrays are in the samples now.
    inputs.notes += [f'{path}: topic {d.topic}: excluded {d.excluded} of {d.total} messages '
                     f'({d.reason})' for d in data.values() if d.excluded]
    if require_samples and not any(len(samples) for samples in inputs.samples.values()):
        raise BagError(path, f'{NO_SAMPLES} {load_timeout:g} s')
    if window is not None:
        _keep_window(inputs, window)
    return inputs


def _keep_window(inputs: BagInputs, window: Window) -> None:
    """Keep the samples (and node outputs) of ``inputs`` stamped inside ``window``."""
    first = min(int(s.stamp[0]) for s in inputs.samples.values() if len(s))
    low = first + int(round(window[0] * NS_PER_S))
    high = None if window[1] is None else first + int(round(window[1] * NS_PER_S))

    def inside(stamp: np.ndarray) -> np.ndarray:
        return (stamp >= low) & (stamp < high) if high is not None else stamp >= low
    for wheel, samples in inputs.samples.items():
        keep = inside(samples.stamp)
        inputs.samples[wheel] = samples.select(keep)
        if wheel in inputs.reference:
            index, data = inputs.reference[wheel]
            inputs.reference[wheel] = (index[keep], data)
        if wheel in inputs.recorded:
            data = inputs.recorded[wheel]
            mask = inside(data.stamp)
            inputs.recorded[wheel] = replace(data, stamp=data.stamp[mask], values={
                name: column[mask] for name, column in data.values.items()})
    if not any(len(samples) for samples in inputs.samples.values()):
        until = 'the end' if window[1] is None else f'{window[1]:g} s'
        raise BagError(inputs.path, f'no samples from {window[0]:g} s to {until} after its '
                       'first sample')


def _reference_forces(bag: BagInputs, wheel: str, reference_model: Optional[TireModel],
                      samples: WheelSamples) -> Tuple[Dict[str, np.ndarray], np.ndarray]:
    """Return the reference (fx, fy, mz; NaN where none) and the mask of samples with one."""
    if reference_model is not None:
        forces = reference_model.forces(samples.slip_ratio, samples.slip_angle,
                                        samples.normal_load, samples.speed, samples.camber)
        return {c: component(forces, c) for c in COMPONENTS}, np.ones(len(samples), bool)
    index, data = bag.reference[wheel]
    values = {}
    for name in COMPONENTS:
        values[name] = np.full(index.size, np.nan)
        values[name][index >= 0] = data.values[name][index[index >= 0]]
    return values, ~np.isnan(values['fx'])


def _node_outputs_of(bag: BagInputs, wheel: str) -> Optional[Dict[str, np.ndarray]]:
    """Return the node's recorded outputs per sample of ``wheel`` (NaN where none)."""
    outputs = bag.recorded.get(wheel)
    if outputs is None:
        return None
    samples = bag.samples[wheel]
    index = match_stamps(samples, outputs)
    columns = {}
    for name in ('fx', 'fy'):
        columns[name] = np.full(len(samples), np.nan)
        columns[name][index >= 0] = outputs.values[name][index[index >= 0]]
    return columns


def _peak_grids(bag: BagInputs, models: Mapping[Any, TireModel],
                pool: ThreadPoolExecutor) -> Dict[Any, PeakGrid]:
    """Return each model's peak grid over every wheel's samples of ``bag`` (in ``pool``)."""
    every = [s for s in bag.samples.values() if len(s)]
    if not every:
        return {}
    inputs = [np.concatenate([getattr(s, n) for s in every])
              for n in ('normal_load', 'speed', 'camber')]
    grid = sample_grid(*inputs)
    return dict(zip(models, pool.map(lambda model: PeakGrid(model, grid), models.values())))


@dataclass
class ModelTables:
    """One model's tables over one wheel's samples (see ``summarize``)."""

    sums: Dict[str, ErrorSums]
    linear: int
    errors: Dict[str, SparseHistogram]
    series: Dict[str, np.ndarray]


def _model_tables(model: TireModel, grid: Optional[PeakGrid], samples: WheelSamples,
                  ref: Mapping[str, np.ndarray], has_ref: np.ndarray) -> ModelTables:
    """Evaluate ``model`` on ``samples``; return its errors against ``ref`` (N, N*m)."""
    every = bool(np.all(has_ref))

    def picked(values: np.ndarray) -> np.ndarray:
        return values if every else values[has_ref]
    forces = model.forces(samples.slip_ratio, samples.slip_angle, samples.normal_load,
                          samples.speed, samples.camber)
    inside = linear_region(model, forces, samples.normal_load, samples.speed, samples.camber,
                           grid)
    return ModelTables(
        {name: error_stats(picked(component(forces, name)), picked(ref[name]))
         for name in COMPONENTS},
        int(np.count_nonzero(inside[has_ref])),
        {f: SparseHistogram.of(picked(component(forces, f) - ref[f]), ERROR_BIN)
         for f in ('fx', 'fy')},
        {f: component(forces, f) for f in ('fx', 'fy')})


#: Per label (or the reference's name) the wheels with a model of their own.
WheelModels = Mapping[str, Mapping[str, TireModel]]


def summarize(bag: BagInputs, models: Mapping[str, TireModel], reference: str,
              reference_model: Optional[TireModel] = None, draw: bool = True,
              threads: int = 1, wheel_models: Optional[WheelModels] = None) -> BagResult:
    """
    Evaluate ``models`` ({label: model}) on ``bag`` against ``reference``; return the tables.

    The wheels are done one after the other, so only one wheel's forces are held at once;
    a wheel's models are evaluated in ``threads`` threads (numpy leaves the interpreter
    lock while it computes), each model's tables by itself, so the result is the same for
    any number. With ``draw`` the time-series figure is drawn, else its envelopes are
    returned (for a bag done in parts: ``summary.merge_parts``). ``wheel_models``: the
    wheels that a label (or ``reference``) computes with a model of their own.
    """
    with ThreadPoolExecutor(max(threads, 1)) as pool:
        return _summarize(bag, models, reference, reference_model, draw, pool,
                          wheel_models or {})


def _summarize(bag: BagInputs, models: Mapping[str, TireModel], reference: str,
               reference_model: Optional[TireModel], draw: bool,
               pool: ThreadPoolExecutor, wheel_models: WheelModels) -> BagResult:
    labels = list(models)
    own = {(label, wheel): model for label, wheels in wheel_models.items()
           for wheel, model in wheels.items() if label in models}
    grids = _peak_grids(bag, {**models, **own}, pool)
    sums: Dict[Tuple[str, str, str], ErrorSums] = {}
    linear: Dict[Tuple[str, str], int] = {}
    errors: Dict[Tuple[str, str], List[SparseHistogram]] = {
        (label, f): [] for label in labels for f in ('fx', 'fy')}
    cells: Dict[str, List[np.ndarray]] = {f: [] for f in SLIP_CELLS}
    loads, envelopes = [], []
    start = min((int(s.stamp[0]) for s in bag.samples.values() if len(s)), default=0)
    stop = max((int(s.stamp[-1]) for s in bag.samples.values() if len(s)), default=0)
    for wheel in bag.wheels:
        samples = bag.samples[wheel]
        ref, has_ref = _reference_forces(
            bag, wheel, wheel_models.get(reference, {}).get(wheel, reference_model), samples)
        chosen = samples if np.all(has_ref) else samples.select(has_ref)
        time = (samples.stamp - start) / NS_PER_S
        series: Dict[Tuple[str, str], np.ndarray] = {('reference', f): ref[f]
                                                     for f in ('fx', 'fy')}
        keys = [(label, wheel) if (label, wheel) in own else label for label in labels]
        tables = pool.map(_model_tables, [own.get(k, models.get(k)) for k in keys],
                          map(grids.get, keys), repeat(samples), repeat(ref), repeat(has_ref))
        for label, table in zip(labels, tables):
            linear[wheel, label] = table.linear
            for name in COMPONENTS:
                sums[wheel, label, name] = table.sums[name]
            for f in ('fx', 'fy'):
                errors[label, f].append(table.errors[f])
                series[label, f] = table.series[f]
        node = _node_outputs_of(bag, wheel)
        if node is not None and reference != RECORDED:
            series.update({('node', f): node[f] for f in ('fx', 'fy')})
        loads.append(LoadBins.of(chosen.normal_load, chosen.speed))
        for f, (slip, width) in SLIP_CELLS.items():
            cells[f].append(occupied_cells(load_bin(chosen.normal_load),
                                           getattr(chosen, slip), width, ref[f][has_ref],
                                           FORCE_CELL))
        centres = None
        columns = {}
        for key, values in series.items():
            centres, low, high = envelope(time, values, 0.0, (stop - start) / NS_PER_S)
            columns[key] = (low, high)
        envelopes.append(WheelEnvelope(wheel, centres, columns))
    input_errors = [truth.wheel_errors(bag.path, wheel, bag.samples[wheel], *bag.truth[wheel])
                    for wheel in bag.wheels if wheel in bag.truth]
    result = BagResult(str(bag.path), reference, labels, list(bag.wheels), sums, linear,
                       recorded_check(bag), _notes(bag, reference), bag.records,
                       {key: SparseHistogram.merge(parts) for key, parts in errors.items()},
                       LoadBins.merge(loads),
                       {f: np.unique(np.concatenate(parts)) for f, parts in cells.items()},
                       envelopes=envelopes, start=start,
                       samples=sum(len(s) for s in bag.samples.values()),
                       input_errors=input_errors)
    if draw:
        result.figure = time_series_png(result, envelopes, start)
        result.envelopes = []
    return result


def recorded_check(bag: BagInputs) -> List[Dict[str, Any]]:
    """
    Compare the node's recorded outputs with the offline evaluation of its active model.

    The active model at each stamp comes from the replay's model record; without one, the
    single model that matches the outputs best is named. Returns one entry per wheel.
    """
    checks = []
    for wheel, outputs in bag.recorded.items():
        samples = bag.samples[wheel]
        index = match_stamps(samples, outputs)
        answered = index >= 0
        got = {name: outputs.values[name][index[answered]] for name in FORCE_COLUMNS}
        chosen = samples.select(answered)
        if bag.records:
            starts = np.array([r.from_stamp_ns for r in bag.records])
            active = np.maximum(np.searchsorted(starts, chosen.stamp, side='right') - 1, 0)
            expected = {name: np.empty(len(chosen)) for name in FORCE_COLUMNS}
            used = []
            for number, record in enumerate(bag.records):
                mask = active == number
                if mask.any():
                    part = _node_outputs(record.build_for(wheel), chosen.select(mask))
                    for name in FORCE_COLUMNS:
                        expected[name][mask] = part[name]
                    used.append(record.model)
            source = 'model record'
        else:
            best = _best_single_model(chosen, got)
            expected, used, source = best[1], [best[0]], 'best single model (no record)'
        difference = max((float(np.max(np.abs(got[n] - expected[n]))) for n in FORCE_COLUMNS),
                         default=0.0) if len(chosen) else math.nan
        checks.append({'bag': str(bag.path), 'wheel': wheel, 'outputs': len(outputs),
                       'compared': int(np.count_nonzero(answered)),
                       'unanswered': int(np.count_nonzero(~answered)),
                       'unmatched': len(outputs) - int(np.unique(index[answered]).size),
                       'models': list(dict.fromkeys(used)), 'source': source,
                       'max_difference': difference})
    return checks


def _node_outputs(model: TireModel, samples: WheelSamples) -> Dict[str, np.ndarray]:
    """Return what the node publishes for ``samples``: Fx, Fy, max(Fz, 0), Mz."""
    forces = model.forces(samples.slip_ratio, samples.slip_angle, samples.normal_load,
                          samples.speed, samples.camber)
    return {'fx': forces.fx, 'fy': forces.fy, 'fz': np.maximum(samples.normal_load, 0.0),
            'mz': forces.mz}


def _best_single_model(samples: WheelSamples, got: Mapping[str, np.ndarray]
                       ) -> Tuple[str, Dict[str, np.ndarray]]:
    best = None
    for name in MODEL_NAMES:
        expected = _node_outputs(make_model(name), samples)
        worst = max(float(np.max(np.abs(got[n] - expected[n]), initial=0.0))
                    for n in FORCE_COLUMNS)
        if best is None or worst < best[0]:
            best = (worst, name, expected)
    return best[1], best[2]


def _notes(bag: BagInputs, reference: str) -> List[str]:
    """Return a line per thing the reader should know: options, exclusions, stale slips, gaps."""
    notes = list(bag.notes)
    for wheel, samples in bag.samples.items():
        if samples.stale:
            notes.append(f'{bag.path}: wheel {wheel}: {samples.stale} slip messages '
                         'without a fresh load (no sample, as the node would skip them)')
        if samples.unpaired:
            notes.append(f'{bag.path}: wheel {wheel}: {samples.unpaired} slip messages whose '
                         'own load or speed is missing (no sample, as the node drops them '
                         'unpaired)')
        if wheel in bag.reference:
            missing = int(np.count_nonzero(bag.reference[wheel][0] < 0))
            if missing:
                notes.append(f'{bag.path}: wheel {wheel}: {missing} samples without a '
                             f'{reference} message of the same stamp (left out of the '
                             'errors)')
    return notes
