"""Every public .tir file of the shared corpus against its outcome in the docs' table."""

from pathlib import Path
from typing import Dict, Tuple

from mf61_test_utils import shared_dir
import numpy as np
import pytest

from tire_force_node.models import make_model
from tire_force_node.models.tir_file import TirFileError

TABLE = Path(__file__).resolve().parents[1] / 'docs' / 'tir_corpus_outcomes.md'
MODELS = ('mf61', 'mf52')


def outcomes() -> Dict[str, Tuple[str, str, str]]:
    """Return file -> (outcome, problem count, first problem) from the table."""
    rows = {}
    for line in TABLE.read_text().splitlines():
        cells = [cell.strip() for cell in line.strip().strip('|').split('|')]
        if len(cells) == 4 and cells[0].endswith('.tir'):
            rows[cells[0]] = (cells[1], cells[2], cells[3])
    return rows


OUTCOMES = outcomes()


def test_the_table_lists_every_corpus_file_once():
    corpus = shared_dir('tir_corpus')
    assert sorted(p.name for p in corpus.glob('*.tir')) == sorted(OUTCOMES)
    assert len(OUTCOMES) == 50
    counts = {kind: sum(row[0] == kind for row in OUTCOMES.values())
              for kind in ('mf61', 'mf52', 'refused')}
    assert counts == {'mf61': 22, 'mf52': 16, 'refused': 12}


def _grid():
    kappa, alpha, gamma, fz, speed = np.meshgrid(
        [-1.2, -0.3, -0.02, 0.0, 0.05, 0.4], [-0.4, -0.05, 0.0, 0.08, 0.5],
        [-0.05, 0.0, 0.04], [0.0, 300.0, 2000.0, 5000.0, 30000.0], [0.0, 0.4, 12.0, 35.0])
    return kappa.ravel(), alpha.ravel(), fz.ravel(), speed.ravel(), gamma.ravel()


@pytest.mark.parametrize('name', sorted(OUTCOMES))
def test_corpus_file_outcome(name):
    path = shared_dir('tir_corpus') / name
    outcome, count, first = OUTCOMES[name]
    if outcome in MODELS:
        model = make_model(outcome, tir_file=str(path))
        kappa, alpha, fz, speed, gamma = _grid()
        out = model.outputs(kappa, alpha, fz, speed=speed, camber=gamma)
        for values in (out.fx, out.fy, out.mz, out.mx, out.my):
            assert np.isfinite(values).all()
        # ISO-W: braking gives -Fx, and a free-rolling wheel rolls against +y spin.
        rolling = model.outputs(np.array([-0.1, 0.0]), 0.0, model.coefficients['FNOMIN'],
                                speed=15.0)
        assert rolling.fx[0] < 0.0 and rolling.my[1] <= 0.0
        other = MODELS[1 - MODELS.index(outcome)]
        with pytest.raises(TirFileError, match=f"is evaluated by model '{outcome}', "
                                               f"not '{other}'"):
            make_model(other, tir_file=str(path))
        return
    assert outcome == 'refused'
    checked = 0
    for model in MODELS:
        with pytest.raises(TirFileError) as info:
            make_model(model, tir_file=str(path))
        error = info.value
        text = f'{error.key}: {error.reason}' if error.key else error.reason
        if 'is evaluated by model' in text:
            continue  # the other family's model names its model: checked by the other one
        checked += 1
        assert len(error.problems) == int(count), str(error)
        assert text.startswith(first), str(error)
        # One problem per line, after a first line naming the family when there are several.
        lines = str(error).splitlines()
        assert len(lines) == (len(error.problems) + 1 if len(lines) > 1 else 1)
        assert all(line.startswith(f'{path}:') for line in lines)
    assert checked >= 1
