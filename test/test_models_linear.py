"""The linear tyre: forces by hand, the sign convention, and its fit in closed form."""

import numpy as np
import pytest
from tire_force_node.fitting.data import FitData
from tire_force_node.fitting.problem import choose_free, fit, resolve_bounds
from tire_force_node.models import make_model


def test_forces_are_the_stiffnesses_times_the_slips_plus_the_offset():
    model = make_model('linear', cornering_stiffness=50000.0, lateral_offset=120.0,
                       longitudinal_stiffness=90000.0)
    fx, fy, mz = model.forces(np.array([0.02, -0.05]), np.array([0.01, -0.03]), 3000.0,
                              speed=20.0)
    np.testing.assert_allclose(fx, [1800.0, -4500.0])
    np.testing.assert_allclose(fy, [120.0 - 500.0, 120.0 + 1500.0])
    np.testing.assert_array_equal(mz, 0.0)


def test_iso_signs_no_saturation_and_no_load_or_speed_effect():
    model = make_model('linear')
    assert model.forces(0.1, 0.0, 4000.0).fx > 0.0      # +kappa gives +Fx
    assert model.forces(0.0, 0.05, 4000.0).fy < 0.0     # +alpha gives -Fy
    small, large = (model.forces(0.0, alpha, 4000.0).fy for alpha in (0.01, 0.4))
    assert large == pytest.approx(40.0 * small)         # linear up to the clamp
    assert model.forces(0.0, 0.05, 2000.0, speed=3.0).fy == \
        model.forces(0.0, 0.05, 6000.0, speed=30.0).fy
    assert model.forces(0.1, 0.05, 0.0) == (0.0, 0.0, 0.0)   # airborne
    with pytest.raises(ValueError, match='cornering_stiffness'):
        make_model('linear', cornering_stiffness=0.0)


def test_the_fit_is_the_least_squares_line_of_fy_against_alpha():
    rng = np.random.default_rng(3)
    alpha = rng.uniform(-0.05, 0.05, 400)
    fy = -41000.0 * alpha + 75.0 + rng.normal(0.0, 30.0, alpha.size)
    data = FitData(source='test', slip_ratio=np.zeros(alpha.size), slip_angle=alpha,
                   normal_load=np.full(alpha.size, 3000.0), speed=np.full(alpha.size, 15.0),
                   camber=np.zeros(alpha.size), fx=np.full(alpha.size, np.nan), fy=fy)
    model = make_model('linear')
    free, _ = choose_free(model, data)
    assert free == ('cornering_stiffness', 'lateral_offset')   # Fx is not measured
    result = fit(model, data, free, resolve_bounds(model, free, {}))
    slope, offset = np.polyfit(alpha, fy, 1)
    np.testing.assert_allclose(result.values, [-slope, offset], rtol=1e-6)
