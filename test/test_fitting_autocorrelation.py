"""The effective noise of time-correlated residuals, and the prior it weighs (issue 22)."""

import math

import numpy as np
import pytest
from tire_force_node.fitting.autocorrelation import effective_noise, lag_one, series_of
from tire_force_node.fitting.data import reference_sweep
from tire_force_node.fitting.prior import fit_regularised
from tire_force_node.fitting.problem import resolve_bounds
from tire_force_node.models import make_model


def _ar1(rho: float, size: int, seed: int) -> np.ndarray:
    """Return an AR(1) series of unit variance and lag-1 autocorrelation ``rho``."""
    rng = np.random.default_rng(seed)
    shocks = rng.normal(0.0, math.sqrt(1.0 - rho * rho), size)
    out = np.empty(size)
    out[0] = rng.normal()
    for i in range(1, size):
        out[i] = rho * out[i - 1] + shocks[i]
    return out


def _data(model, fy_noise: np.ndarray):
    """Return a linear-range Fy sweep of ``model`` (no Fx) plus ``fy_noise``, N."""
    data = reference_sweep(model, 'mf61', 'pure', [4000.0], 20001)
    small = (np.abs(data.slip_angle) < np.radians(1.0)) & (data.slip_angle != 0.0)
    noise = np.full(data.fy.shape, np.nan)
    noise[small] = fy_noise[:int(small.sum())]
    return type(data)(**{**data.__dict__, 'curves': (), 'fx': np.full(data.fx.shape, np.nan),
                         'fy': data.fy + noise})


def test_lag_one_of_known_series():
    assert lag_one(np.array([1.0, -1.0] * 50)) == pytest.approx(-1.0, abs=0.03)
    assert lag_one(_ar1(0.9, 20000, 0)) == pytest.approx(0.9, abs=0.01)
    assert lag_one(np.ones(10)) == 0.0 and lag_one(np.array([1.0, 2.0])) == 0.0


@pytest.mark.parametrize('rho', [0.0, 0.5, 0.9])
def test_effective_noise_is_the_rms_times_the_ar1_variance_factor(rho):
    # One series of N residuals with lag-1 autocorrelation rho is worth N (1-rho)/(1+rho)
    # independent ones: s_eff^2 = s^2 (1+rho)/(1-rho); a negative rho claims no gain.
    true = make_model('mf61', LKY=0.8)
    noise = 20.0 * _ar1(rho, 4000, 1)
    data = _data(true, noise)
    assert len(series_of(data)) == 1   # no Fx measured: the Fy values alone
    values = data.fy[np.isfinite(data.fy)] - data.predict(true)[1][np.isfinite(data.fy)]
    rms, measured = math.sqrt(np.mean(values ** 2)), lag_one(values)
    assert measured == pytest.approx(rho, abs=0.08)
    expected = rms * math.sqrt((1.0 + max(measured, 0.0)) / (1.0 - max(measured, 0.0)))
    assert effective_noise(true, data) == pytest.approx(expected, rel=1e-9)
    alternating = _data(true, 20.0 * np.array([1.0, -1.0] * 2000))
    assert effective_noise(true, alternating) == pytest.approx(20.0, rel=1e-6)


def test_correlated_residuals_weigh_less_against_the_prior():
    # The same noise level, independent or AR(1) with rho 0.95 (tau 39): the correlated
    # data determine the cornering stiffness sqrt(39) times less well, and the prior
    # holds the friction, which the data hardly see, closer to its start.
    true, start = make_model('mf61', LKY=0.8, LMUY=0.9), make_model('mf61')
    free = ('LKY', 'LMUY')
    fits, levels = {}, {}
    for rho in (0.0, 0.95):
        data = _data(true, 20.0 * _ar1(rho, 4000, 2))
        fits[rho] = fit_regularised(start, data, free, resolve_bounds(start, free, {}))
        fitted = fits[rho].fitted
        levels[rho] = (effective_noise(fitted, data), math.sqrt(np.nanmean(
            (data.predict(fitted)[1] - data.fy) ** 2)))
    independent, correlated = fits[0.0], fits[0.95]
    assert correlated.fitted.parameters['LKY'] == pytest.approx(0.8, rel=0.05)
    assert levels[0.95][0] > 4.0 * levels[0.95][1]   # tau ~39: s_eff ~6 s
    assert levels[0.0][0] == pytest.approx(levels[0.0][1], rel=0.1)
    # LKY's 1 sigma scales with the effective noise, not the RMS (the prior adds little).
    ratio = correlated.sigma[0] / independent.sigma[0]
    assert ratio == pytest.approx(levels[0.95][0] / levels[0.0][0], rel=0.15), ratio
    assert (abs(correlated.fitted.parameters['LMUY'] - 1.0)
            < abs(independent.fitted.parameters['LMUY'] - 1.0))
