"""
The models library's documented promises, each by a test that fails when it is broken.

Sign table, clamps and airborne loads (README *Sign convention and units*), every declared
parameter range (each model's ``PARAMETERS``), the fixed Magic Formula's friction scale, and
for mf61 the INFLPRES resolution of ``pressure = 0`` and the cos(alpha') of the pneumatic
trail, with edited ``.tir`` copies whose values differ from the defaults. The mf61 tests are
properties of the equations (limits, ratios) that MFeval's forms keep.
"""

import math

from mf61_test_utils import edited_tir
import numpy as np
import pytest
from tire_force_node.models import make_model, MAX_SLIP_ANGLE, MODEL_CLASSES, MODEL_NAMES

#: Models evaluated from a .tir file.
TIR_MODELS = [name for name in MODEL_NAMES if name.startswith('mf')]
#: Models whose aligning torque is not identically zero.
WITH_MZ = [name for name in MODEL_NAMES if name not in ('dugoff', 'modified_dugoff', 'linear')]


# --- the sign table --------------------------------------------------------------------

@pytest.mark.parametrize('name', MODEL_NAMES)
@pytest.mark.parametrize('alpha', [0.01, 0.04])
def test_positive_slip_angle_gives_negative_fy_at_any_slip_ratio(name, alpha):
    # Also under braking and driving: the sign of Fy follows alpha alone.
    model = make_model(name)
    for kappa in (-0.3, 0.0, 0.2):
        assert model.forces(kappa, alpha, 4000.0).fy < 0.0, kappa
        assert model.forces(kappa, -alpha, 4000.0).fy > 0.0, kappa


@pytest.mark.parametrize('name', MODEL_NAMES)
def test_slip_ratio_sign_gives_fx_sign_in_a_turn(name):
    model = make_model(name)
    for alpha in (-0.05, 0.0, 0.05):
        assert model.forces(0.08, alpha, 5000.0).fx > 0.0, alpha
        assert model.forces(-0.08, alpha, 5000.0).fx < 0.0, alpha


@pytest.mark.parametrize('name', WITH_MZ)
def test_positive_slip_angle_gives_positive_mz_at_small_angles(name):
    model = make_model(name)
    for alpha in (0.005, 0.02, 0.04):
        assert model.forces(0.0, alpha, 4000.0).mz > 0.0, alpha
        assert model.forces(0.0, -alpha, 4000.0).mz < 0.0, alpha


@pytest.mark.parametrize('name', ['dugoff', 'modified_dugoff', 'linear'])
def test_dugoff_and_linear_models_have_no_aligning_torque(name):
    mz = make_model(name).forces(np.linspace(-1, 1, 9)[:, None], np.linspace(-1, 1, 7),
                                 4000.0).mz
    np.testing.assert_array_equal(mz, 0.0)


def test_positive_camber_gives_negative_fy_for_the_car_tyre():
    # Camber is a rotation about x: +gamma tilts the top to -y; PKY6 < 0 in the car file.
    model = make_model('mf61')
    assert model.forces(0.0, 0.0, 4000.0, camber=0.05).fy < \
        model.forces(0.0, 0.0, 4000.0, camber=0.0).fy
    assert model.forces(0.0, 0.0, 4000.0, camber=-0.05).fy > \
        model.forces(0.0, 0.0, 4000.0, camber=0.0).fy


# --- clamps, load and speed --------------------------------------------------------------

@pytest.mark.parametrize('name', MODEL_NAMES)
def test_slip_ratio_below_the_floor_is_the_floor(name):
    # -1, the locked wheel, for the models of the sign table; a .tir model's floor is its
    # file's KPUMIN (below -1 the wheel spins backwards, docs/tir_models.md).
    model = make_model(name)
    floor = type(model).SLIP_RATIO_FLOOR
    lowest = floor if math.isfinite(floor) else model.coefficients['KPUMIN']
    assert lowest == -1.0 or name in TIR_MODELS
    for alpha in (0.0, 0.05):
        locked = model.forces(lowest, alpha, 4000.0)
        for below in (0.5, 6.0):
            np.testing.assert_array_equal(model.forces(lowest - below, alpha, 4000.0), locked)
    # Just above the floor is not clamped: the floor's value is not used there.
    assert model.forces(lowest + 0.01, 0.0, 4000.0).fx != model.forces(lowest, 0.0, 4000.0).fx
    counts = model.clamp_counts(np.array([lowest, lowest + 1e-3, lowest - 1e-3]), 0.0, 4000.0)
    assert counts['slip_ratio'] == 1


@pytest.mark.parametrize('name', MODEL_NAMES)
def test_negative_slip_angles_are_clamped_to_minus_the_limit(name):
    model = make_model(name)
    np.testing.assert_array_equal(model.forces(-0.1, -2.5, 4000.0),
                                  model.forces(-0.1, -MAX_SLIP_ANGLE, 4000.0))
    if name == 'mf61':
        return  # its file clamps at ALPMIN, ALPMAX = -+1.5 rad first (test_mf61_model.py)
    # The limit itself is inside the range, just beyond it is clamped.
    counts = model.clamp_counts(0.0, np.array([MAX_SLIP_ANGLE, -MAX_SLIP_ANGLE,
                                               np.nextafter(MAX_SLIP_ANGLE, 2.0)]), 4000.0)
    assert counts['slip_angle'] == 1


@pytest.mark.parametrize('name', MODEL_NAMES)
def test_exactly_zero_load_is_airborne_and_small_loads_are_not(name):
    model = make_model(name)
    fx, fy, mz = model.forces(np.array([-0.2, -0.2, -0.2]), 0.05, np.array([0.0, -0.0, 50.0]))
    assert (fx[0], fy[0], mz[0], fx[1], fy[1], mz[1]) == (0.0,) * 6
    assert fx[2] < 0.0 and fy[2] < 0.0


@pytest.mark.parametrize('name', MODEL_NAMES)
def test_the_speed_magnitude_is_used(name):
    model = make_model(name)
    for speed in (3.0, 25.0):
        np.testing.assert_array_equal(model.forces(-0.3, 0.1, 4000.0, speed=-speed),
                                      model.forces(-0.3, 0.1, 4000.0, speed=speed))
    # ... and the speed matters for the Dugoff friction and mf61's low speed: not ignored.
    if name not in ('magic_formula', 'linear'):
        assert model.forces(-0.3, 0.1, 4000.0, speed=0.5).fx != \
            model.forces(-0.3, 0.1, 4000.0, speed=25.0).fx


# --- every declared parameter range -------------------------------------------------------

def _numeric_specs():
    for name in MODEL_NAMES:
        for spec in MODEL_CLASSES[name].PARAMETERS:
            if spec.kind == 'float':
                yield pytest.param(name, spec, id=f'{name}.{spec.name}')


def _outside(end, direction):
    """Return a value just outside a finite range end (relative step, 1e-9 at zero)."""
    step = max(abs(end) * 1e-6, 1e-9)
    return end + direction * step


@pytest.mark.parametrize('name, spec', list(_numeric_specs()))
def test_each_numeric_parameter_refuses_values_outside_its_range(name, spec):
    cls = MODEL_CLASSES[name]
    for end, inclusive, direction in ((spec.minimum, spec.minimum_inclusive, -1.0),
                                      (spec.maximum, spec.maximum_inclusive, 1.0)):
        if not math.isfinite(end):
            continue
        for value in (_outside(end, direction),) + (() if inclusive else (end,)):
            with pytest.raises(ValueError) as info:
                cls(**{spec.name: value})
            assert spec.name in str(info.value) and spec.range_text() in str(info.value)
        if inclusive:
            # An inclusive end passes the range check (a model may still refuse it for
            # another reason: mf61's pressure above its file's PRESMAX).
            try:
                assert cls(**{spec.name: end}).parameters[spec.name] == end
            except ValueError as error:
                assert spec.range_text() not in str(error), error
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(ValueError, match=spec.name):
            cls(**{spec.name: bad})


@pytest.mark.parametrize('name', MODEL_NAMES)
def test_each_string_parameter_refuses_values_outside_its_choices(name):
    for spec in MODEL_CLASSES[name].PARAMETERS:
        if spec.kind == 'string' and spec.choices:
            with pytest.raises(ValueError, match=spec.name):
                MODEL_CLASSES[name](**{spec.name: 'not_a_choice'})
            for choice in spec.choices:
                assert MODEL_CLASSES[name](**{spec.name: choice}).parameters[spec.name] == \
                    choice


# --- the fixed Magic Formula's friction scale ---------------------------------------------

@pytest.mark.parametrize('scale', [0.5, 1.6])
def test_fixed_set_friction_scale_scales_each_peak_not_the_slip_stiffness(scale):
    base = make_model('magic_formula', coefficients='fixed')
    scaled = base.with_parameters(friction_scale=scale)
    p = base.parameters
    tiny = 1e-6
    # Slopes at zero slip: B C D for Fx(kappa), -Fy(alpha) and Mz(alpha), whatever the scale.
    for model in (base, scaled):
        assert model.forces(tiny, 0.0, 4000.0).fx / tiny == pytest.approx(
            p['bx'] * p['cx'] * p['dx'], rel=1e-4)
        assert -model.forces(0.0, tiny, 4000.0).fy / tiny == pytest.approx(
            p['by'] * p['cy'] * p['dy'], rel=1e-4)
        assert model.forces(0.0, tiny, 4000.0).mz / tiny == pytest.approx(
            p['bz'] * p['cz'] * p['dz'], rel=1e-4)
    slips = np.linspace(0.0, 1.0, 4001)
    peak_fx = scaled.forces(slips, 0.0, 4000.0).fx.max()
    peak_fy = -scaled.forces(0.0, slips, 4000.0).fy.min()
    assert (peak_fx, peak_fy) == pytest.approx((scale * p['dx'], scale * p['dy']), rel=1e-5)


# --- mf61: pressure 0 is the file's INFLPRES ----------------------------------------------

def test_mf61_pressure_zero_is_the_files_inflpres_not_nompres(tmp_path):
    path = edited_tir(tmp_path, {'INFLPRES': '260000'})  # NOMPRES stays 220000
    at_zero = make_model('mf61', tir_file=str(path))
    inputs = (np.array([-0.1, 0.05, 0.0]), np.array([0.02, -0.05, 0.1]), 4500.0)
    np.testing.assert_array_equal(at_zero.forces(*inputs),
                                  at_zero.with_parameters(pressure=260000.0).forces(*inputs))
    nominal = at_zero.with_parameters(pressure=220000.0).forces(*inputs)
    # PPX1, PPY1, PPZ1 are not zero: the pressure shows in every output.
    for got, other in zip(at_zero.forces(*inputs), nominal):
        assert np.all(np.abs(got - other) > 1e-3 * np.abs(other))


def test_mf61_pressure_outside_the_files_range_is_refused(tmp_path):
    path = edited_tir(tmp_path, {'PRESMIN': '150000', 'PRESMAX': '300000'})
    with pytest.raises(ValueError, match=r'pressure must be in \[150000, 300000\]'):
        make_model('mf61', tir_file=str(path), pressure=149000.0)
    with pytest.raises(ValueError, match='PRESMAX'):
        make_model('mf61', tir_file=str(path), pressure=300001.0)
    assert make_model('mf61', tir_file=str(path), pressure=300000.0).parameters['pressure'] == \
        300000.0


# --- mf61: the pneumatic trail carries cos(alpha') -----------------------------------------

def trail_only_tyre(tmp_path):
    """
    Return a copy of the car tyre whose Mz is the pneumatic trail term alone.

    Residual torque off (QDZ6-QDZ9 = 0), no Fx lever (SSZ1, SSZ2 = 0), no trail shift
    (QHZ*) and a trail curve flat at its peak (QBZ1 tiny, QBZ2 = QBZ4 = QBZ5 = 0): then at
    kappa = 0, gamma = 0, Fz = FNOMIN and the nominal pressure
    Mz = -t Fy with t = R0 QDZ1 cos(alpha').
    """
    zero = dict.fromkeys(('QBZ2', 'QBZ4', 'QBZ5', 'QDZ6', 'QDZ7', 'QDZ8', 'QDZ9', 'QHZ1',
                          'QHZ2', 'QHZ3', 'QHZ4', 'SSZ1', 'SSZ2'), '0')
    return edited_tir(tmp_path, {**zero, 'QBZ1': '1e-6', 'QDZ1': '0.12'}, name='trail.tir')


@pytest.mark.parametrize('alpha', [0.02, 0.6, 1.0, -1.2])
def test_mf61_trail_carries_cos_alpha_prime_at_large_slip_angles(tmp_path, alpha):
    model = make_model('mf61', tir_file=str(trail_only_tyre(tmp_path)))
    r0 = 0.3135
    fx, fy, mz = (float(v) for v in model.forces(0.0, alpha, 4000.0, speed=20.0))
    assert abs(fy) > 500.0
    # cos(alpha') = Vcx / |Vc| = cos(alpha) in steady state: 0.54 at 1 rad, 0.36 at 1.2 rad.
    assert mz == pytest.approx(-r0 * 0.12 * math.cos(alpha) * fy, rel=1e-6)


@pytest.mark.parametrize('alpha', [0.3, 1.0, -1.2])
def test_mf61_residual_torque_carries_cos_alpha(tmp_path, alpha):
    # No trail (QDZ1 = QDZ2 = 0), no Fx lever, a flat residual curve (QBZ9 = QBZ10 = 0):
    # at kappa = 0, gamma = 0, Fz = FNOMIN, nominal pressure Mz = Mzr = Dr
    # = Fz R0 QDZ6 LRES LMUY cos(alpha).
    changes = dict.fromkeys(('QDZ1', 'QDZ2', 'QBZ9', 'QBZ10', 'SSZ1', 'SSZ2'), '0')
    path = edited_tir(tmp_path, {**changes, 'QDZ6': '0.01'}, name='residual.tir')
    mz = float(make_model('mf61', tir_file=str(path)).forces(0.0, alpha, 4000.0, 20.0).mz)
    assert mz == pytest.approx(4000.0 * 0.3135 * 0.01 * math.cos(alpha), rel=1e-9)
