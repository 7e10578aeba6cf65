"""
tire_force_fit --bag --reference observed: a log fitted to the forces of its own motion.

The simulated car's estimated log is fitted to the forces observed from its motion; the
bad inputs the issue names and weakly determined parameters are checked.
"""

from pathlib import Path

import numpy as np
from observed_test_utils import car_file, estimated_drive
import pytest
from tire_force_node.car_logs import estimate
from tire_force_node.common.param_file import model_from_params_file
from tire_force_node.fitting import cli
from tire_force_node.fitting.bag_source import read_bags
from tire_force_node.fitting.data import reference_sweep
from tire_force_node.fitting.losses import data_only_loss
from tire_force_node.fitting.prior import fit_regularised
from tire_force_node.fitting.problem import FitError, resolve_bounds
from tire_force_node.models import make_model
from tire_force_node.simulation import make_bag, vehicle_sim

ROOT = Path(__file__).resolve().parents[1]
PARAMS = ROOT / 'config' / 'vehicle_pair.yaml'
SCALING = ('LMUX', 'LMUY', 'LKX', 'LKY')


@pytest.fixture(scope='module')
def estimated(tmp_path_factory):
    """Return the demo's drive (25 s, sensor noise) estimated with the shipped car file."""
    return estimated_drive(tmp_path_factory.mktemp('observed_fit'))[1]


def _fit(bag, out, *extra):
    return cli.main(['--model', 'mf61', '--bag', str(bag), '--reference', 'observed',
                     '--params-file', str(PARAMS), '-o', str(out), *extra])


def test_observed_fit_recovers_the_true_tyres_scaling(estimated, tmp_path, capsys):
    out, report, plot = tmp_path / 'fit.yaml', tmp_path / 'fit.md', tmp_path / 'fit.png'
    assert _fit(estimated, out, '--free', ','.join(SCALING), '--until', '15',
                '--report', str(report), '--plot', str(plot)) == 0
    name, model = model_from_params_file(out)
    assert name == 'mf61'
    for factor, true in vehicle_sim.TRUE_TYRE_SCALING.items():
        assert model.parameters[factor] == pytest.approx(true, rel=0.08), factor
    text = report.read_text()
    assert 'front axle Fy' in text and 'rear axle Fy' in text and 'wheel Fx' in text
    assert plot.stat().st_size > 10000
    # The fitted tyre's axle forces are closer to the observed ones than the start's.
    rows = [line for line in text.splitlines() if line.startswith('| front axle Fy')]
    start_rmse, fitted_rmse = map(float, rows[0].split('|')[3:5])
    assert fitted_rmse < 0.5 * start_rmse


def test_a_parameter_the_drive_does_not_determine_is_kept_and_named(estimated, tmp_path,
                                                                    capsys):
    # A lateral shift LVY is seen only against the noise of the observed axle forces.
    out = tmp_path / 'fit.yaml'
    assert _fit(estimated, out, '--free', 'LKY,LVY', '--until', '15',
                '--max-relative-sigma', '0.01') == 0
    report = capsys.readouterr().out
    _, model = model_from_params_file(out)
    assert 'Weakly determined' in report
    weak = report.split('Weakly determined')[1]
    assert 'LVY' in weak and 'LKY' not in weak
    assert 'LVY' in out.read_text().split('weakly determined')[1]
    assert model.parameters['LKY'] == pytest.approx(vehicle_sim.TRUE_TYRE_SCALING['LKY'],
                                                    rel=0.08)


@pytest.mark.parametrize('changes, message', [
    ({'vehicle.yaw_inertia': 0.0}, 'vehicle.yaw_inertia is 0'),
    ({'front_left.inertia': 0.0, 'front_left.effort_is_torque': True},
     'front_left.effort_is_torque: the effort is a torque but front_left.inertia is 0'),
])
def test_bad_car_files_give_one_line_and_no_fit(estimated, tmp_path, capsys, changes, message):
    out = tmp_path / 'fit.yaml'
    car = car_file(tmp_path, **changes)
    assert cli.main(['--model', 'mf61', '--bag', str(estimated), '--reference', 'observed',
                     '--params-file', str(car), '-o', str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith('tire_force_fit: error: ') and message in err[0]
    assert not out.exists()


def test_a_bag_estimated_without_yaw_inertia_names_the_missing_topics(tmp_path, capsys):
    made = tmp_path / 'vehicle'
    assert make_bag.main([str(made), '--scenario', 'vehicle', '--duration', '4']) == 0
    car = car_file(tmp_path, **{'vehicle.yaw_inertia': 0.0})
    assert estimate.main([str(made), str(tmp_path / 'est'), '--params-file', str(car)]) == 0
    out = tmp_path / 'fit.yaml'
    assert _fit(tmp_path / 'est', out) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and '/front_axle/observed_force' in err[0] and 'yaw_inertia' in err[0]
    assert not out.exists()


def test_a_straight_part_is_refused_for_want_of_lateral_excitation(estimated, tmp_path, capsys):
    out = tmp_path / 'fit.yaml'
    # The drive's first 4 s accelerate from rest: slower than the default --min-speed.
    assert _fit(estimated, out, '--free', 'LKY', '--until', '4', '--min-speed', '1') == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'no lateral excitation' in err[0]
    assert not out.exists()
    assert _fit(estimated, out, '--free', 'LKY', '--until', '4') == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'no instant with every wheel at 8 m/s or faster' in err[0]
    assert not out.exists()


@pytest.mark.parametrize('argv, message', [
    (['--bag', 'x', '--reference', 'observed'], 'needs --params-file'),
    (['--reference', 'observed'], 'give --bag'),
    (['--bag', 'x', '--reference', 'dugoff'], 'with --bag, --reference is measured or observed'),
    ([], 'name the data'),
    (['--bag', 'x', '--reference', 'observed', '--params-file', 'c.yaml', '--weighting',
      'load'], 'an axle force has no one wheel load'),
])
def test_source_combinations_are_checked(tmp_path, capsys, argv, message):
    assert cli.main(['--model', 'mf61', '-o', str(tmp_path / 'f.yaml'), *argv]) == 1
    assert message in capsys.readouterr().err


def test_the_prior_holds_an_undetermined_parameter_near_its_start():
    # Slip angles below 1 deg: the cornering stiffness (LKY) shows, friction (LMUY) hardly.
    true = make_model('mf61', LKY=0.8, LMUY=0.9)
    data = reference_sweep(true, 'mf61', 'pure', [4000.0], 2001)
    small = (np.abs(data.slip_angle) < np.radians(1.0)) & (data.slip_angle != 0.0)
    rng = np.random.default_rng(0)
    data = type(data)(**{**data.__dict__, 'curves': (), 'fx': np.full(data.fx.shape, np.nan),
                         'fy': np.where(small, data.fy + rng.normal(0, 20, data.fy.size),
                                        np.nan)})
    start = make_model('mf61')
    free = ('LKY', 'LMUY')
    result = fit_regularised(start, data, free, resolve_bounds(start, free, {}), limit=0.05)
    assert [name for name, _ in result.weak] == ['LMUY']
    assert 'the data add less than the prior' in result.weak[0][1]
    assert result.free == free and result.prior == 0.05
    assert abs(result.fitted.parameters['LMUY'] - 1.0) < 2 * 0.05   # two prior sigmas
    assert result.fitted.parameters['LKY'] == pytest.approx(0.8, rel=0.03)
    with pytest.raises(FitError, match='no free parameter is determined'):
        fit_regularised(start, data, ('LMUY',), resolve_bounds(start, ('LMUY',), {}),
                        limit=1e-6)


def test_a_combination_the_data_determine_is_fitted_though_its_parts_are_not():
    # With a constant friction (friction_reduction 0) the modified Dugoff's forces are the
    # same for Ca*s, Cb*s, mu0*s, g_x/s and g_y/s (its mu parts rescaled): each parameter
    # alone is undetermined, the curves they make are not. Holding the worst ones at their
    # start (gx_quadratic_mu, gx_linear_mu, gy_linear) dropped determined directions, the
    # slopes of g_x and g_y, and sent the fit along the scale to mu0 0.12 and a bound (Fy
    # 350 N off on noise of 30 N); the prior keeps them and fixes only the scale.
    true = make_model('modified_dugoff', friction_reduction=0.0, cornering_stiffness=40000.0,
                      gy_linear=-3.0, gy_constant=0.9, gx_linear=2.5, gx_constant=1.2)
    noise_free = reference_sweep(true, 'modified_dugoff', 'pure', [3000.0, 5000.0], 201)
    rng = np.random.default_rng(1)
    data = type(noise_free)(**{**noise_free.__dict__, 'curves': (), **{
        axis: getattr(noise_free, axis) + rng.normal(0.0, 30.0, len(noise_free))
        for axis in ('fx', 'fy')}})
    start = make_model('modified_dugoff', friction_reduction=0.0)
    free = tuple(name for name in start.parameters if name != 'friction_reduction')
    result = fit_regularised(start, data, free, resolve_bounds(start, free, {}))
    assert result.free == free and not any(result.at_bound)
    assert result.rms == pytest.approx(30.0, rel=0.05)
    for fitted, true_force in zip(noise_free.predict(result.fitted),
                                  (noise_free.fx, noise_free.fy)):
        assert np.sqrt(np.mean((fitted - true_force) ** 2)) < 10.0   # a third of the noise
    # The mu parts of g_x are told only through mu, which the scale moves: the prior's.
    assert {name for name, _ in result.weak} == {'gx_quadratic_mu', 'gx_linear_mu'}


def test_observed_fits_score_on_unseen_data_about_as_well_as_true_force_fits(
        estimated, tmp_path):
    # The figure: fitted on the first 15 s to the observed forces, scored against
    # the simulator's true forces on 15-25 s, at most 1.3x a fit to the true forces.
    unseen = read_bags([str(estimated)], window=(15.0, None))
    for model in ('modified_dugoff', 'dugoff'):
        errors = []
        for name, extra in (('observed', ['--reference', 'observed', '--params-file',
                                          str(PARAMS)]), ('true', [])):
            out = tmp_path / f'{model}_{name}.yaml'
            assert cli.main(['--model', model, '--bag', str(estimated), '--until', '15',
                             '-o', str(out), *extra]) == 0
            fitted = model_from_params_file(out)[1]
            errors.append(np.sqrt(np.mean((unseen.predict(fitted)[1] - unseen.fy) ** 2)))
        assert errors[0] <= 1.3 * errors[1], (model, errors)


@pytest.mark.parametrize('loss', ['soft_l1', 'huber', 'cauchy', 'arctan'])
def test_the_priors_rows_stay_quadratic_under_a_robust_loss(loss):
    # scipy's own loss on the data rows, the linear one on the rows after them.
    z = np.array([0.0, 0.3, 1.0, 2.5, 40.0, 0.7, 9.0])
    rho = data_only_loss(loss, 5)(z)
    losses = pytest.importorskip('scipy.optimize._lsq.least_squares').IMPLEMENTED_LOSSES
    expected = np.empty((3, 5))
    losses[loss](z[:5], expected, False)
    assert rho[:, :5] == pytest.approx(expected)
    assert rho[:, 5:] == pytest.approx(np.array([z[5:], [1.0, 1.0], [0.0, 0.0]]))
    assert data_only_loss('linear', 5) == 'linear'
