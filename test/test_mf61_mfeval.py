"""mf61 against MFeval 4.0 at the four cases of issue 13 (values of MFeval, to 1e-4)."""

import math

from mf61_test_utils import edited_tir, VAN
import numpy as np
import pytest

from tire_force_node.models import make_model


def test_equivalent_slip_angles_in_mz_are_mfevals():
    # A54/A55: atan(sqrt(tan^2 alpha_t + (Kxk/Kya' kappa)^2)); the book's form gave 3.7829.
    out = make_model('mf61').outputs(0.05, 0.05, 4000.0, speed=20.0, camber=0.0)
    assert float(out.mz) == pytest.approx(3.9059, rel=1e-4)


def test_kappa_and_alpha_saturate_to_the_file_ranges_not_to_a_locked_wheel():
    # KPUMIN = -1.5 of the car file, not max(KPUMIN, -1); the book-clamped values were
    # Fx = -2946.58 N, Fy = -266.30 N.
    out = make_model('mf61').forces(-1.5, 0.1, 4000.0, speed=20.0)
    assert float(out.fx) == pytest.approx(-2831.10, rel=1e-4)
    assert float(out.fy) == pytest.approx(-84.24, rel=1e-4)
    below = make_model('mf61').forces(-3.0, 0.1, 4000.0, speed=20.0)  # held at KPUMIN
    np.testing.assert_array_equal(below, out)


def test_rolling_resistance_of_a_locked_wheel_is_zero():
    # My fades with the wheel speed (1 + kappa) Vx, whatever the vehicle speed (was -21.09).
    out = make_model('mf61').outputs(-1.0, 0.0, 8000.0, speed=20.0)
    assert abs(float(out.my)) < 1e-4


@pytest.mark.parametrize('wheel_speed, factor', [(0.5, math.sin(math.pi / 4)),
                                                 (-0.5, -math.sin(math.pi / 4)),
                                                 (-3.0, -1.0), (1.5, 1.0)])
def test_rolling_resistance_follows_the_wheel_speed(tmp_path, wheel_speed, factor):
    # VXLOW = 1 m/s; with VXLOW = 1 mm/s the same point has no low-speed factor (V = 20 m/s
    # is far above both, so nothing else changes).
    kappa = wheel_speed / 20.0 - 1.0
    quick = make_model('mf61', tir_file=str(edited_tir(tmp_path, {'VXLOW': '0.001'})))
    my = make_model('mf61').outputs(kappa, 0.02, 5000.0, speed=20.0).my
    # The quick model only reverses My when the wheel spins backwards.
    raw = float(quick.outputs(kappa, 0.02, 5000.0, speed=20.0).my) * math.copysign(
        1.0, wheel_speed)
    assert raw < 0.0
    assert float(my) == pytest.approx(factor * raw, rel=1e-12)


@pytest.mark.parametrize('changes', [{}, {'LFZO': '0.8'}, {'SSZ2': '0.05', 'LS': '1.3'}])
def test_moment_arm_of_fx_is_mfevals_a56(tmp_path, changes):
    # s = R0 (SSZ1 + SSZ2 Fy/FNOMIN + (SSZ3 + SSZ4 dfz) gamma) LS, visible at alpha = 0 on
    # the van file (SSZ3, SSZ4 != 0): Mz - Mz(every SSZ = 0) = s Fx.
    path = edited_tir(tmp_path, changes, base=VAN)
    no_arm = edited_tir(tmp_path, {**changes, 'SSZ1': '0', 'SSZ2': '0', 'SSZ3': '0',
                                   'SSZ4': '0'}, base=VAN, name='no_arm.tir')
    model = make_model('mf61', tir_file=str(path))
    c = model.coefficients
    gamma, fz = math.radians(-5.0), 3800.0
    out = model.outputs(0.1, 0.0, fz, speed=20.0, camber=gamma)
    base = make_model('mf61', tir_file=str(no_arm)).outputs(0.1, 0.0, fz, speed=20.0,
                                                            camber=gamma)
    dfz = (fz - c['LFZO'] * c['FNOMIN']) / (c['LFZO'] * c['FNOMIN'])
    s = c['UNLOADED_RADIUS'] * (c['SSZ1'] + c['SSZ2'] * float(out.fy) / c['FNOMIN']
                                + (c['SSZ3'] + c['SSZ4'] * dfz) * gamma) * c['LS']
    assert float(out.fx) == float(base.fx) and abs(s * float(out.fx)) > 1.0
    assert float(out.mz - base.mz) == pytest.approx(s * float(out.fx), rel=1e-9)
