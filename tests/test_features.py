"""ARIMA engine against statsmodels on synthetic ARMA(3,2) series and passage records."""

import warnings

import numpy as np
import pytest

from vbishm.features.arima import ArimaSpec, FeatureError, fit

PHI = np.array([0.5, -0.3, 0.2])
THETA = np.array([0.4, 0.25])


def arma_series(n, seed, mean=0.002, scale=0.01):
    from statsmodels.tsa.arima_process import arma_generate_sample

    rng = np.random.default_rng(seed)
    y = arma_generate_sample(np.r_[1, -PHI], np.r_[1, THETA], n, distrvs=rng.standard_normal, burnin=500)
    return mean + scale * y


@pytest.fixture(scope="module")
def statsmodels_arima():
    from statsmodels.tsa.arima.model import ARIMA

    return ARIMA


def test_recovers_known_coefficients_within_standard_errors(statsmodels_arima):
    y = arma_series(4000, 3)
    res = fit(y)
    assert res.converged
    model = statsmodels_arima(y, order=(3, 0, 2), trend="c")
    params = np.r_[res.const, res.coefficients, res.sigma2]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cov = model.fit().cov_params()  # standard errors at statsmodels' optimum
    se = np.sqrt(np.diag(np.asarray(cov)))[1:6]
    assert np.all(np.abs(res.coefficients - np.r_[PHI, THETA]) < 3 * se)
    assert res.sigma2 == pytest.approx(1e-4, rel=0.1)
    assert res.const == pytest.approx(0.002, abs=3 * np.sqrt(np.asarray(cov)[0, 0]))
    assert params.size == 7


@pytest.mark.parametrize("seed", [1, 2])
def test_loglik_is_statsmodels_loglike_at_our_parameters(statsmodels_arima, seed):
    y = arma_series(1000, seed)
    res = fit(y)
    model = statsmodels_arima(y, order=(3, 0, 2), trend="c")
    ll = model.loglike(np.r_[res.const, res.coefficients, res.sigma2])
    assert res.loglik == pytest.approx(ll, rel=1e-6)
    n = y.size
    assert res.aic == pytest.approx(-2 * ll + 2 * 7, rel=1e-6)
    assert res.bic == pytest.approx(-2 * ll + np.log(n) * 7, rel=1e-6)


def test_at_least_as_good_as_statsmodels_and_agrees_at_the_optimum(statsmodels_arima):
    y = arma_series(1000, 5)
    ours = fit(y)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = statsmodels_arima(y, order=(3, 0, 2), trend="c").fit(method_kwargs={"maxiter": 2000})
    assert ours.loglik >= ref.llf - 0.01
    if abs(ours.loglik - ref.llf) < 1e-4:  # both at the same optimum
        np.testing.assert_allclose(ours.coefficients, ref.params[1:6], atol=1e-3)


def test_on_passage_records_not_worse_than_statsmodels(statsmodels_arima):
    from vbishm.simulation.passage import PassageSetup, Simulation, simulate

    p = simulate(PassageSetup(simulation=Simulation(noise_ratio=0.05), sensors=(12.5, 25.0)), index=1)
    for rec in p.acceleration:
        ours = fit(rec)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ref = statsmodels_arima(rec, order=(3, 0, 2), trend="c").fit()
        assert ours.loglik >= ref.llf - 0.01


def test_statsmodels_engine_gives_the_same_quantities():
    y = arma_series(800, 9)
    res = fit(y, ArimaSpec(engine="statsmodels"))
    assert res.coefficients.shape == (5,)
    assert np.isfinite(res.loglik)


@pytest.mark.parametrize("order", [(11, 0, 2), (0, 0, 0), (3, 3, 2), (-1, 0, 2)])
def test_bad_orders_name_the_key(order):
    from vbishm.errors import ParameterError

    with pytest.raises(ParameterError, match="features.arima.order"):
        ArimaSpec(order=order)


def test_bad_records_raise_clear_errors():
    spec = ArimaSpec()
    with pytest.raises(FeatureError, match="sensor 3.*NaN"):
        fit(np.r_[np.ones(100), np.nan], spec, label="sensor 3")
    with pytest.raises(FeatureError, match="too few"):
        fit(np.arange(20.0), spec)
    with pytest.raises(FeatureError, match="constant"):
        fit(np.full(500, 0.1), spec)
    with pytest.raises(FeatureError, match="inf"):
        fit(np.r_[np.zeros(300), np.inf], spec)


def test_unfittable_record_is_reported_not_raised():
    # a pure sinusoid has a singular ARMA likelihood surface; the fit must come back
    t = np.arange(600)
    res = fit(np.sin(0.3 * t) + 1e-9 * np.cos(1.7 * t))
    assert isinstance(res.converged, bool)
    assert res.coefficients.shape == (5,)
    assert res.message


def test_adf_pvalue_matches_statsmodels():
    from statsmodels.tsa.stattools import adfuller

    from vbishm.features.stationarity import adf_pvalue

    rng = np.random.default_rng(0)
    for i in range(4):
        y = np.cumsum(rng.standard_normal(400)) * 0.1 + (rng.standard_normal(400) if i % 2 else 0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            expected = adfuller(y, regression="c", autolag="AIC")[1]
        assert adf_pvalue(y) == pytest.approx(expected, rel=1e-8, abs=1e-14)
