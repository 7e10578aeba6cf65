"""The mf61 model through the generic API the node, bag tools and fitting use."""

import numpy as np
import pytest

from tire_force_node.models import (make_model, MAX_SLIP_ANGLE, MODEL_CLASSES, MODEL_NAMES,
                                    tir_coefficients as coefficients_module, TireModel)
from tire_force_node.models.mf61 import MF61
from tire_force_node.models.tir_model import shipped_tir_files


def test_registered_as_the_fourth_model():
    assert MODEL_NAMES == ('magic_formula', 'dugoff', 'modified_dugoff', 'mf61', 'mf52', 'linear')
    assert MODEL_CLASSES['mf61'] is MF61 and issubclass(MF61, TireModel)
    parameters = make_model('mf61').parameters
    scaling = set(MF61.scaling_names())
    assert {k: v for k, v in parameters.items() if k not in scaling} == {
        'tir_file': 'car_205_60R15.tir', 'pressure': 0.0, 'friction_scale': 1.0,
        'tyre_side': 'file'}
    assert len(scaling) == 25 and all(parameters[k] == (0.0 if k == 'LMUV' else 1.0)
                                      for k in scaling)


def test_parameters_are_generic_specs():
    # The node maps each spec to a ROS parameter mf61.<name> by its kind and range.
    kinds = {spec.name: spec.kind for spec in MF61.PARAMETERS}
    assert kinds == {'tir_file': 'string', 'pressure': 'float', 'friction_scale': 'float',
                     'tyre_side': 'string', **dict.fromkeys(MF61.scaling_names(), 'float')}
    for spec in MF61.PARAMETERS:
        assert spec.validate(spec.default) == spec.default
    with pytest.raises(ValueError, match='tyre_side must be one of file, left, right'):
        make_model('mf61', tyre_side='middle')
    with pytest.raises(ValueError, match=r'friction_scale must be in \(0, 3\]'):
        make_model('mf61', friction_scale=0.0)


def test_forces_broadcast_like_every_model():
    model = make_model('mf61')
    fx, fy, mz = model.forces(0.1, 0.02, 4000.0)
    assert np.ndim(fx) == 0 and np.ndim(fy) == 0 and np.ndim(mz) == 0
    kappa = np.linspace(-0.5, 0.5, 5)[:, None]
    alpha = np.linspace(-0.1, 0.1, 3)[None, :]
    grid = model.forces(kappa, alpha, 4000.0, speed=np.array([0.5, 10.0, 30.0]), camber=0.01)
    assert all(a.shape == (5, 3) for a in grid)
    for i in range(5):
        for j, u in enumerate((0.5, 10.0, 30.0)):
            single = model.forces(kappa[i, 0], alpha[0, j], 4000.0, speed=u, camber=0.01)
            assert grid.fx[i, j] == pytest.approx(float(single.fx), rel=1e-12, abs=1e-12)
            assert grid.mz[i, j] == pytest.approx(float(single.mz), rel=1e-12, abs=1e-12)


def test_full_outputs_agree_with_forces_and_zero_when_airborne():
    model = make_model('mf61', tyre_side='right')
    kappa = np.array([0.1, -0.2, 0.05, 0.3])
    load = np.array([4000.0, 0.0, -50.0, 7000.0])
    out = model.outputs(kappa, 0.04, load, speed=12.0, camber=-0.02)
    fx, fy, mz = model.forces(kappa, 0.04, load, speed=12.0, camber=-0.02)
    np.testing.assert_array_equal(out.fx, fx)
    np.testing.assert_array_equal(out.fy, fy)
    np.testing.assert_array_equal(out.mz, mz)
    np.testing.assert_array_equal(out.fz, [4000.0, 0.0, 0.0, 7000.0])
    for values in out:
        np.testing.assert_array_equal(values[1:3], 0.0)
        assert np.all(np.isfinite(values))
    assert np.all(out.my[[0, 3]] < 0)


def test_clamp_counts_extend_the_common_ones():
    counts = make_model('mf61').clamp_counts(np.array([-2.0, 0.1, 2.0]), 0.0,
                                             np.array([4000.0, 20000.0, 50.0]),
                                             camber=np.array([0.0, 0.3, -0.3]))
    assert counts == {'slip_ratio': 2, 'slip_angle': 0, 'camber': 2, 'normal_load': 2}


def test_file_is_parsed_once_per_model(monkeypatch):
    model = make_model('mf61')
    before = model.forces(0.1, 0.05, 4000.0)

    def no_reading(path, strict=True):
        raise AssertionError(f'{path} read again')

    monkeypatch.setattr(coefficients_module, 'read_tir', no_reading)
    np.testing.assert_array_equal(model.forces(0.1, 0.05, 4000.0), before)
    model.outputs(np.zeros(100), 0.0, 4000.0)
    with pytest.raises(AssertionError, match='read again'):
        model.with_parameters(friction_scale=0.9)  # a new model object reads its file


def test_full_outputs_condition_their_inputs_as_forces_do():
    # Not clamped below a locked wheel (the file's KPUMIN clamps, inside the equations),
    # clamped beyond MAX_SLIP_ANGLE, the speed's magnitude used.
    model = make_model('mf61')
    kappa = np.array([-3.0, -1.0, 0.2])[:, None]
    alpha = np.array([-2.0, 0.1, 2.0])[None, :]
    out = model.outputs(kappa, alpha, 4000.0, speed=-12.0, camber=0.01)
    conditioned = model.outputs(kappa,
                                np.clip(alpha, -MAX_SLIP_ANGLE, MAX_SLIP_ANGLE), 4000.0,
                                speed=12.0, camber=0.01)
    forces = model.forces(kappa, alpha, 4000.0, speed=-12.0, camber=0.01)
    assert all(values.shape == (3, 3) for values in out)
    for a, b in zip(out, conditioned):
        np.testing.assert_array_equal(a, b)
    for a, b in zip((out.fx, out.fy, out.mz), forces):
        np.testing.assert_array_equal(a, b)


def test_tir_file_description_lists_the_shipped_files():
    spec = {spec.name: spec for spec in MF61.PARAMETERS}['tir_file']
    assert f'({", ".join(shipped_tir_files())})' in spec.description
