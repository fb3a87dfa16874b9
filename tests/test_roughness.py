"""Road profiles against the ISO 8608 / Eq. 29 target PSD, by an independent FFT."""

import numpy as np
import pytest

from vbishm.errors import ParameterError
from vbishm.simulation.roughness import ISO_CLASSES, Roughness, road_profile


def periodogram(r, spacing):
    """One-sided PSD estimate (m^3) of a profile covering exactly one period."""
    m = r.size
    spec = np.fft.rfft(r)
    n = np.fft.rfftfreq(m, spacing)
    return n, 2 * spacing * np.abs(spec) ** 2 / m


@pytest.mark.parametrize("rough", [Roughness(k=3), Roughness(k=None, iso_class="C")])
def test_periodogram_follows_target_psd(rough):
    length, spacing = 2000.0, 0.05
    profile = road_profile(rough, length, np.random.default_rng(1))
    r = profile.on_grid(0.0, spacing, int(round(length / spacing)))
    n, g = periodogram(r, spacing)
    lo, hi = rough.spatial_frequency
    band = (n >= lo - 1e-9) & (n <= hi + 1e-9)
    # averaged over third-octave bins, the estimate equals the target
    edges = lo * 2 ** (np.arange(0, 40) / 3)
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        sel = band & (n >= a) & (n < b)
        if b > hi or sel.sum() < 3:
            continue
        np.testing.assert_allclose(g[sel].mean(), rough.psd(n[sel]).mean(), rtol=1e-6)
    # nothing outside the band
    assert g[~band].max() < 1e-12 * g[band].max()


def test_rms_matches_psd_integral_for_a_long_profile():
    rough = Roughness(k=3)
    length = 20000.0
    profile = road_profile(rough, length, np.random.default_rng(7))
    r = profile.on_grid(0.0, 0.1, int(length / 0.1))
    # the cosine sum is a left Riemann sum of the PSD: its bias is about dn / (2 n_lo)
    np.testing.assert_allclose(np.mean(r**2), rough.variance(), rtol=5e-3)


def test_k3_is_the_a_b_class_boundary_and_eq29_amplitudes():
    rough = Roughness(k=3)
    assert rough.reference_psd == pytest.approx(np.sqrt(ISO_CLASSES["A"] * ISO_CLASSES["B"]))
    length = 100.0
    p = road_profile(rough, length, np.random.default_rng(0))
    dn = 1 / length
    n0 = 0.1
    eq29 = np.sqrt(dn) * 2**3 * 1e-3 * n0 / p.frequencies
    np.testing.assert_allclose(p.amplitudes, eq29, rtol=1e-12)
    assert p.frequencies[0] == pytest.approx(0.02)
    assert p.frequencies[-1] <= 4.0


def test_grid_evaluation_matches_direct_cosine_sum():
    p = road_profile(Roughness(k=4), 80.0, np.random.default_rng(3))
    start, spacing, count = -24.267, 0.0113, 7000
    x = start + spacing * np.arange(count)
    np.testing.assert_allclose(p.on_grid(start, spacing, count), p.at(x), atol=1e-12)
    slope = p.on_grid(start, spacing, count, derivative=1)
    h = 1e-6
    np.testing.assert_allclose(slope, (p.at(x + h) - p.at(x - h)) / (2 * h), atol=1e-7)


def test_several_contacts_on_one_grid_match_the_direct_sum():
    """A vehicle's contacts share one chirp transform; each column must still be its own road."""
    p = road_profile(Roughness(k=4), 80.0, np.random.default_rng(5))
    starts, spacing, count = np.array([-20.0, -23.3, -31.77, -32.13]), 0.0221, 3000
    elevation, slope = p.along(starts, spacing, count)
    assert elevation.shape == slope.shape == (count, starts.size)
    h = 1e-6
    for j, start in enumerate(starts):
        x = start + spacing * np.arange(count)
        np.testing.assert_allclose(elevation[:, j], p.at(x), atol=1e-12, err_msg=f"contact {j}")
        fd = (p.at(x + h) - p.at(x - h)) / (2 * h)
        np.testing.assert_allclose(slope[:, j], fd, atol=1e-7, err_msg=f"slope of contact {j}")


def test_smooth_road_is_flat():
    p = road_profile(Roughness(k=None, smooth=True), 80.0, np.random.default_rng(0))
    assert np.all(p.on_grid(0.0, 0.01, 100) == 0)


@pytest.mark.parametrize(
    "kwargs, key",
    [
        ({"k": 3, "iso_class": "A"}, "exactly one"),
        ({"k": None, "iso_class": "Z"}, "iso_class"),
        ({"spatial_frequency": (4.0, 0.02)}, "spatial_frequency"),
        ({"approach_length": -1.0}, "approach_length"),
    ],
)
def test_bad_roughness(kwargs, key):
    with pytest.raises(ParameterError, match=key):
        Roughness(**kwargs)
