"""tire_force_fit: recovery of known parameters, the paper's case, reports and bad input."""

import csv
from dataclasses import replace
import math

import numpy as np
import pytest
from tire_force_node import paper
from tire_force_node.common.param_file import model_from_params_file, write_params_file
from tire_force_node.fitting import cli
from tire_force_node.fitting.data import FitDataError, make_fit_data, read_csv
from tire_force_node.fitting.problem import (_uncertainty, choose_free, fit, FitError,
                                             FitSettings, resolve_bounds)
from tire_force_node.fitting.report import band_errors, load_bands
from tire_force_node.models import make_model

CSV_HEADER = ('slip_ratio', 'slip_angle', 'normal_load', 'speed', 'fx', 'fy')


def synthetic(model, noise, size=3000, seed=1):
    """Return FitData of ``model``'s forces at random inputs, plus Gaussian noise (N)."""
    rng = np.random.default_rng(seed)
    kappa = rng.uniform(-0.6, 0.3, size)
    alpha = rng.uniform(-0.25, 0.25, size)
    load = rng.uniform(2000.0, 8000.0, size)
    speed = rng.uniform(5.0, 30.0, size)
    fx, fy, _ = model.forces(kappa, alpha, load, speed=speed)
    return make_fit_data('synthetic', {
        'slip_ratio': kappa, 'slip_angle': alpha, 'normal_load': load, 'speed': speed,
        'fx': fx + rng.normal(0.0, noise, size), 'fy': fy + rng.normal(0.0, noise, size)})


def fit_all(model, data, fixed=()):
    free, notes = choose_free(model, data, fixed=fixed)
    return fit(model, data, free, resolve_bounds(model, free, {}), notes=notes)


def write_csv(path, rows, header=CSV_HEADER):
    with open(path, 'w', newline='') as stream:
        writer = csv.writer(stream)
        writer.writerow(header)
        writer.writerows(rows)


# --- recovering known parameters -------------------------------------------------------

def test_dugoff_recovers_known_parameters_from_noisy_data():
    # Truth far from the defaults (80000, 26000, 0.83, 0.0115) the fit starts from.
    truth = {'longitudinal_stiffness': 110000.0, 'cornering_stiffness': 35000.0,
             'mu0': 0.95, 'friction_reduction': 0.008}
    result = fit_all(make_model('dugoff'), synthetic(make_model('dugoff', **truth), 30.0))
    assert result.free == tuple(truth)
    # Tolerance: within 4 reported standard errors and within 1 % of the truth.
    for name, value, sigma in zip(result.free, result.values, result.sigma):
        assert abs(value - truth[name]) <= 4.0 * sigma, name
        assert value == pytest.approx(truth[name], rel=0.01), name
    # The residual RMS estimates the noise (30 N), as it must when the model is right.
    assert result.rms == pytest.approx(30.0, rel=0.05)
    assert result.rms_start > 10.0 * result.rms


def test_modified_dugoff_recovers_known_parameters_with_mu0_known():
    # With every parameter free, (Ca, Cb, mu0) * k and the g factors / k give nearly the
    # same forces; mu0 (the road's friction) is held at its true value to break that.
    truth = {'longitudinal_stiffness': 110000.0, 'cornering_stiffness': 35000.0,
             'mu0': 0.95, 'friction_reduction': 0.008, 'gx_quadratic': 1.3,
             'gx_quadratic_mu': 0.6, 'gx_linear': 1.8, 'gx_linear_mu': 0.9,
             'gx_constant': 1.3, 'gy_linear': 1.4, 'gy_constant': 1.35}
    data = synthetic(make_model('modified_dugoff', **truth), 30.0)
    result = fit_all(make_model('modified_dugoff', mu0=0.95), data, fixed=['mu0'])
    assert len(result.free) == 10
    # Tolerance: every value within 4 standard errors; the well-determined ones within 1 %.
    for name, value, sigma in zip(result.free, result.values, result.sigma):
        assert abs(value - truth[name]) <= 4.0 * sigma, name
    for name in ('longitudinal_stiffness', 'cornering_stiffness', 'gx_constant',
                 'gy_linear', 'gy_constant'):
        assert result.fitted.parameters[name] == pytest.approx(truth[name], rel=0.01), name
    assert result.rms == pytest.approx(30.0, rel=0.05)
    # The constant and friction parts of g_x trade off: the report says so.
    pairs = {(a, b) for a, b, _ in result.strong_correlations()}
    assert ('gx_quadratic', 'gx_quadratic_mu') in pairs


def test_load_weighting_residuals_are_force_over_load():
    truth = make_model('dugoff', mu0=0.95)
    data = synthetic(truth, 30.0, size=600)
    model = make_model('dugoff')
    free = ['mu0', 'longitudinal_stiffness']
    result = fit(model, data, free, resolve_bounds(model, free, {}),
                 FitSettings(weighting='load'))
    fx, fy = data.predict(result.fitted)
    r = np.concatenate([(fx - data.fx) / data.normal_load, (fy - data.fy) / data.normal_load])
    assert result.rms == pytest.approx(math.sqrt(float(np.mean(r * r))), rel=1e-9)
    assert result.values[0] == pytest.approx(0.95, rel=0.01)


def test_robust_loss_resists_outliers():
    # 5 % of the Fx values are off by +3000 N: ordinary least squares is pulled away,
    # soft_l1 with f_scale = 100 N (about 3 noise sigmas) is not.
    truth = make_model('dugoff', mu0=0.95)
    data = synthetic(truth, 30.0, size=1000)
    fx = data.fx.copy()
    fx[::20] += 3000.0
    data = replace(data, fx=fx)
    model = make_model('dugoff')
    free = ['mu0', 'longitudinal_stiffness', 'cornering_stiffness']
    bounds = resolve_bounds(model, free, {})
    plain = fit(model, data, free, bounds)
    robust = fit(model, data, free, bounds, FitSettings(loss='soft_l1', f_scale=100.0))
    assert abs(robust.values[0] - 0.95) < 0.005
    assert abs(plain.values[0] - 0.95) > 4.0 * abs(robust.values[0] - 0.95)
    assert 'soft_l1 (robust), f_scale = 100 N' in robust.settings.describe()


def test_uncertainty_equals_closed_form_of_a_linear_fit():
    # Small slips, alpha = 0: Dugoff's adhesion branch, Fx = Ca * kappa / (1 + kappa),
    # linear in Ca. Least squares then has the closed form Ca = sum(x y) / sum(x x) and
    # sigma = s / sqrt(sum(x x)) with s^2 = sum(r^2) / (m - 1).
    rng = np.random.default_rng(7)
    kappa = np.linspace(0.001, 0.01, 50)
    x = kappa / (1.0 + kappa)
    y = 90000.0 * x + rng.normal(0.0, 5.0, kappa.size)
    data = make_fit_data('linear', {'slip_ratio': kappa, 'slip_angle': np.zeros(50),
                                    'normal_load': np.full(50, 4000.0),
                                    'speed': np.zeros(50), 'fx': y,
                                    'fy': np.full(50, np.nan)})
    model = make_model('dugoff')
    free = ['longitudinal_stiffness']
    result = fit(model, data, free, resolve_bounds(model, free, {}))
    ca = float(np.sum(x * y) / np.sum(x * x))
    s = math.sqrt(float(np.sum((y - ca * x) ** 2)) / (50 - 1))
    assert result.values[0] == pytest.approx(ca, rel=1e-6)
    assert result.sigma[0] == pytest.approx(s / math.sqrt(float(np.sum(x * x))), rel=1e-3)


def test_uncertainty_infinite_for_undetermined_and_nan_on_bound():
    # Two identical columns: only their sum is determined.
    jac = np.array([[1.0, 1.0, 0.0], [2.0, 2.0, 1.0], [0.5, 0.5, 3.0], [1.0, 1.0, 1.0]])
    sigma, _ = _uncertainty(jac, 4.0, ('', '', ''))
    assert math.isinf(sigma[0]) and math.isinf(sigma[1]) and math.isfinite(sigma[2])
    sigma, corr = _uncertainty(jac, 4.0, ('lower', '', ''))
    assert math.isnan(sigma[0]) and math.isfinite(sigma[1]) and math.isnan(corr[0, 1])


def test_reference_from_params_file_is_recovered_exactly(tmp_path):
    truth = {'longitudinal_stiffness': 95000.0, 'cornering_stiffness': 31000.0,
             'mu0': 0.9, 'friction_reduction': 0.01}
    reference = tmp_path / 'truth.yaml'
    write_params_file(reference, 'dugoff', truth)
    out = tmp_path / 'fitted.yaml'
    assert cli.main(['--model', 'dugoff', '--reference', str(reference), '--sweep', 'pure',
                     '--points', '101', '--speed', '20', '-o', str(out)]) == 0
    name, fitted = model_from_params_file(out)
    assert name == 'dugoff'
    for key, value in truth.items():   # noise-free data of the model itself
        assert fitted.parameters[key] == pytest.approx(value, rel=1e-5), key


def test_csv_round_trip_magic_formula_fixed_set(tmp_path, capsys):
    # A fixed-set Magic Formula makes noisy pure-slip data; fit its Fx and Fy factors.
    truth = make_model('magic_formula', coefficients='fixed', bx=15.0, cx=1.6,
                       dx=4500.0, ex=0.2, by=10.0, cy=1.35, dy=4000.0, ey=-0.5)
    rng = np.random.default_rng(3)
    kappa = np.concatenate([np.linspace(-1.0, 1.0, 200), np.zeros(200)])
    alpha = np.concatenate([np.zeros(200), np.linspace(-0.3, 0.3, 200)])
    fx, fy, _ = truth.forces(kappa, alpha, 4000.0)
    rows = [(k, a, 4000.0, 15.0, x + rng.normal(0, 10.0), y + rng.normal(0, 10.0))
            for k, a, x, y in zip(kappa, alpha, fx, fy)]
    data = tmp_path / 'mf.csv'
    write_csv(data, rows)
    out = tmp_path / 'mf.yaml'
    free = 'bx,cx,dx,ex,by,cy,dy,ey'
    assert cli.main(['--model', 'magic_formula', '--csv', str(data), '--set',
                     'coefficients=fixed', '--free', free, '-o', str(out)]) == 0
    _, fitted = model_from_params_file(out)
    assert fitted.parameters['coefficients'] == 'fixed'
    # Tolerance: B, C, D within 2 %; the curvature factors E (the least determined,
    # sigma ~ 0.01 to 0.03 here) within 0.05.
    for name in free.split(','):
        tolerance = {'abs': 0.05} if name.startswith('e') else {'rel': 0.02}
        assert fitted.parameters[name] == pytest.approx(truth.parameters[name], **tolerance)
    report = capsys.readouterr().out
    assert 'Fit of magic_formula to the ' + str(data) in report
    assert '| 4000 N |' in report   # a single load: one band


def test_magic_formula_default_free_skips_parameters_without_effect():
    # With the 1987 table the fixed set does nothing; nothing moves Mz-only factors here.
    model = make_model('magic_formula')
    data = synthetic(model, 1.0, size=200)
    free, notes = choose_free(model, data)
    assert free == ('friction_scale',)
    assert 'no effect on the measured forces: bx, cx' in notes[0]
    fixed_set = make_model('magic_formula', coefficients='fixed')
    free, notes = choose_free(fixed_set, data)
    assert 'bz' not in free and 'bx' in free and 'friction_scale' in free
    with pytest.raises(FitError, match=r'bx .* no effect'):
        choose_free(model, data, free=['bx'])


# --- the paper's case ------------------------------------------------------------------

PAPER_ARGS = ['--model', 'modified_dugoff', '--reference', 'magic_formula', '--sweep',
              'paper', '--loads', '4000,6000,8000', '--fix',
              'mu0,friction_reduction,gx_quadratic_mu,gx_linear_mu', '--baseline', 'dugoff']


def worst_rmse(model):
    """Return the worst-load RMSE of |Fx| (braking) and |Fy| (cornering), paper grid, N."""
    reference = make_model(paper.REFERENCE)
    worst = {}
    for sweep in paper.sweeps().values():
        errors = [paper.plotted_force(model, sweep, load) -
                  paper.plotted_force(reference, sweep, load) for load in paper.LOADS]
        worst[sweep.force] = max(math.sqrt(float(np.mean(e * e))) for e in errors)
    return worst


def test_paper_case_fitted_halves_the_papers_worst_load_rmse(tmp_path, capsys):
    out = tmp_path / 'paper_fit.yaml'
    assert cli.main(PAPER_ARGS + ['-o', str(out), '--report', str(tmp_path / 'r.md'),
                                  '--plot', str(tmp_path / 'p.png')]) == 0
    # The paper's own modified Dugoff, by tire_force_node.paper (worst load is 8000 N).
    rows = [r for r in paper.compare() if r.model == 'modified_dugoff']
    paper_worst = {'fx': max(r.rmse for r in rows if r.sweep == 'braking'),
                   'fy': max(r.rmse for r in rows if r.sweep == 'cornering')}
    assert worst_rmse(make_model('modified_dugoff')) == pytest.approx(paper_worst)
    # The fitted model as the node would load it, from the YAML.
    name, fitted = model_from_params_file(out)
    assert name == 'modified_dugoff'
    fitted_worst = worst_rmse(fitted)
    assert fitted_worst['fx'] <= 0.5 * paper_worst['fx']
    assert fitted_worst['fy'] <= 0.5 * paper_worst['fy']
    # The report's worst-band row shows the same numbers, rounded to N.
    report = (tmp_path / 'r.md').read_text()
    assert report.strip() in capsys.readouterr().out
    worst_row = [line for line in report.splitlines()
                 if line.startswith('| **worst band**')][0]
    cells = [c.strip() for c in worst_row.strip('|').split('|')][1:]
    assert cells[1:3] == [f'{paper_worst["fx"]:.0f}', f'{fitted_worst["fx"]:.0f}']
    assert cells[4:6] == [f'{paper_worst["fy"]:.0f}', f'{fitted_worst["fy"]:.0f}']
    assert (tmp_path / 'p.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_paper_sweep_bands_equal_the_papers_table():
    from tire_force_node.fitting.data import reference_sweep
    data = reference_sweep(make_model('magic_formula'), 'magic_formula', 'paper')
    bands = load_bands(data.normal_load)
    assert [b.label for b in bands] == ['4000 N', '6000 N', '8000 N']
    errors = band_errors(make_model('dugoff'), data, bands)
    rows = {(r.sweep, r.load): r for r in paper.compare(models=['dugoff'])}
    for band, e in zip(bands, errors):
        assert e.rmse_fx == pytest.approx(rows[('braking', band.lower)].rmse, rel=1e-12)
        assert e.max_fy == pytest.approx(rows[('cornering', band.lower)].max_error)
        assert (e.count_fx, e.count_fy) == (401, 401)


# --- load bands ------------------------------------------------------------------------

def test_load_bands_quartiles_and_edges():
    loads = 1000.0 + 250.0 * np.arange(24)   # 1000 ... 6750 N, 24 distinct: quartiles
    bands = load_bands(loads)
    assert [int(b.mask(loads).sum()) for b in bands] == [6, 6, 6, 6]
    bands = load_bands(loads, [3000.0, 6000.0])
    assert [b.label for b in bands] == ['1000-3000 N', '3000-6000 N', '6000-6750 N']
    # 1000..2750 (8 loads), 3000..5750 (12), 6000..6750 (4, the last band is closed).
    assert [int(b.mask(loads).sum()) for b in bands] == [8, 12, 4]
    with pytest.raises(ValueError, match='must increase'):
        load_bands(loads, [5000.0, 4000.0])


# --- bad input: clear error, no YAML ----------------------------------------------------

def run_failing(capsys, tmp_path, args, message):
    out = tmp_path / 'out.yaml'
    assert cli.main(args + ['-o', str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith('tire_force_fit: error: ')
    assert message in err, err
    assert not out.exists()
    return err


def test_too_few_samples(tmp_path, capsys):
    data = tmp_path / 'few.csv'
    write_csv(data, [(-0.1, 0.0, 4000, 15, -3000, ''), (-0.2, 0.0, 4000, 15, -3500, ''),
                     (-0.3, 0.0, 4000, 15, -3600, '')])
    run_failing(capsys, tmp_path, ['--model', 'dugoff', '--csv', str(data), '--free',
                                   'longitudinal_stiffness,mu0,friction_reduction'],
                'too few samples: 3 measured force value(s) (Fx and Fy) for 3 free')


def test_all_nan_data(tmp_path, capsys):
    data = tmp_path / 'nan.csv'
    write_csv(data, [(-0.1, 0.01, 4000, 15, 'nan', ''), (-0.2, 0.02, 4000, 15, '', 'NaN')])
    err = run_failing(capsys, tmp_path, ['--model', 'dugoff', '--csv', str(data)],
                      'every measured force (Fx and Fy) is NaN')
    assert str(data) in err


def test_non_convergence(tmp_path, capsys):
    run_failing(capsys, tmp_path, PAPER_ARGS[:8] + ['--max-evaluations', '2'],
                'the fit did not converge after 2 evaluations')


def test_bounds_excluding_the_start_value(tmp_path, capsys):
    run_failing(capsys, tmp_path, PAPER_ARGS[:8] + ['--bounds', 'mu0=0.9:1.2'],
                'bounds [0.9, 1.2] of mu0 exclude its start value 0.83')


@pytest.mark.parametrize('extra, message', [
    (['--bounds', 'mu0=0.5:4'], 'bounds [0.5, 4] of mu0 leave its allowed range (0, 3]'),
    (['--bounds', 'mu0=1:0.5'], 'bounds of mu0 must be lower < upper'),
    (['--bounds', 'mu0'], "bounds 'mu0': expected NAME=LOWER:UPPER"),
    (['--fix', 'mu0', '--bounds', 'mu0=0.5:1'], 'not free: mu0'),
    (['--free', 'mu'], "unknown parameter 'mu' of model 'modified_dugoff'"),
    (['--set', 'mu0=high'], 'mu0 needs a number'),
    (['--set', 'mu0=9'], 'mu0 must be in (0, 3]'),
    (['--loss', 'linear', '--f-scale', '-1'], 'f_scale must be finite and > 0'),
])
def test_bad_fit_settings(tmp_path, capsys, extra, message):
    run_failing(capsys, tmp_path, PAPER_ARGS[:8] + ['--points', '21'] + extra, message)


def test_failed_fit_keeps_the_previous_yaml(tmp_path, capsys):
    out = tmp_path / 'out.yaml'
    write_params_file(out, 'dugoff', {'mu0': 0.7})
    before = out.read_text()
    assert cli.main(PAPER_ARGS[:8] + ['--max-evaluations', '1', '-o', str(out)]) == 1
    assert out.read_text() == before
    assert [p.name for p in tmp_path.iterdir()] == ['out.yaml']


@pytest.mark.parametrize('rows, header, message', [
    ([(-0.1, 0.0, 4000, 15, 'abc', 0)], CSV_HEADER, ':2: column fx: not a number'),
    ([(-0.1, 0.0, 4000, 15)], CSV_HEADER, ':2: 4 cells, the header has 6'),
    ([(-0.1, 0.0, 4000, 15, 1)], CSV_HEADER[:5], 'header has no column fy'),
    ([], CSV_HEADER, 'no data rows'),
    ([(-0.1, 0.0, 0.0, 15, 1, 1)], CSV_HEADER, 'no sample with finite inputs and Fz > 0'),
])
def test_bad_csv_names_file_and_line(tmp_path, rows, header, message):
    data = tmp_path / 'bad.csv'
    write_csv(data, rows, header)
    with pytest.raises(FitDataError, match='bad.csv') as info:
        read_csv(data)
    assert message in str(info.value)


def test_csv_aliases_comments_and_dropped_samples(tmp_path):
    data = tmp_path / 'a.csv'
    data.write_text('# measured on the drum\nKappa,Alpha,Fz,U,Fx,Fy,Gamma\n'
                    '-0.1,0.01,4000,15,-3000,-300,0.0\n'
                    '-0.1,0.01,-5,15,0,0,0.0\n'        # airborne: dropped
                    'nan,0.01,4000,15,-3000,-300,0\n'  # unknown input: dropped
                    '-0.2,0.02,4000,15,,-400,0.01\n')
    fit_data = read_csv(data)
    assert len(fit_data) == 2 and fit_data.measured_count() == 3
    assert fit_data.camber.tolist() == [0.0, 0.01]
    assert any('Fz <= 0' in note for note in fit_data.notes)
    assert any('non-finite input' in note for note in fit_data.notes)


def test_reference_set_changes_the_reference(tmp_path):
    out = tmp_path / 'fitted.yaml'
    assert cli.main(['--model', 'dugoff', '--reference', 'dugoff', '--reference-set',
                     'mu0=0.9', '--sweep', 'combined', '--points', '41', '--free', 'mu0',
                     '-o', str(out)]) == 0
    assert model_from_params_file(out)[1].parameters['mu0'] == pytest.approx(0.9, rel=1e-6)
    assert cli.main(['--model', 'dugoff', '--reference', 'dugoff', '--reference-set',
                     'mu=0.9', '-o', str(out)]) == 1
