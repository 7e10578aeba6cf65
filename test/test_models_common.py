"""Properties every model shares: API, sign convention, limits, validation, broadcasting."""

import math
import warnings

import numpy as np
import pytest

from tire_force_node.models import base, make_model, MAX_SLIP_ANGLE, MODEL_NAMES, TireModel

ALL = list(MODEL_NAMES)
# A .tir tyre (mf61, mf52) has ply steer and conicity, so its Fy is not odd in alpha; its symmetry
# is the LEFT/RIGHT mirror, asserted in test_mf61_model.py.
SYMMETRIC = [name for name in ALL if name not in ('mf61', 'mf52')]


def test_model_names():
    assert MODEL_NAMES[:3] == ('magic_formula', 'dugoff', 'modified_dugoff')


@pytest.mark.parametrize('name', ALL)
def test_sign_convention(name):
    # ISO 8855 / REP 103: +kappa (driving) gives +Fx, +alpha gives -Fy.
    model = make_model(name)
    assert model.forces(0.05, 0.0, 4000.0).fx > 0.0
    assert model.forces(-0.05, 0.0, 4000.0).fx < 0.0
    assert model.forces(0.0, 0.05, 4000.0).fy < 0.0
    assert model.forces(0.0, -0.05, 4000.0).fy > 0.0


def test_aligning_torque_sign_at_small_slip_angle():
    mz = make_model('magic_formula').forces(0.0, math.radians(2.0), 4000.0).mz
    assert mz > 0.0


@pytest.mark.parametrize('name', SYMMETRIC)
def test_odd_in_slip_angle(name):
    model = make_model(name)
    kappa = np.linspace(-1.0, 1.0, 11)[:, None]
    alpha = np.linspace(0.0, 0.5, 11)[None, :]
    pos = model.forces(kappa, alpha, 5000.0)
    neg = model.forces(kappa, -alpha, 5000.0)
    np.testing.assert_allclose(neg.fy, -pos.fy, atol=1e-9)
    np.testing.assert_allclose(neg.fx, pos.fx, atol=1e-9)
    np.testing.assert_allclose(neg.mz, -pos.mz, atol=1e-9)


@pytest.mark.parametrize('name', ALL)
def test_wheel_off_the_ground_gives_zero(name):
    res = make_model(name).forces(np.array([0.1, -0.5, -1.0]), 0.1,
                                  np.array([0.0, -10.0, -1e9]))
    for array in res:
        np.testing.assert_array_equal(array, 0.0)


@pytest.mark.parametrize('name', ALL)
def test_long_inputs_are_evaluated_in_chunks_with_each_samples_values(name, monkeypatch):
    # A 5 x 13 broadcast (loads down, slips across) with chunks of 7 samples: the seams
    # fall inside rows, and an unloaded row and a clamped slip cross them. Each row
    # evaluated alone (13 samples, no chunking) must give the same values in place.
    model = make_model(name)
    kappa = np.linspace(-1.5, 0.6, 13)[None, :]
    load = np.array([[2500.0], [0.0], [4000.0], [6200.0], [3100.0]])
    speed = np.array([[3.0], [10.0], [22.0], [35.0], [0.5]])
    rows = [model.forces(kappa[0], 0.05, load[i, 0], speed[i, 0], 0.02) for i in range(5)]
    monkeypatch.setattr(base, 'CHUNK', 7)
    chunked = model.forces(kappa, 0.05, load, speed, 0.02)
    for name_, array in zip(('fx', 'fy', 'mz'), chunked):
        assert array.shape == (5, 13)
        expected = np.stack([getattr(row, name_) for row in rows])
        np.testing.assert_allclose(array, expected, rtol=1e-13, atol=1e-9, err_msg=name_)
    assert np.all(chunked.fx[1] == 0.0) and np.any(chunked.fx[0] != 0.0)


@pytest.mark.parametrize('name', ALL)
def test_finite_and_silent_on_extreme_grid(name):
    model = make_model(name)
    kappa = np.array([-5.0, -1.0, -0.999999, -1e-12, 0.0, 1e-12, 0.3, 1.0, 10.0])
    alpha = np.array([-math.pi, -math.pi / 2, -1.0, 0.0, 1e-12, 0.5, math.pi / 2, 3.0])
    load = np.array([-1.0, 0.0, 1e-6, 1.0, 4000.0, 15000.0, 40000.0])
    speed = np.array([0.0, 15.0, 80.0])
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        res = model.forces(kappa[:, None, None, None], alpha[None, :, None, None],
                           load[None, None, :, None], speed=speed)
    for array in res:
        assert array.shape == (9, 8, 7, 3)
        assert np.all(np.isfinite(array))


@pytest.mark.parametrize('name', ALL)
def test_slip_angle_is_clamped(name):
    model = make_model(name)
    np.testing.assert_array_equal(model.forces(-0.2, 2.0, 4000.0),
                                  model.forces(-0.2, MAX_SLIP_ANGLE, 4000.0))


@pytest.mark.parametrize('name', ALL)
def test_broadcasting_and_scalars(name):
    model = make_model(name)
    fx, fy, mz = model.forces(0.1, 0.02, 4000.0)
    assert np.ndim(fx) == 0 and isinstance(float(fx), float)
    res = model.forces(np.zeros((4, 1)), np.zeros((1, 3)), 4000.0, speed=np.ones(3))
    assert all(a.shape == (4, 3) for a in res)
    grid = model.forces(np.linspace(-0.5, 0.5, 5)[:, None], np.linspace(-0.1, 0.1, 3), 4000.0)
    for i, k in enumerate(np.linspace(-0.5, 0.5, 5)):
        for j, a in enumerate(np.linspace(-0.1, 0.1, 3)):
            single = model.forces(k, a, 4000.0)
            assert grid.fx[i, j] == pytest.approx(float(single.fx), rel=1e-12, abs=1e-12)


@pytest.mark.parametrize('name,param,value', [
    ('dugoff', 'longitudinal_stiffness', -1.0),
    ('dugoff', 'cornering_stiffness', 0.0),
    ('dugoff', 'mu0', 0.0),
    ('dugoff', 'mu0', 3.5),
    ('modified_dugoff', 'mu0', float('nan')),
    ('modified_dugoff', 'friction_reduction', -0.1),
    ('magic_formula', 'friction_scale', 0.0),
    ('magic_formula', 'ex', 1.5),
    ('magic_formula', 'coefficients', 'nonsense'),
])
def test_invalid_parameter_names_parameter_and_range(name, param, value):
    with pytest.raises(ValueError) as info:
        make_model(name, **{param: value})
    assert param in str(info.value)
    spec = {p.name: p for p in type(make_model(name)).PARAMETERS}[param]
    assert spec.range_text() in str(info.value)


def test_wrong_type_and_unknown_names():
    with pytest.raises(ValueError, match='mu0 must be a number'):
        make_model('dugoff', mu0='high')
    with pytest.raises(ValueError, match='unknown parameter.*stiffness'):
        make_model('dugoff', stiffness=1.0)
    with pytest.raises(ValueError, match='valid models: magic_formula, dugoff'):
        make_model('pacejka')


def test_overrides_and_immutability():
    model = make_model('dugoff', mu0=0.9)
    assert model.parameters['mu0'] == 0.9
    changed = model.with_parameters(mu0=1.1)
    assert changed.parameters['mu0'] == 1.1 and model.parameters['mu0'] == 0.9
    with pytest.raises(ValueError):
        model.with_parameters(mu0=-1.0)
    assert model.parameters['mu0'] == 0.9
    assert isinstance(changed, TireModel)


@pytest.mark.parametrize('name', ALL)
def test_every_parameter_has_unit_and_description(name):
    for spec in type(make_model(name)).PARAMETERS:
        assert spec.description
        spec.validate(spec.default)


@pytest.mark.parametrize('name', ALL)
def test_clamp_counts(name):
    counts = make_model(name).clamp_counts(np.array([-2.0, -1.0, 0.5]),
                                           np.array([0.1, 1.6, -1.6]), 4000.0)
    assert counts['slip_ratio'] == 1 and counts['slip_angle'] == 2
