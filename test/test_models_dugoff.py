"""Dugoff and modified Dugoff against the paper's equations and hand-computed values."""

import math

import numpy as np
import pytest

from tire_force_node.models import make_model

CA, CB, MU0, AS = 80000.0, 26000.0, 0.83, 0.0115


def paper_dugoff(s, alpha, fz, u, modified=False):
    """Paper eqs 4-9 (and 10-17) literally, in braking slip S >= 0, for one sample."""
    t = math.tan(alpha)
    vs = u * math.sqrt(s * s + t * t)
    mu = MU0 * (1.0 - AS * vs)
    z = mu * fz * (1.0 - s) / (2.0 * math.sqrt((CA * s) ** 2 + (CB * t) ** 2))
    f = z * (2.0 - z) if z < 1.0 else 1.0
    fx = CA * s / (1.0 - s) * f
    fy = CB * t / (1.0 - s) * f
    if modified:
        fx *= (1.15 - 0.75 * mu) * s * s - (1.63 - 0.75 * mu) * s + 1.5
        fy *= (mu - 1.6) * t + 1.5
    return fx, fy


def test_dugoff_hand_value_braking():
    # S = 0.1, alpha = 0.035 rad, Fz = 4000 N, u = 15 m/s:
    # tan a = 0.0350143; Ca*S = 8000; Cb*tan a = 910.372; root = 8051.63
    # Vs = 15 * sqrt(0.01 + 0.00122600) = 1.58929; mu = 0.83 * (1 - 0.0115 * 1.58929) = 0.81483
    # z = 0.81483 * 4000 * 0.9 / (2 * 8051.63) = 0.182162; f = z (2 - z) = 0.331141
    # Fx = 8000 / 0.9 * 0.331141 = 2943.5 (braking: -2943.5 in ISO);
    # Fy = 910.372 / 0.9 * 0.331141 = 334.96 (+alpha: -334.96 in ISO)
    fx, fy, mz = make_model('dugoff').forces(-0.1, 0.035, 4000.0, speed=15.0)
    assert fx == pytest.approx(-2943.5, abs=0.5)
    assert fy == pytest.approx(-334.96, abs=0.05)
    assert mz == 0.0


def test_dugoff_linear_region_is_the_stiffness():
    # Small slip: lam >= 1, so Fx = Ca kappa / (1 + kappa) and Fy = -Cb tan(alpha).
    fx, _, _ = make_model('dugoff').forces(0.001, 0.0, 4000.0)
    assert fx == pytest.approx(80000.0 * 0.001 / 1.001, rel=1e-12)
    _, fy, _ = make_model('dugoff').forces(0.0, 0.01, 4000.0)
    assert fy == pytest.approx(-26000.0 * math.tan(0.01), rel=1e-12)


@pytest.mark.parametrize('modified', [False, True])
def test_matches_paper_equations_on_grid(modified):
    model = make_model('modified_dugoff' if modified else 'dugoff')
    for fz in (2000.0, 4000.0, 8000.0):
        for s in (0.01, 0.05, 0.2, 0.5, 0.9, 0.99):
            for alpha in (0.0, 0.035, 0.1, 0.3):
                ref_fx, ref_fy = paper_dugoff(s, alpha, fz, 15.0, modified)
                fx, fy, _ = model.forces(-s, alpha, fz, speed=15.0)
                assert fx == pytest.approx(-ref_fx, rel=1e-10, abs=1e-9)
                assert fy == pytest.approx(-ref_fy, rel=1e-10, abs=1e-9)


def test_modified_hand_value():
    # Same point as the Dugoff hand value: mu = 0.81483, S = 0.1, tan a = 0.0350143
    # g_x = (1.15 - 0.61112) * 0.01 - (1.63 - 0.61112) * 0.1 + 1.5 = 1.40350
    # g_y = (0.81483 - 1.6) * 0.0350143 + 1.5 = 1.47251
    fx, fy, _ = make_model('modified_dugoff').forces(-0.1, 0.035, 4000.0)
    assert fx == pytest.approx(-2943.5 * 1.40350, abs=1.0)
    assert fy == pytest.approx(-334.96 * 1.47251, abs=0.1)


@pytest.mark.parametrize('name', ['dugoff', 'modified_dugoff'])
def test_lock_up_is_finite_and_clamped(name):
    model = make_model(name)
    fx, fy, _ = model.forces(-1.0, 0.05, 4000.0)
    assert np.isfinite(fx) and np.isfinite(fy)
    assert fx < 0.0 and fy < 0.0
    # At lock-up lam = 0 and the sliding branch gives Fx = mu Fz Ca kappa / root.
    t = math.tan(0.05)
    mu = MU0 * (1 - AS * 15.0 * math.hypot(1.0, t))
    root = math.hypot(CA, CB * t)
    if name == 'dugoff':
        assert fx == pytest.approx(-mu * 4000.0 * CA / root, rel=1e-12)
    below = model.forces(np.array([-1.5, -3.0]), 0.05, 4000.0)
    np.testing.assert_array_equal(below.fx, [fx, fx])
    np.testing.assert_array_equal(below.fy, [fy, fy])


@pytest.mark.parametrize('name', ['dugoff', 'modified_dugoff'])
def test_zero_slip_gives_zero_force(name):
    fx, fy, mz = make_model(name).forces(0.0, 0.0, 4000.0)
    assert (fx, fy, mz) == (0.0, 0.0, 0.0)


def test_friction_never_negative():
    # As * Vs > 1 would make mu negative and flip the force: it must stay at zero.
    fx, fy, _ = make_model('dugoff').forces(-0.9, 0.3, 4000.0, speed=1000.0)
    assert fx == 0.0 and fy == 0.0


def test_mu0_scales_saturated_force():
    # Full lock, no slip angle: Fx = -mu Fz with mu = mu0 (1 - As u).
    for mu0 in (0.3, 0.9, 1.2):
        fx, _, _ = make_model('dugoff', mu0=mu0).forces(-1.0, 0.0, 5000.0, speed=10.0)
        assert fx == pytest.approx(-mu0 * (1 - AS * 10.0) * 5000.0, rel=1e-12)


@pytest.mark.parametrize('speed', [5.0, 15.0, 30.0])
def test_modified_keeps_the_lateral_sign_at_any_slip_angle(speed):
    # Unlimited, g_y = (mu - 1.6)|tan a| + 1.5 < 0 beyond about 57 deg: Fy would flip sign.
    alpha = np.radians(np.linspace(0.5, 89.9, 400))
    fy = make_model('modified_dugoff').forces(0.0, alpha, 4000.0, speed=speed).fy
    plain = make_model('dugoff').forces(0.0, alpha, 4000.0, speed=speed).fy
    # Where Dugoff has grip left (mu = mu0 (1 - As Vs) > 0) the modified force is negative
    # too; where sliding speed has taken all friction both are zero.
    assert np.all(fy <= 0.0)
    np.testing.assert_array_equal(fy < 0.0, plain < 0.0)
    assert np.count_nonzero(plain < 0.0) > 100


def test_modified_correction_is_held_beyond_the_papers_range():
    # Beyond |kappa| = 1 and 20 deg the factors keep their value at the range end.
    # Pure lateral at 30 deg, u = 0 (mu = mu0 = 0.83):
    # g_y = (0.83 - 1.6) tan(20 deg) + 1.5 = -0.77 * 0.363970 + 1.5 = 1.219743
    model = make_model('modified_dugoff')
    plain = make_model('dugoff')
    alpha = math.radians(30.0)
    ratio = model.forces(0.0, alpha, 4000.0, speed=0.0).fy / plain.forces(
        0.0, alpha, 4000.0, speed=0.0).fy
    assert ratio == pytest.approx(1.219743, rel=1e-6)
    # Driving slip kappa = 4, u = 0: g_x(|kappa| = 1) = (1.15 - 0.6225) - (1.63 - 0.6225) + 1.5
    # = 1.02 exactly (mu = 0.83, 0.75 mu = 0.6225); unlimited it would be 16.9.
    ratio = model.forces(4.0, 0.0, 4000.0, speed=0.0).fx / plain.forces(
        4.0, 0.0, 4000.0, speed=0.0).fx
    assert ratio == pytest.approx(1.02, rel=1e-12)


def test_modified_factors_never_negative():
    # gx_constant = 0.1 makes g_x = 0.5275 - 1.0075 + 0.1 < 0 at |kappa| = 1: clamped to 0.
    model = make_model('modified_dugoff', gx_constant=0.1)
    fx = model.forces(-1.0, 0.0, 4000.0, speed=0.0).fx
    assert fx == 0.0
