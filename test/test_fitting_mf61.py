"""tire_force_fit with mf61: its pressure sentinel (0 = the file's INFLPRES) in the free set."""

import math

import numpy as np
import pytest
from tire_force_node.common.param_file import model_from_params_file
from tire_force_node.fitting import cli
from tire_force_node.fitting.data import reference_sweep
from tire_force_node.fitting.problem import (_solver_bounds, choose_free, fit, FitError,
                                             resolve_bounds)
from tire_force_node.models import make_model, Parameter

#: The van file's pressure range is a single value: PRESMIN = PRESMAX = 190000 Pa.
VAN = 'van_185_80R14.tir'


def mf61_sweep(**reference):
    """Return a small combined-slip sweep of an mf61 reference (2 loads x 21 points)."""
    return reference_sweep(make_model('mf61', **reference), 'mf61 reference', 'combined',
                           [3000.0, 5000.0], 21, 15.0)


def test_parameter_sentinel_defaults_to_none():
    assert Parameter('gain', 1.0, '', 'a gain').sentinel is None
    pressure = {p.name: p for p in make_model('mf61').PARAMETERS}['pressure']
    assert pressure.sentinel == 0.0 and pressure.default == 0.0


def test_default_free_leaves_a_parameter_at_its_sentinel_out():
    data = mf61_sweep(friction_scale=0.9)
    free, notes = choose_free(make_model('mf61'), data)
    assert free == ('friction_scale',)
    assert any('pressure = 0' in note and 'INFLPRES' in note for note in notes), notes
    # A real start value makes pressure a quantity again: then it is fitted by default.
    free, _ = choose_free(make_model('mf61', pressure=200000.0), data)
    assert free == ('pressure', 'friction_scale')


def test_cli_fits_mf61_to_magic_formula_by_default(tmp_path, capsys):
    out = tmp_path / 'mf61.yaml'
    assert cli.main(['--model', 'mf61', '--reference', 'magic_formula', '--points', '21',
                     '-o', str(out)]) == 0
    report = capsys.readouterr().out
    assert '- free (1): friction_scale' in report
    name, fitted = model_from_params_file(out)
    assert name == 'mf61'
    assert fitted.parameters['pressure'] == 0.0   # still the file's INFLPRES
    assert fitted.parameters['friction_scale'] != 1.0


def test_freed_pressure_at_its_sentinel_fails_clearly():
    with pytest.raises(FitError) as info:
        choose_free(make_model('mf61'), mf61_sweep(), free=['pressure'])
    text = str(info.value)
    assert 'pressure = 0' in text and 'INFLPRES' in text and '--set pressure=' in text, text


def test_freed_pressure_with_a_start_value_is_recovered():
    data = mf61_sweep(pressure=250000.0, friction_scale=0.9)
    model = make_model('mf61', pressure=200000.0)
    free, _ = choose_free(model, data, free=['pressure', 'friction_scale'])
    result = fit(model, data, free, resolve_bounds(model, free, {}))
    assert result.values == pytest.approx([250000.0, 0.9], rel=1e-6)


def test_pressure_the_file_does_not_let_move():
    model = make_model('mf61', tir_file=VAN, pressure=190000.0)
    data = mf61_sweep(tir_file=VAN)
    # Named free: the error says why it cannot move (the model's own range check).
    with pytest.raises(FitError, match=r'cannot move pressure .*PRESMIN, PRESMAX'):
        choose_free(model, data, free=['pressure'])
    # By default it is left out with that reason.
    free, notes = choose_free(model, data)
    assert free == ('friction_scale',)
    assert any('pressure' in note and 'PRESMIN' in note for note in notes), notes


def test_solver_never_steps_onto_a_sentinel_end_of_the_bounds():
    model = make_model('mf61', pressure=200000.0)
    lower, upper = resolve_bounds(model, ['pressure'], {})
    assert lower[0] == 0.0   # the declared range starts at the sentinel
    solver_lower, _ = _solver_bounds(model, ['pressure'], (lower, upper))
    assert solver_lower[0] == np.nextafter(0.0, math.inf)
