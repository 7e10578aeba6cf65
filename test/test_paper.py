"""The paper's comparison reproduced: its claims as assertions on the table, and the files."""

import csv

import numpy as np
import pytest

from tire_force_node import paper
from tire_force_node.paper import report as paper_report


@pytest.fixture(scope='module')
def table():
    return {(r.model, r.sweep, r.load): r for r in paper.compare()}


@pytest.mark.parametrize('sweep', ['braking', 'cornering'])
def test_dugoff_misses_the_mf_peak(table, sweep):
    # Claim 1: Dugoff does not reach the MF peak (here by more than 15 % at every load).
    for load in paper.LOADS:
        assert table['dugoff', sweep, load].peak_error_percent < -15.0
        # ... and its error is the larger of the two models' everywhere.
        assert table['dugoff', sweep, load].rmse > table['modified_dugoff', sweep, load].rmse


@pytest.mark.parametrize('sweep', ['braking', 'cornering'])
def test_modified_dugoff_matches_mf_at_low_slip(table, sweep):
    # Claim 2: in the linear region modified Dugoff is closer to MF than Dugoff at every
    # load, and at the lowest load within 4 % (braking) and 10 % (cornering) of the MF peak.
    for load in paper.LOADS:
        assert (table['modified_dugoff', sweep, load].rmse_linear
                < table['dugoff', sweep, load].rmse_linear)
    low = table['modified_dugoff', sweep, paper.LOADS[0]]
    assert low.rmse_linear < {'braking': 0.04, 'cornering': 0.10}[sweep] * low.reference_peak
    # ... and it reaches the MF peak within 6 % (Dugoff misses it by over 15 %).
    for load in paper.LOADS:
        assert abs(table['modified_dugoff', sweep, load].peak_error_percent) < 6.0


@pytest.mark.parametrize('sweep', ['braking', 'cornering'])
def test_modified_dugoff_error_grows_with_load(table, sweep):
    # Claim 3: the variation from MF increases as the normal load increases.
    errors = [table['modified_dugoff', sweep, load].rmse for load in paper.LOADS]
    assert errors == sorted(errors) and errors[0] < errors[-1]


def test_linear_region_mask():
    mask = paper.linear_region(np.array([0.0, 1.0, 2.0, 3.0, 4.0, 3.0]))
    assert mask.tolist() == [True, True, True, False, False, False]


def test_report_files(tmp_path):
    assert paper_report.main(['--out', str(tmp_path)]) == 0
    for name, _, _ in paper_report.FIGURES:
        data = (tmp_path / name).read_bytes()
        assert data.startswith(b'\x89PNG') and len(data) > 10000
    rows = list(csv.DictReader((tmp_path / 'paper_table.csv').open()))
    assert len(rows) == 2 * 2 * len(paper.LOADS)
    assert set(rows[0]) == set(paper.COLUMNS)
    md = (tmp_path / 'paper_table.md').read_text()
    assert md.count('\n| modified_dugoff |') == 6
    assert not list(tmp_path.glob('.*.tmp*')), 'temporary files left behind'


def test_report_to_unwritable_place_fails_cleanly(tmp_path, capsys):
    blocker = tmp_path / 'file'
    blocker.write_text('x')
    assert paper_report.main(['--out', str(blocker / 'sub')]) == 1
    assert 'cannot write' in capsys.readouterr().err
