"""
The real-log figures of issue 22: models fitted to the AV-21 log's observed forces.

Imported, calibrated and estimated as docs/your_car_log.md does; each model fitted on the
first 60 % of the log's first 300 s and scored on the rest against the observed axle
forces (bench/real_log_fit.py, whose whole-log table the page shows). The best fitted
model must be at least as good as the linear cornering-stiffness-plus-offset tyre, and
none worse than 1.3 times it. Skipped without ../shared/real_data.
"""

import importlib
from pathlib import Path
import sys

from mf61_test_utils import shared_dir
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'bench'))
real_log_fit = importlib.import_module('real_log_fit')

#: The shortened log, s: its fit and held-out parts as the whole log's (60 / 40 %).
UNTIL = 300.0


@pytest.fixture(scope='module')
def prepared(tmp_path_factory):
    """Return (work folder, estimated bag, car file) of the whole log, made once."""
    real = shared_dir('real_data')
    if not (real / real_log_fit.LOG).is_file():
        pytest.skip(f'{real_log_fit.LOG} not in {real}')
    work = tmp_path_factory.mktemp('av21')
    return (work, *real_log_fit.prepare(real, work))


def test_fitted_models_rank_against_the_linear_baseline_on_the_unseen_part(prepared):
    tmp_path, estimated, car = prepared
    split = real_log_fit.FIT_SHARE * UNTIL
    rows = {row.model: row for row in real_log_fit.fit_and_score(
        estimated, car, tmp_path, split, UNTIL, list(real_log_fit.FITS))}
    assert set(rows) == set(real_log_fit.FITS)
    base = rows['linear']
    others = [row for name, row in rows.items() if name != 'linear']
    table = real_log_fit.table(list(rows.values()))
    assert base.samples > 1000, table   # the held-out part is driven, not parked
    assert min(row.both for row in others) <= base.both, table
    assert max(row.both for row in others) <= 1.3 * base.both, table
    # The linear tyre's fit: a stiffness and an offset; no Fx parameter (no wheel torque
    # in the log, so the model's Fx is out of the balance).
    assert base.free == ('cornering_stiffness', 'lateral_offset')
    fitted = (tmp_path / 'fit_linear.yaml').read_text()
    assert 'longitudinal_stiffness: 80000.0' in fitted   # kept, not tuned to the noise


def test_on_the_whole_log_the_best_model_beats_the_baseline(prepared):
    # The figure on the whole log (the page's table): fitted on the first 60 %,
    # the Magic Formula (the best there) at least as good as the linear baseline. With the
    # prior measured in the residuals' plain RMS (the 25 Hz residuals counted as
    # independent) it was 1.049 of it, and the best model (mf61) only tied.
    tmp_path, estimated, car = prepared
    split = real_log_fit.FIT_SHARE * real_log_fit.LOG_SECONDS
    rows = {row.model: row for row in real_log_fit.fit_and_score(
        estimated, car, tmp_path, split, None, ['linear', 'magic_formula'])}
    table = real_log_fit.table(list(rows.values()))
    assert rows['linear'].samples == 1210, table
    assert rows['magic_formula'].both <= rows['linear'].both, table
