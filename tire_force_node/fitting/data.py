"""
The samples a fit uses: model inputs and measured forces, from a CSV file or a reference.

A sample is (slip ratio kappa, slip angle alpha [rad], normal load Fz [N], speed u [m/s],
camber gamma [rad]) with the measured Fx and Fy [N] in the ISO 8855 / REP 103 convention
of the README. A force that was not measured is NaN; it then adds no residual. Samples
whose inputs are not finite, or with Fz <= 0 (the models give zero force there, whatever
the parameters), are dropped and counted in ``notes``.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
import math
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
from tire_force_node import paper
from tire_force_node.common.atomic_write import PathLike
from tire_force_node.common.param_file import model_from_params_file
from tire_force_node.models import make_model, TireModel

INPUTS = ('slip_ratio', 'slip_angle', 'normal_load', 'speed', 'camber')
FORCES = ('fx', 'fy')
#: CSV header names (case-insensitive) accepted for each column; camber is optional.
CSV_COLUMNS: Dict[str, Tuple[str, ...]] = {
    'slip_ratio': ('slip_ratio', 'kappa'),
    'slip_angle': ('slip_angle', 'alpha'),
    'normal_load': ('normal_load', 'fz'),
    'speed': ('speed', 'u'),
    'camber': ('camber', 'gamma'),
    'fx': ('fx',),
    'fy': ('fy',),
}
OPTIONAL_COLUMNS = ('camber',)
SWEEPS = ('paper', 'pure', 'combined')
#: Slip angle range of the 'pure' and 'combined' reference sweeps, deg (the paper's).
SLIP_ANGLE_RANGE_DEG = paper.MAX_SLIP_ANGLE_DEG
#: Slip angles of the 'combined' sweep, deg: one slip-ratio curve at each.
COMBINED_SLIP_ANGLES_DEG = (-20.0, -10.0, -5.0, -2.0, 0.0, 2.0, 5.0, 10.0, 20.0)


class FitDataError(ValueError):
    """Data that cannot be fitted; the text names the file, line or column."""


@dataclass(frozen=True)
class Curve:
    """Samples of ``FitData`` that make one curve of a sweep (for plots)."""

    sweep: str
    load: float          # N
    force: str           # 'fx' or 'fy': the force this curve shows
    indices: np.ndarray  # into the FitData arrays
    axis: np.ndarray     # abscissa as plotted
    axis_label: str
    magnitude: bool = False  # plot |force| (the paper's figures) instead of the force


@dataclass(frozen=True)
class FitData:
    """
    Samples to fit: inputs and measured forces as equal-length float arrays.

    Inputs are finite with Fz > 0; a NaN force was not measured. ``curves`` (may be
    empty) group samples into sweeps for plots; ``notes`` say what was dropped.
    """

    source: str
    slip_ratio: np.ndarray
    slip_angle: np.ndarray
    normal_load: np.ndarray
    speed: np.ndarray
    camber: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    curves: Tuple[Curve, ...] = ()
    notes: Tuple[str, ...] = ()
    #: What the forces are, in plot legends: 'measured', or the reference model.
    label: str = 'measured'

    def __len__(self) -> int:
        """Return the number of samples."""
        return int(self.normal_load.size)

    def measured_count(self) -> int:
        """Return the number of measured force values (finite Fx plus finite Fy)."""
        return int(np.count_nonzero(np.isfinite(self.fx)) +
                   np.count_nonzero(np.isfinite(self.fy)))

    def predict(self, model: TireModel) -> Tuple[np.ndarray, np.ndarray]:
        """Return the (Fx, Fy) of ``model`` at these samples' inputs, in N."""
        fx, fy, _ = model.forces(self.slip_ratio, self.slip_angle, self.normal_load,
                                 speed=self.speed, camber=self.camber)
        return fx, fy


def make_fit_data(source: str, columns: Dict[str, np.ndarray],
                  curves: Sequence[Curve] = (), label: str = 'measured') -> FitData:
    """
    Return checked ``FitData`` from arrays named as INPUTS and FORCES (camber optional).

    Drops samples with non-finite inputs or Fz <= 0 (counted in ``notes``); raises
    ``FitDataError`` when no sample, or no measured force, is left. ``curves`` are only
    allowed when nothing is dropped (their indices would no longer hold).
    """
    size = len(columns['normal_load'])
    arrays = {name: np.asarray(columns.get(name, np.zeros(size)), dtype=float).reshape(-1)
              for name in INPUTS + FORCES}
    sizes = {name: a.size for name, a in arrays.items()}
    if len(set(sizes.values())) != 1:
        raise FitDataError(f'{source}: columns of different lengths {sizes}')
    if size == 0:
        raise FitDataError(f'{source}: no samples')
    finite = np.logical_and.reduce([np.isfinite(arrays[name]) for name in INPUTS])
    loaded = finite & (arrays['normal_load'] > 0.0)
    notes = []
    if not finite.all():
        notes.append(f'{np.count_nonzero(~finite)} sample(s) with a non-finite input dropped')
    if np.count_nonzero(finite & ~loaded):
        notes.append(f'{np.count_nonzero(finite & ~loaded)} sample(s) with Fz <= 0 dropped '
                     '(no tire force whatever the parameters)')
    if curves and not loaded.all():
        raise FitDataError(f'{source}: sweep samples dropped; the sweep is inconsistent')
    kept = {name: a[loaded] for name, a in arrays.items()}
    if not kept['normal_load'].size:
        raise FitDataError(f'{source}: no sample with finite inputs and Fz > 0 '
                           f'(of {size})')
    if not (np.isfinite(kept['fx']).any() or np.isfinite(kept['fy']).any()):
        raise FitDataError(f'{source}: every measured force (Fx and Fy) is NaN or '
                           'infinite; nothing to fit')
    for name in FORCES:  # an infinite force is as unusable as a missing one
        kept[name] = np.where(np.isfinite(kept[name]), kept[name], np.nan)
    return FitData(source=source, curves=tuple(curves), notes=tuple(notes), label=label,
                   **kept)


def read_csv(path: PathLike) -> FitData:
    """
    Read samples from a CSV file with a header row (see CSV_COLUMNS; '#' lines skipped).

    Empty cells and ``nan`` are NaN. Raises ``FitDataError`` naming the file, line and
    column of anything that cannot be read.
    """
    try:
        with open(path, newline='', encoding='utf-8') as stream:
            lines = [(number, line) for number, line in enumerate(stream, start=1)
                     if line.strip() and not line.startswith('#')]
    except (OSError, UnicodeDecodeError) as exc:
        raise FitDataError(f'{path}: cannot read CSV file: {exc}') from None
    if not lines:
        raise FitDataError(f'{path}: empty CSV file (a header row is needed)')
    if len(lines) == 1:
        raise FitDataError(f'{path}: no data rows after the header')
    rows = zip((number for number, _ in lines), csv.reader(line for _, line in lines))
    header_line, header = next(rows)
    index = _column_index(path, header_line, header)
    values: Dict[str, List[float]] = {name: [] for name in index}
    for number, cells in rows:
        if len(cells) != len(header):
            raise FitDataError(f'{path}:{number}: {len(cells)} cells, the header has '
                               f'{len(header)}')
        for name, column in index.items():
            values[name].append(_number(path, number, header[column], cells[column]))
    return make_fit_data(str(path), {name: np.array(v) for name, v in values.items()})


def _column_index(path: PathLike, line: int, header: List[str]) -> Dict[str, int]:
    """Return {column name: position} from the CSV header; raise on missing ones."""
    found = {cell.strip().lower(): position for position, cell in enumerate(header)}
    index = {}
    for name, aliases in CSV_COLUMNS.items():
        matches = [alias for alias in aliases if alias in found]
        if len(matches) > 1:
            raise FitDataError(f'{path}:{line}: columns {" and ".join(matches)} both give '
                               f'{name}')
        if matches:
            index[name] = found[matches[0]]
        elif name not in OPTIONAL_COLUMNS:
            wanted = ' or '.join(aliases)
            raise FitDataError(f'{path}:{line}: header has no column {wanted} '
                               f'(header: {", ".join(header)})')
    return index


def _number(path: PathLike, line: int, column: str, cell: str) -> float:
    text = cell.strip()
    if not text or text.lower() == 'nan':
        return math.nan
    try:
        return float(text)
    except ValueError:
        raise FitDataError(f'{path}:{line}: column {column.strip()}: not a number: '
                           f'{cell!r}') from None


def reference_model(spec: str) -> Tuple[str, TireModel]:
    """
    Return (label, model) for a reference given as a model name or a params YAML file.

    A name is a model with its defaults; a path (``.yaml``/``.yml`` or an existing file)
    is read with :func:`tire_force_node.common.param_file.model_from_params_file`.
    """
    path = Path(spec)
    if path.suffix in ('.yaml', '.yml') or path.is_file():
        name, model = model_from_params_file(path)
        return f'{name} ({path.name})', model
    return spec, make_model(spec)


def reference_sweep(model: TireModel, label: str, sweep: str = 'paper',
                    loads: Sequence[float] = paper.LOADS, points: int = 401,
                    speed: float = paper.SPEED) -> FitData:
    """
    Return the forces of the reference ``model`` over a sweep of slips at each load.

    * ``paper``: the paper's sweeps (``tire_force_node.paper.sweeps``): braking slip 0..1
      at alpha = 0.035 rad, where Fx is kept, and alpha 0..20 deg at zero slip, where Fy
      is kept; the other force is left out (NaN), as in the paper's comparison;
    * ``pure``: kappa -1..1 at alpha = 0 and alpha -20..20 deg at kappa = 0, both forces;
    * ``combined``: kappa -1..1 at each of COMBINED_SLIP_ANGLES_DEG, both forces.

    ``points`` samples per curve, at ``speed`` m/s and zero camber.
    """
    if sweep not in SWEEPS:
        raise FitDataError(f'unknown sweep {sweep!r}; valid: {", ".join(SWEEPS)}')
    if points < 2:
        raise FitDataError(f'a sweep needs at least 2 points per curve, got {points}')
    bad_loads = [load for load in loads if not (math.isfinite(load) and load > 0.0)]
    if not loads or bad_loads:
        raise FitDataError(f'reference loads must be finite and > 0 N, got {list(loads)}')
    pieces = _sweep_pieces(sweep, points)
    columns: Dict[str, List[np.ndarray]] = {name: [] for name in INPUTS + FORCES}
    curves = []
    start = 0
    for load in loads:
        for name, kappa, alpha, axis, axis_label, kept in pieces:
            fx, fy, _ = model.forces(kappa, alpha, load, speed=speed)
            size = kappa.size
            for column, values in (('slip_ratio', kappa), ('slip_angle', alpha),
                                   ('normal_load', np.full(size, load)),
                                   ('speed', np.full(size, speed)),
                                   ('camber', np.zeros(size)),
                                   ('fx', fx if 'fx' in kept else np.full(size, np.nan)),
                                   ('fy', fy if 'fy' in kept else np.full(size, np.nan))):
                columns[column].append(values)
            if axis is not None:
                curves.append(Curve(name, float(load), kept[0],
                                    np.arange(start, start + size), axis, axis_label,
                                    magnitude=sweep == 'paper'))
            start += size
    source = (f'reference {label}, {sweep} sweep, Fz = '
              f'{", ".join(f"{load:g}" for load in loads)} N, u = {speed:g} m/s')
    return make_fit_data(source, {k: np.concatenate(v) for k, v in columns.items()},
                         curves, label=label)


#: One curve of a sweep: name, kappa, alpha, plot axis (None: no plot), axis label, and
#: the forces kept (the first is the one plotted).
Piece = Tuple[str, np.ndarray, np.ndarray, Optional[np.ndarray], str, Tuple[str, ...]]


def _sweep_pieces(sweep: str, points: int) -> List[Piece]:
    """Return (name, kappa, alpha, plot axis or None, axis label, forces kept) per curve."""
    if sweep == 'paper':
        return [(s.name, s.slip_ratio, s.slip_angle, s.slip, s.slip_label, (s.force,))
                for s in paper.sweeps(points).values()]
    kappa = np.linspace(-1.0, 1.0, points)
    if sweep == 'pure':
        alpha_deg = np.linspace(-SLIP_ANGLE_RANGE_DEG, SLIP_ANGLE_RANGE_DEG, points)
        return [('longitudinal', kappa, np.zeros(points), kappa, 'slip ratio kappa [-]',
                 ('fx', 'fy')),
                ('lateral', np.zeros(points), np.radians(alpha_deg), alpha_deg,
                 'slip angle alpha [deg]', ('fy', 'fx'))]
    return [(f'alpha = {angle:g} deg', kappa, np.full(points, math.radians(angle)), None,
             '', ('fx', 'fy')) for angle in COMBINED_SLIP_ANGLES_DEG]
