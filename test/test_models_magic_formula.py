"""Magic Formula: the 1987 table by hand, the fixed set, and the combined-slip method."""

import math

import numpy as np
import pytest

from tire_force_node.models import make_model
from tire_force_node.models.magic_formula import bakker_coefficients


def test_table_longitudinal_hand_value():
    # Fz = 4 kN, kappa = 10 %:
    # D = -21.3 * 16 + 1144 * 4 = 4235.2; BCD = (49.6 * 16 + 226 * 4) e^(-0.069 * 4) = 1288.2
    # B = 1288.2 / (1.65 * 4235.2) = 0.184337; E = -0.006 * 16 + 0.056 * 4 + 0.486 = 0.614
    # Bx = 1.84337; phi = 1.84337 - 0.614 (1.84337 - atan 1.84337) = 1.37074
    # Fx = 4235.2 sin(1.65 atan 1.37074) = 4234.4
    fx, fy, mz = make_model('magic_formula').forces(0.1, 0.0, 4000.0)
    assert fx == pytest.approx(4234.4, abs=0.5)
    assert fy == 0.0 and mz == 0.0


def test_table_lateral_and_aligning_hand_values():
    # Fz = 4 kN, alpha = 5 deg:
    # Fy: D = -22.1 * 16 + 1011 * 4 = 3690.4; BCD = 1078 sin(1.82 atan(0.208 * 4)) = 1027.6
    #     B = 0.214196; E = -0.354 * 4 + 0.707 = -0.709
    #     Fy = 3690.4 sin(1.3 atan 1.24922) = 3389.6
    # Mz: D = -2.72 * 16 - 2.28 * 4 = -52.64
    #     BCD = (-1.86 * 16 - 2.73 * 4) e^(-0.44) = -26.199
    #     B = 0.207378; E = -0.07 * 16 + 0.643 * 4 - 4.04 = -2.588
    #     Mz = -52.64 sin(2.45623) = -33.32
    # ISO: +alpha gives -Fy and +Mz.
    fx, fy, mz = make_model('magic_formula').forces(0.0, math.radians(5.0), 4000.0)
    assert fy == pytest.approx(-3389.6, abs=0.5)
    assert mz == pytest.approx(33.32, abs=0.02)
    assert fx == 0.0


def test_table_coefficients_at_4kn():
    b, c, d, e = bakker_coefficients('fx', np.array(4.0))
    assert [float(c), float(d), float(e)] == pytest.approx([1.65, 4235.2, 0.614])
    assert float(b) == pytest.approx(0.184337, rel=1e-5)


def test_fixed_set_defaults_equal_table_at_4kn():
    table = make_model('magic_formula')
    fixed = make_model('magic_formula', coefficients='fixed')
    kappa = np.linspace(-1.0, 1.0, 41)[:, None]
    alpha = np.radians(np.linspace(-20.0, 20.0, 41))[None, :]
    for a, b in zip(table.forces(kappa, alpha, 4000.0), fixed.forces(kappa, alpha, 4000.0)):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)


def test_fixed_set_formula_and_shifts():
    # Fx = D sin(C atan(B x - E (B x - atan B x))) + Sv with x = kappa + Sh
    model = make_model('magic_formula', coefficients='fixed', bx=10.0, cx=1.6, dx=5000.0,
                       ex=0.5, shx=0.01, svx=100.0)
    bx = 10.0 * (0.05 + 0.01)
    expected = 5000.0 * math.sin(1.6 * math.atan(bx - 0.5 * (bx - math.atan(bx)))) + 100.0
    assert model.forces(0.05, 0.0, 4000.0).fx == pytest.approx(expected, rel=1e-12)


def test_friction_scale_scales_peak_not_stiffness():
    base = make_model('magic_formula')
    low = make_model('magic_formula', friction_scale=0.5)
    kappa = np.linspace(0.0, 1.0, 2001)
    assert low.forces(kappa, 0.0, 4000.0).fx.max() == pytest.approx(
        0.5 * base.forces(kappa, 0.0, 4000.0).fx.max(), rel=1e-4)
    tiny = 1e-6
    assert low.forces(tiny, 0.0, 4000.0).fx == pytest.approx(
        base.forces(tiny, 0.0, 4000.0).fx, rel=1e-5)


def _mf(x, b, c, d, e, sh=0.0, sv=0.0):
    xb = b * (x + sh)
    return d * np.sin(c * np.arctan(xb - e * (xb - np.arctan(xb)))) + sv


def test_combined_reduces_exactly_to_pure_slip_table():
    model = make_model('magic_formula')
    kappa = np.linspace(-1.0, 1.0, 101)
    alpha = np.radians(np.linspace(-20.0, 20.0, 101))
    bx, cx, dx, ex = bakker_coefficients('fx', np.array(5.0))
    by, cy, dy, ey = bakker_coefficients('fy', np.array(5.0))
    bz, cz, dz, ez = bakker_coefficients('mz', np.array(5.0))
    # Table units: kappa in %, alpha in deg; ISO signs: Fy = -MF, Mz = -MF (table Mz < 0).
    np.testing.assert_allclose(model.forces(kappa, 0.0, 5000.0).fx,
                               _mf(100.0 * kappa, bx, cx, dx, ex), rtol=1e-12)
    pure_y = model.forces(0.0, alpha, 5000.0)
    np.testing.assert_allclose(pure_y.fy, -_mf(np.degrees(alpha), by, cy, dy, ey),
                               rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(pure_y.mz, -_mf(np.degrees(alpha), bz, cz, dz, ez),
                               rtol=1e-12, atol=1e-9)


def test_combined_reduces_exactly_to_pure_slip_fixed_with_shifts():
    model = make_model('magic_formula', coefficients='fixed',
                       bx=12.0, cx=1.5, dx=4500.0, ex=0.3, shx=0.004, svx=30.0,
                       by=9.0, cy=1.3, dy=3800.0, ey=-0.5, shy=0.002, svy=-25.0)
    kappa = np.linspace(-1.0, 1.0, 101)
    alpha = np.linspace(-0.35, 0.35, 101)
    np.testing.assert_allclose(model.forces(kappa, 0.0, 3000.0).fx,
                               _mf(kappa, 12.0, 1.5, 4500.0, 0.3, 0.004, 30.0), rtol=1e-12)
    np.testing.assert_allclose(model.forces(0.0, alpha, 3000.0).fy,
                               -_mf(alpha, 9.0, 1.3, 3800.0, -0.5, 0.002, -25.0), rtol=1e-12)


def test_combined_never_exceeds_pure_peak():
    model = make_model('magic_formula')
    kappa = np.linspace(-1.0, 1.0, 201)[:, None]
    alpha = np.radians(np.linspace(-20.0, 20.0, 201))[None, :]
    for fz in (2000.0, 4000.0, 8000.0):
        fx, fy, _ = model.forces(kappa, alpha, fz)
        dx = np.abs(model.forces(np.linspace(0, 1, 4001), 0.0, fz).fx).max()
        dy = np.abs(model.forces(0.0, np.radians(np.linspace(0, 30, 4001)), fz).fy).max()
        ellipse = (fx / dx) ** 2 + (fy / dy) ** 2
        assert ellipse.max() <= 1.0 + 1e-9
        # And combined slip really takes force away from the pure curves.
        pure_fx = model.forces(kappa, 0.0, fz).fx
        assert np.all(np.abs(fx) <= np.abs(pure_fx) + 1e-9)
        assert np.abs(fx[150, 150]) < np.abs(pure_fx[150, 0])


def test_table_is_odd_in_both_slips():
    model = make_model('magic_formula')
    kappa = np.linspace(0.0, 1.0, 21)[:, None]
    alpha = np.radians(np.linspace(0.0, 15.0, 16))[None, :]
    pos = model.forces(kappa, alpha, 4000.0)
    neg_k = model.forces(-kappa, alpha, 4000.0)
    neg_a = model.forces(kappa, -alpha, 4000.0)
    np.testing.assert_allclose(neg_k.fx, -pos.fx, atol=1e-9)
    np.testing.assert_allclose(neg_k.fy, pos.fy, atol=1e-9)
    np.testing.assert_allclose(neg_a.fy, -pos.fy, atol=1e-9)
    np.testing.assert_allclose(neg_a.mz, -pos.mz, atol=1e-9)
    np.testing.assert_allclose(neg_a.fx, pos.fx, atol=1e-9)


def test_load_above_table_limit_is_counted_as_clamped():
    model = make_model('magic_formula')
    counts = model.clamp_counts(0.1, 0.0, [4000.0, 20000.0, 20001.0, 1e9])
    assert counts['normal_load'] == 2
    # The table is evaluated at 20 kN above it: the same force as at 20 kN.
    assert model.forces(0.1, 0.0, 1e9).fx == model.forces(0.1, 0.0, 20000.0).fx
    fixed = make_model('magic_formula', coefficients='fixed')
    assert fixed.clamp_counts(0.1, 0.0, 1e9).get('normal_load', 0) == 0
