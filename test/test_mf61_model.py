"""
MF 6.1 equations checked against what follows from the coefficients alone.

Closed forms (Pacejka 2012, 4.E): Kxk = Fz (PKX1 + PKX2 dfz) exp(PKX3 dfz)
(1 + PPX1 dpi + PPX2 dpi^2) LKX is the slope of Fx0 where kappa + SHx = 0;
Kya = PKY1 Fz0 (1 + PPY1 dpi) sin(PKY4 atan(Fz / (Fz0 PKY2 (1 + PPY2 dpi)))) LKY the
slope of Fy0 in tan(alpha) where tan(alpha) + SHy = 0; the curves peak at SV +- D with
Dx = mux Fz, Dy = muy Fz. dfz = (Fz - Fz0)/Fz0, dpi = (p - p0)/p0.
"""

import math

from mf61_test_utils import edited_tir, VAN
import numpy as np
import pytest

from tire_force_node.models import make_model
from tire_force_node.models.tir_equations import evaluate

SPEED = 20.0
LOADS = np.array([2000.0, 4000.0, 6800.0])  # dfz = -0.5, 0, 0.7 for the car's Fz0 = 4000 N


def car(**parameters):
    return make_model('mf61', **parameters)


def van(**parameters):
    return make_model('mf61', tir_file='van_185_80R14.tir', **parameters)


def _dfz(c, fz):
    return (fz - c['FNOMIN'] * c['LFZO']) / (c['FNOMIN'] * c['LFZO'])


def _dpi(model):
    return model.settings.pressure_ratio - 1.0


def kxk_closed_form(model, fz):
    c, dfz, dpi = model.coefficients, _dfz(model.coefficients, fz), _dpi(model)
    return (fz * (c['PKX1'] + c['PKX2'] * dfz) * np.exp(c['PKX3'] * dfz)
            * (1 + c['PPX1'] * dpi + c['PPX2'] * dpi ** 2) * c['LKX'])


def kya_closed_form(model, fz):
    c, dpi = model.coefficients, _dpi(model)
    fz0 = c['FNOMIN'] * c['LFZO']
    return (c['PKY1'] * fz0 * (1 + c['PPY1'] * dpi)
            * np.sin(c['PKY4'] * np.arctan(fz / (fz0 * c['PKY2'] * (1 + c['PPY2'] * dpi))))
            * c['LKY'])


def slope_kappa(model, fz, h=1e-5):
    c, dfz = model.coefficients, _dfz(model.coefficients, fz)
    k0 = -(c['PHX1'] + c['PHX2'] * dfz) * c['LHX']
    return (model.forces(k0 + h, 0.0, fz, SPEED).fx
            - model.forces(k0 - h, 0.0, fz, SPEED).fx) / (2 * h)


def slope_tan_alpha(model, fz, h=1e-5):
    c, dfz = model.coefficients, _dfz(model.coefficients, fz)
    a0 = np.arctan(-(c['PHY1'] + c['PHY2'] * dfz) * c['LHY'])
    slope = (model.forces(0.0, a0 + h, fz, SPEED).fy
             - model.forces(0.0, a0 - h, fz, SPEED).fy) / (2 * h)
    return slope * np.cos(a0) ** 2  # dFy/dtan(alpha) = dFy/dalpha cos^2(alpha)


@pytest.mark.parametrize('make', [car, van])
def test_signs_iso_w(make):
    model = make()
    assert model.forces(0.05, 0.0, 4000.0, SPEED).fx > 0
    assert model.forces(-0.05, 0.0, 4000.0, SPEED).fx < 0
    assert model.forces(0.0, 0.05, 4000.0, SPEED).fy < 0
    assert model.forces(0.0, -0.05, 4000.0, SPEED).fy > 0
    assert model.forces(0.0, math.radians(2.0), 4000.0, SPEED).mz > 0
    assert model.forces(0.0, -math.radians(2.0), 4000.0, SPEED).mz < 0
    # Rolling resistance opposes the forward spin (about +y): My < 0.
    assert model.outputs(0.0, 0.0, 4000.0, SPEED).my < 0


def test_camber_thrust_follows_the_camber_stiffness():
    # Kyg0 = Fz (PKY6 + PKY7 dfz)(1 + PPY5 dpi) LKYC is dFy/dgamma at zero slip (central
    # difference: the |gamma| terms cancel); PKY6 = -0.9004 < 0: +gamma gives -Fy.
    model = car()
    c = model.coefficients
    h = 1e-4
    for fz in LOADS:
        slope = (model.forces(0.0, 0.0, fz, SPEED, camber=h).fy
                 - model.forces(0.0, 0.0, fz, SPEED, camber=-h).fy) / (2 * h)
        kyg0 = fz * (c['PKY6'] + c['PKY7'] * _dfz(c, fz)) * c['LKYC']
        assert slope == pytest.approx(kyg0, rel=5e-3)
        assert slope < 0


@pytest.mark.parametrize('make, pressure', [(car, 0.0), (car, 260000.0), (car, 180000.0),
                                            (van, 0.0)])
def test_slip_stiffnesses_match_the_closed_forms(make, pressure):
    model = make(pressure=pressure)
    for fz in LOADS:
        assert slope_kappa(model, fz) == pytest.approx(kxk_closed_form(model, fz), rel=1e-5)
        assert slope_tan_alpha(model, fz) == pytest.approx(kya_closed_form(model, fz),
                                                           rel=1e-5)


def test_pressure_changes_the_stiffness_by_the_pp_coefficients():
    # Kxk(p) / Kxk(p0) = 1 + PPX1 dpi + PPX2 dpi^2 = 1 - 0.3489 * 0.2 + 0.382 * 0.04 at
    # p = 264 kPa (dpi = 0.2).
    nominal, raised = car(), car(pressure=264000.0)
    ratio = slope_kappa(raised, 4000.0) / slope_kappa(nominal, 4000.0)
    assert ratio == pytest.approx(1 - 0.3489 * 0.2 + 0.382 * 0.04, rel=1e-5)
    # pressure = 0 means the file's INFLPRES (220 kPa).
    np.testing.assert_array_equal(car(pressure=0.0).forces(0.1, 0.1, 4000.0),
                                  car(pressure=220000.0).forces(0.1, 0.1, 4000.0))


@pytest.mark.parametrize('make, scale', [(car, 1.0), (van, 1.0), (car, 0.6)])
def test_peaks_are_dx_and_dy_times_the_load(make, scale):
    model = make(friction_scale=scale)
    c = model.coefficients
    kappa = np.linspace(-0.6, 0.6, 24001)
    alpha = np.linspace(-0.5, 0.5, 20001)
    for fz in LOADS:
        dfz = _dfz(c, fz)
        lmux, lmuy = c['LMUX'] * scale, c['LMUY'] * scale
        dx = (c['PDX1'] + c['PDX2'] * dfz) * lmux * fz
        svx = fz * (c['PVX1'] + c['PVX2'] * dfz) * c['LVX'] * lmux
        dy = (c['PDY1'] + c['PDY2'] * dfz) * lmuy * fz
        svy = fz * (c['PVY1'] + c['PVY2'] * dfz) * c['LVY'] * lmuy
        fx = model.forces(kappa, 0.0, fz, SPEED).fx - svx
        fy = model.forces(0.0, alpha, fz, SPEED).fy - svy
        assert fx.max() == pytest.approx(dx, rel=1e-6)
        assert fx.min() == pytest.approx(-dx, rel=1e-6)
        assert fy.max() == pytest.approx(dy, rel=1e-6)
        assert fy.min() == pytest.approx(-dy, rel=1e-6)


@pytest.mark.parametrize('make', [car, van])
def test_combined_equations_reduce_to_pure_slip(make):
    model = make()
    c, settings = model.coefficients, model.settings
    kappa = np.linspace(-0.8, 0.8, 41)
    alpha = np.linspace(-0.4, 0.4, 41)
    for gamma in (0.0, 0.03, -0.05):
        for fz in LOADS:
            pure_x = evaluate(c, kappa, 0.0, gamma, fz, SPEED, settings)
            np.testing.assert_allclose(pure_x.fx, pure_x.fx0, rtol=1e-13, atol=1e-9)
            pure_y = evaluate(c, 0.0, alpha, gamma, fz, SPEED, settings)
            np.testing.assert_allclose(pure_y.fy, pure_y.fy0, rtol=1e-13, atol=1e-9)
            # Mz = Mz0 + s Fx, s = R0 (SSZ1 + SSZ2 Fy/Fz0 + (SSZ3 + SSZ4 dfz) gamma) LS (A56).
            s = c['UNLOADED_RADIUS'] * (c['SSZ1'] + c['SSZ2'] * pure_y.fy / c['FNOMIN']
                                        + (c['SSZ3'] + c['SSZ4'] * _dfz(c, fz))
                                        * gamma) * c['LS']
            np.testing.assert_allclose(pure_y.mz - s * pure_y.fx, pure_y.mz0,
                                       rtol=1e-12, atol=1e-9)
    # With both slips the combined forces are below the pure ones.
    both = evaluate(c, 0.15, 0.12, 0.0, 4000.0, SPEED, settings)
    assert abs(both.fx) < 0.9 * abs(both.fx0) and abs(both.fy) < 0.9 * abs(both.fy0)


def _grid():
    kappa = np.linspace(-0.5, 0.5, 9)[:, None, None]
    alpha = np.linspace(-0.3, 0.3, 7)[None, :, None]
    gamma = np.array([-0.1, 0.0, 0.06])[None, None, :]
    return kappa, alpha, gamma


@pytest.mark.parametrize('make', [car, van])
def test_a_tyre_mounted_on_the_other_side_is_the_mirror_image(make):
    kappa, alpha, gamma = _grid()
    left, right = make(tyre_side='file'), make(tyre_side='right')
    assert make(tyre_side='left').settings.mirror is False and right.settings.mirror
    a = left.outputs(kappa, -alpha, 5000.0, SPEED, camber=-gamma)
    b = right.outputs(kappa, alpha, 5000.0, SPEED, camber=gamma)
    np.testing.assert_allclose(b.fx, a.fx, rtol=1e-13)
    np.testing.assert_allclose(b.fy, -a.fy, rtol=1e-13)
    np.testing.assert_allclose(b.mx, -a.mx, rtol=1e-13)
    np.testing.assert_allclose(b.my, a.my, rtol=1e-13)
    np.testing.assert_allclose(b.mz, -a.mz, rtol=1e-13)
    # The tyre is not symmetric itself (ply steer, conicity): mirroring changes it.
    assert np.max(np.abs(b.fy + left.outputs(kappa, -alpha, 5000.0, SPEED, -gamma).fy)) < 1e-6
    assert np.max(np.abs(b.fy - left.outputs(kappa, alpha, 5000.0, SPEED, gamma).fy)) > 10.0


def test_right_file_is_mirrored_on_the_left(tmp_path):
    right_file = str(edited_tir(tmp_path, {'TYRESIDE': "'Right'"}))
    kappa, alpha, gamma = _grid()
    as_measured = make_model('mf61', tir_file=right_file, tyre_side='right')
    assert not as_measured.settings.mirror
    np.testing.assert_array_equal(as_measured.forces(kappa, alpha, 4000.0, camber=gamma),
                                  car().forces(kappa, alpha, 4000.0, camber=gamma))
    mirrored = make_model('mf61', tir_file=right_file, tyre_side='left')
    np.testing.assert_array_equal(mirrored.forces(kappa, alpha, 4000.0, camber=gamma),
                                  car(tyre_side='right').forces(kappa, alpha, 4000.0,
                                                                camber=gamma))


def test_mirrored_ranges_are_counted_on_the_mounted_side(tmp_path):
    path = str(edited_tir(tmp_path, {'ALPMIN': '-0.3', 'ALPMAX': '0.5'}))
    alpha = np.array([0.4, -0.4])
    assert make_model('mf61', tir_file=path).clamp_counts(0.0, alpha, 4000.0)[
        'slip_angle'] == 1
    right = make_model('mf61', tir_file=path, tyre_side='right')
    assert right.clamp_counts(0.0, alpha, 4000.0)['slip_angle'] == 1
    # The right tyre at +0.4 rad is the file's tyre at -0.4 rad: clamped to -0.3.
    np.testing.assert_array_equal(right.forces(0.0, 0.4, 4000.0).fy,
                                  right.forces(0.0, 0.3, 4000.0).fy)


@pytest.mark.parametrize('key, value', [('LMUY', 0.5), ('LKY', 2.0), ('LMUX', 0.5),
                                        ('LKX', 2.0)])
def test_scaling_factors_scale_peak_or_stiffness(tmp_path, key, value):
    base = car()
    scaled = make_model('mf61', tir_file=str(edited_tir(tmp_path, {key: str(value)})))
    for fz in (3000.0, 5000.0):
        peak_x = np.max(np.abs(scaled.forces(np.linspace(0, 0.5, 5001), 0.0, fz, SPEED).fx))
        peak_x0 = np.max(np.abs(base.forces(np.linspace(0, 0.5, 5001), 0.0, fz, SPEED).fx))
        peak_y = np.max(np.abs(scaled.forces(0.0, np.linspace(0, 0.5, 5001), fz, SPEED).fy))
        peak_y0 = np.max(np.abs(base.forces(0.0, np.linspace(0, 0.5, 5001), fz, SPEED).fy))
        kx, kx0 = slope_kappa(scaled, fz), slope_kappa(base, fz)
        ky, ky0 = slope_tan_alpha(scaled, fz), slope_tan_alpha(base, fz)
        # A friction factor scales its peak (and leaves the stiffness); a stiffness factor
        # scales the stiffness (and leaves the peak). The other direction is untouched.
        expected = {'LMUY': (1, 1, value, 1), 'LKY': (1, 1, 1, value),
                    'LMUX': (value, 1, 1, 1), 'LKX': (1, value, 1, 1)}[key]
        assert peak_x / peak_x0 == pytest.approx(expected[0], rel=2e-3)
        assert kx / kx0 == pytest.approx(expected[1], rel=1e-5)
        assert peak_y / peak_y0 == pytest.approx(expected[2], rel=2e-3)
        assert ky / ky0 == pytest.approx(expected[3], rel=1e-5)


def test_nominal_load_scale_lfzo(tmp_path):
    # With Fz0' = LFZO Fz0 every force and Mz are homogeneous in (Fz, Fz0'):
    # F(2 Fz; LFZO = 2) = 2 F(Fz; LFZO = 1) (up to the 1e-6 epsilons of 4.E6a), with
    # SSZ2 = 0: the moment arm s (A56) divides Fy by the unscaled FNOMIN.
    doubled = make_model('mf61', tir_file=str(edited_tir(tmp_path, {'LFZO': '2',
                                                                    'SSZ2': '0'})))
    single = make_model('mf61', tir_file=str(edited_tir(tmp_path, {'SSZ2': '0'},
                                                        name='single.tir')))
    kappa, alpha, gamma = _grid()
    a = single.forces(kappa, alpha, 2500.0, SPEED, camber=gamma)
    b = doubled.forces(kappa, alpha, 5000.0, SPEED, camber=gamma)
    for x, y in zip(a, b):
        np.testing.assert_allclose(y, 2 * x, rtol=1e-6, atol=1e-6)


def test_moment_scales_and_shift_factors(tmp_path):
    kappa, alpha, gamma = _grid()
    base = car().outputs(kappa, alpha, 4000.0, SPEED, camber=gamma)
    moments = make_model('mf61', tir_file=str(edited_tir(tmp_path, {'LMX': '2', 'LMY': '3'})))
    scaled = moments.outputs(kappa, alpha, 4000.0, SPEED, camber=gamma)
    np.testing.assert_allclose(scaled.mx, 2 * base.mx, rtol=1e-12)
    np.testing.assert_allclose(scaled.my, 3 * base.my, rtol=1e-12)
    # LHX = 0 removes the shift SHx: Fx(kappa = 0) is the vertical shift SVx alone,
    # SVx = Fz (PVX1 + PVX2 dfz) LVX LMUX = 4000 * 1.5973e-5 at Fz = Fz0.
    no_shx = make_model('mf61', tir_file=str(edited_tir(tmp_path, {'LHX': '0'})))
    assert float(no_shx.forces(0.0, 0.0, 4000.0, SPEED).fx) == pytest.approx(4000 * 1.5973e-5,
                                                                             rel=1e-9)


def test_friction_scale_is_lmux_and_lmuy(tmp_path):
    path = str(edited_tir(tmp_path, {'LMUX': '0.55', 'LMUY': '0.55'}))
    kappa, alpha, gamma = _grid()
    a = car(friction_scale=0.55).outputs(kappa, alpha, 4000.0, SPEED, camber=gamma)
    b = make_model('mf61', tir_file=path).outputs(kappa, alpha, 4000.0, SPEED, camber=gamma)
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-12)


def test_rolling_resistance_closed_form():
    # My = -R0 Fz0 LMY (QSY1 + QSY3 V/V0 + QSY4 (V/V0)^4) (Fz/Fz0)^QSY7 (p/p0)^QSY8 at zero
    # camber (QSY2 = 0 for this file).
    model = car(pressure=250000.0)
    v, fz = 25.0, 3000.0
    expected = (-0.3135 * 4000 * (0.00702 + 0.001515 * v / 16.7 + 8.514e-5 * (v / 16.7) ** 4)
                * (fz / 4000) ** 0.9008 * (250000 / 220000) ** -0.4089)
    assert float(model.outputs(0.03, 0.02, fz, v).my) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize('make', [car, van])
def test_continuous_around_vxlow_and_zero_at_standstill(make):
    model = make()
    vxlow = model.coefficients['VXLOW']
    speeds = np.linspace(0.0, 2 * vxlow, 4001)
    out = model.outputs(0.1, 0.05, 4000.0, speeds, camber=0.02)
    for name in ('fx', 'fy', 'mz', 'my', 'mx'):
        values = getattr(out, name)
        # Steps between neighbours (0.0005 m/s apart) stay below 1 % of the range.
        assert np.max(np.abs(np.diff(values))) < 0.01 * np.ptp(values) + 1e-9, name
    for name in ('fx', 'fy', 'mz', 'my'):
        values = getattr(model.outputs(0.1, 0.05, 4000.0,
                                       vxlow * np.array([1 - 1e-9, 1.0, 1 + 1e-9]),
                                       camber=0.02), name)
        np.testing.assert_allclose(values, values[1], rtol=1e-6, atol=1e-6)
    standstill = model.outputs(0.1, 0.05, 4000.0, 0.0, camber=0.02)
    for name in ('fx', 'fy', 'mz', 'my'):
        assert abs(float(getattr(standstill, name))) < 1e-9, name


@pytest.mark.parametrize('index, name, limit', [(0, 'slip_ratio', 1.5), (1, 'slip_angle', 1.5),
                                                (4, 'camber', 0.175)])
def test_inputs_are_clamped_continuously_at_the_file_limits(index, name, limit):
    model = car()

    def at(value):
        args = [0.05, 0.03, 4000.0, SPEED, 0.01]
        args[index] = value
        return np.array(model.outputs(*args))

    for sign in (1.0, -1.0):
        edge = sign * limit
        np.testing.assert_allclose(at(edge * (1 + 1e-9)), at(edge * (1 - 1e-9)),
                                   rtol=1e-6, atol=1e-6)
        np.testing.assert_array_equal(at(edge * 1.3), at(edge))
    args = [0.05, 0.03, 4000.0, SPEED, 0.01]
    args[index] = np.array([0.0, limit * 0.99, limit * 1.01, -limit * 1.2])
    assert model.clamp_counts(*args)[name] == 2


def test_load_is_held_at_fzmax_and_fades_below_fzmin():
    model = car()
    args = (0.08, 0.06)

    def at(fz):
        return np.array(model.outputs(*args, fz, SPEED, camber=0.02))[[0, 1, 3, 4, 5]]

    np.testing.assert_allclose(at(10000 * (1 + 1e-9)), at(10000 * (1 - 1e-9)), rtol=1e-6)
    # Held above FZMAX = 10 kN but My (index 3), which takes the load as given (MFeval).
    np.testing.assert_array_equal(at(25000.0)[[0, 1, 2, 4]], at(10000.0)[[0, 1, 2, 4]])
    assert at(25000.0)[3] < 1.5 * at(10000.0)[3] < 0.0
    np.testing.assert_allclose(at(100 * (1 + 1e-9)), at(100 * (1 - 1e-9)), rtol=1e-6)
    # Below FZMIN = 100 N the outputs are those at FZMIN times Fz/FZMIN: at 40 N, 0.4.
    np.testing.assert_allclose(at(40.0), 0.4 * at(100.0), rtol=1e-12)
    assert np.all(np.abs(at(1e-9)) < 1e-6)
    counts = model.clamp_counts(0.0, 0.0, np.array([-5.0, 0.0, 50.0, 4000.0, 12000.0]))
    assert counts['normal_load'] == 2  # 50 N and 12000 N; Fz <= 0 is airborne, not clamped


def test_van_has_no_overturning_moment_and_load_proportional_rolling_resistance():
    # Its source has QSX* = 0 and My = -R0 Fz QSY1 (PAC2002), here QSY7 = 1, QSY8 = 0.
    out = van().outputs(np.array([0.0, 0.1]), 0.05, 3000.0, SPEED)
    np.testing.assert_array_equal(out.mx, 0.0)
    np.testing.assert_allclose(out.my, -0.376 * 3000.0 * 0.01, rtol=1e-12)
    assert VAN.name == 'van_185_80R14.tir'


@pytest.mark.parametrize('kappa', [-0.3, 0.05, 0.2])
def test_combined_weightings_are_even_about_their_shifts(kappa):
    # Gxa = cos(RCX1 atan(Bxa x - Exa (Bxa x - atan(Bxa x)))) / Gxa0 with x = tan(alpha) +
    # RHX1 is even in x, so Fx(kappa, alpha) is symmetric about tan(alpha) = -RHX1, where it
    # is largest. The van's Fy has no kappa-induced part (RVY6 = 0), so Fy(kappa) =
    # Gyk Fy0 is symmetric about kappa = -(RHY1 + RHY2 dfz).
    model = car()
    shift = model.coefficients['RHX1']
    d = np.array([0.02, 0.1, 0.3])
    plus = model.forces(kappa, np.arctan(-shift + d), 4000.0, SPEED).fx
    minus = model.forces(kappa, np.arctan(-shift - d), 4000.0, SPEED).fx
    np.testing.assert_allclose(plus, minus, rtol=1e-12)
    peak = model.forces(kappa, np.arctan(-shift), 4000.0, SPEED).fx
    assert np.all(np.abs(peak) > np.abs(plus))
    tyre = van()
    c = tyre.coefficients
    fz = 5000.0
    centre = -(c['RHY1'] + c['RHY2'] * _dfz(c, fz))
    dk = np.array([0.01, 0.05, 0.2])
    np.testing.assert_allclose(tyre.forces(centre + dk, 0.1, fz, SPEED).fy,
                               tyre.forces(centre - dk, 0.1, fz, SPEED).fy, rtol=1e-12)


def test_low_speed_scales_the_shifts_by_the_cosine_ramp(tmp_path):
    # At kappa = alpha = 0 only the shifts SHx, SVx make Fx; below VXLOW they are scaled by
    # (1 - cos(pi v / VXLOW)) / 2, which is 0.1464 at v = VXLOW / 4 (a linear ramp: 0.25).
    # Fx is nearly linear in the shifts here (Bx SHx ~ 1e-3), hence rel=1e-3.
    model = car()
    vxlow = model.coefficients['VXLOW']
    ratio = (model.forces(0.0, 0.0, 4000.0, vxlow / 4).fx
             / model.forces(0.0, 0.0, 4000.0, 2 * vxlow).fx)
    assert float(ratio) == pytest.approx(0.5 * (1 - math.cos(math.pi / 4)), rel=1e-3)
    # The slip ratio itself is scaled by v / VXLOW: without shifts (LHX = LVX = 0), kappa
    # at VXLOW / 4 acts as kappa / 4 at full speed.
    no_shifts = make_model('mf61', tir_file=str(edited_tir(tmp_path, {'LHX': '0',
                                                                      'LVX': '0'})))
    kappa = np.array([-0.4, 0.02, 0.3])
    np.testing.assert_allclose(no_shifts.forces(kappa, 0.0, 4000.0, vxlow / 4).fx,
                               no_shifts.forces(kappa / 4, 0.0, 4000.0, 2 * vxlow).fx,
                               rtol=1e-12)
