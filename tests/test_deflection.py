"""The deflection family: Maxwell-Betti against the FE model, the template fit, its threshold."""

import numpy as np
import pytest

from vbishm.bridge import Bridge, DamageZone, modal_analysis, static_deflection
from vbishm.detection import deflection as dfl
from vbishm.features.deflection import DeflectionSpec, double_integral, lowpass, quasi_static

BRIDGE = Bridge(n_elements=100, n_modes=4)
SENSORS = np.array([5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0])
SPAN = BRIDGE.span
H20 = dfl.Vehicle(offsets=(0.0, -4.267), loads=(35.6e3, 142.3e3))


def unit_load_integral(x_d, length, s, x_i, a):
    """The unit-load theorem integrated over the zone: dw = s/(1-s) / EI * int m(x; x_i) m(x; a) dx."""
    x = np.linspace(x_d - length / 2, x_d + length / 2, 20001)
    f = dfl.moment_influence(x, np.asarray(x_i)[:, None], SPAN) * dfl.moment_influence(x, a, SPAN)
    return -s / (1 - s) / BRIDGE.flexural_rigidity * np.trapezoid(f, x, axis=-1)


@pytest.mark.parametrize("x_d", [7.5, 12.5, 25.0, 37.5])
@pytest.mark.parametrize("a", [10.0, 25.0, 33.0])
def test_fe_flexibility_change_is_maxwell_betti(x_d, a):
    """The FE model's static deflection change under damage against the unit-load theorem (exact)
    and against the short-zone closed form the template uses."""
    s, length = 0.4, 1.0
    healthy = static_deflection(BRIDGE, [a], [1.0], SENSORS)
    damaged = static_deflection(BRIDGE, [a], [1.0], SENSORS, [DamageZone(x_d, length, s)])
    change = damaged - healthy
    exact = unit_load_integral(x_d, length, s, SENSORS, a)
    np.testing.assert_allclose(change, exact, rtol=1e-6, atol=1e-9 * np.abs(exact).max())
    closed = -s / (1 - s) * length / BRIDGE.flexural_rigidity
    closed = closed * dfl.moment_influence(x_d, SENSORS, SPAN) * dfl.moment_influence(x_d, np.array(a), SPAN)
    # midpoint rule over the zone: exact away from the load and the sensor, 2 % at the apex
    assert np.max(np.abs(change - closed)) < 0.025 * np.abs(closed).max()


def test_modal_flexibility_change_with_the_studys_four_modes():
    """What the simulator sees: the quasi-static response of 4 modes, sum phi phi / omega^2."""
    s = 0.4
    for x_d in (12.5, 25.0, 37.5):
        flex = []
        for damage in ([], [DamageZone(x_d, 1.0, s)]):
            m = modal_analysis(BRIDGE, damage)
            phi_s, phi_a = m.shape(SENSORS), m.shape(np.array([x_d]))
            flex.append(-(phi_s / m.angular_frequencies**2) @ phi_a[0])
        change = flex[1] - flex[0]
        closed = -s / (1 - s) / BRIDGE.flexural_rigidity * dfl.moment_influence(x_d, SENSORS, SPAN) * (
            dfl.moment_influence(x_d, np.array(x_d), SPAN)
        )  # fmt: skip
        assert np.max(np.abs(change - closed)) < 0.1 * np.abs(closed).max(), x_d


POSITIONS = np.arange(0.0, SPAN + 4.267, 0.5)
CANDIDATES = dfl.candidates(SPAN)
TEMPLATES = dfl.templates(CANDIDATES, SENSORS, POSITIONS, H20, SPAN)


def healthy_mean():
    """A smooth stand-in for the healthy mean deflection (sensor, position), m."""
    p = np.minimum(POSITIONS, SPAN)
    return -1e-3 * np.sin(np.pi * SENSORS / SPAN)[:, None] * np.sin(np.pi * p / SPAN)[None, :]


@pytest.mark.parametrize("x_true", [8.0, 12.5, 24.9, 31.3, 41.0])
def test_noise_free_change_is_located_within_the_grid_step(x_true):
    g = dfl.templates(np.array([x_true]), SENSORS, POSITIONS, H20, SPAN)[0]
    ref = healthy_mean()
    amplitude = 0.667 / BRIDGE.flexural_rigidity  # s' L_d = 0.667 m: 40 % over 1 m
    fit = dfl.fit_template(amplitude * g + 0.01 * ref, ref, TEMPLATES, CANDIDATES, 1e-12)
    assert abs(float(fit.location) - x_true) <= 0.25
    assert float(fit.amplitude) * BRIDGE.flexural_rigidity == pytest.approx(0.667, rel=0.05)
    assert float(fit.goodness) > 0.99


def test_noisy_location_error_shrinks_with_more_passages():
    rng = np.random.default_rng(3)
    x_true, amplitude = 18.0, 0.25 / BRIDGE.flexural_rigidity
    g = dfl.templates(np.array([x_true]), SENSORS, POSITIONS, H20, SPAN)[0]
    ref = healthy_mean()
    sigma = 0.4 * np.abs(amplitude * g).max()
    errors = {}
    for n in (2, 8, 32):
        err = []
        for _ in range(60):
            passages = amplitude * g + sigma * rng.standard_normal((n,) + g.shape)
            fit = dfl.fit_template(passages.mean(axis=0), ref, TEMPLATES, CANDIDATES, sigma**2)
            err.append(abs(float(fit.location) - x_true) if np.isfinite(fit.location) else SPAN)
        errors[n] = float(np.median(err))
    assert errors[2] > errors[8] > errors[32] or errors[32] <= 0.25, errors
    assert errors[32] < 1.0, errors


@pytest.mark.parametrize("level", [0.9, 0.95])
def test_existence_threshold_false_alarm_rate_by_monte_carlo(level):
    """New healthy passages exceed the threshold (from 20 baseline passages) at about 1 - level."""
    rng = np.random.default_rng(11)
    ref0 = healthy_mean()
    sigma = 2e-5
    exceed, trials = 0, 0
    for _ in range(150):
        base = ref0 + sigma * rng.standard_normal((20,) + ref0.shape)
        new = ref0 + sigma * rng.standard_normal((10,) + ref0.shape)
        reference = base.mean(axis=0)
        scatter = float(np.mean(np.var(base, axis=0, ddof=1)))
        thr = dfl.null_threshold(base, reference, TEMPLATES, CANDIDATES, scatter, level, rng, draws=400)
        test = dfl.fit_template(new - reference, reference, TEMPLATES, CANDIDATES, scatter)
        exceed += int(np.sum(test.statistic > thr))
        trials += 10
    rate = exceed / trials
    se = np.sqrt((1 - level) * level / trials)
    # the threshold comes from 20 baseline passages' sample covariance, which slightly
    # understates a new passage's scatter: within 25 % of the nominal rate and 3 standard errors
    assert abs(rate - (1 - level)) < 0.25 * (1 - level) + 3 * se, rate


def test_locatable_region_excludes_the_supports():
    assert not dfl.locatable(1.0, SPAN) and dfl.locatable(5.0, SPAN) and dfl.locatable(25.0, SPAN)
    assert CANDIDATES.min() > 1.0 and CANDIDATES.max() < SPAN - 1.0


def test_quasi_static_recovers_a_slow_deflection_and_drops_vibration():
    fs, speed = 100.0, 10.0
    t = np.arange(0, (SPAN + 4.267) / speed, 1 / fs)
    slow = -5e-3 * np.sin(np.pi * np.clip(speed * t, 0, SPAN) / SPAN)
    records = slow[None] + 2e-4 * np.sin(2 * np.pi * 2.0 * t)[None]  # the first mode's vibration
    out = quasi_static(records, t, speed, POSITIONS, DeflectionSpec())
    inside = (POSITIONS > 5) & (POSITIONS < SPAN - 5)
    np.testing.assert_allclose(out[0, inside], np.interp(POSITIONS, speed * t, slow)[inside], atol=1.5e-4)


def test_double_integral_of_a_known_acceleration():
    fs = 200.0
    t = np.arange(0, 5.0 + 1e-9, 1 / fs)
    w = 1e-3 * np.sin(np.pi * t / 5.0) ** 2  # at rest and zero at both ends
    a = 1e-3 * 2 * (np.pi / 5.0) ** 2 * np.cos(2 * np.pi * t / 5.0)
    np.testing.assert_allclose(double_integral(a[None], fs)[0], w, atol=2e-3 * w.max())
    assert lowpass(w[None], fs, 1.0).shape == (1, t.size)
