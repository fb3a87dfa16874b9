"""The report's words and colours: the verdict's statistics, the table's marks, the palette's contrast."""

from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from vbishm.outputs import front, verdict
from vbishm.outputs.plots.style import PALETTE


@pytest.mark.parametrize("n, alpha", [(10, 0.01), (10, 0.05), (30, 0.01), (6, 0.1)])
def test_established_damage_is_the_binomial_tail_below_the_level(n, alpha):
    for k in range(n + 1):
        tail = stats.binom.sf(k - 1, n, alpha) if k > 0 else 1.0
        assert verdict.established(k, n, alpha) == (k > 0 and tail < alpha), (k, n, alpha)


@pytest.mark.parametrize("n, alpha", [(1030, 0.05), (4500, 0.01), (20_000, 0.05)])
def test_established_damage_holds_in_states_of_thousands_of_passages(n, alpha):
    """Where the binomial coefficients no longer fit a float (a year of passages in a state):
    the same tail as scipy's, at the counts around the critical one and at the extremes."""
    critical = int(stats.binom.isf(alpha, n, alpha))
    for k in {1, 2, n - 1, n, *range(critical - 25, critical + 25)}:
        tail = stats.binom.sf(k - 1, n, alpha)
        assert verdict.established(k, n, alpha) == (tail < alpha), (k, n, alpha, tail)


def test_healthy_states_are_rarely_called_damaged_by_monte_carlo():
    """Passages above a threshold at rate alpha, as healthy ones are: 'established' at most alpha."""
    rng = np.random.default_rng(np.random.SeedSequence(19))
    n, alpha = 10, 0.05
    counts = rng.binomial(n, alpha, size=20_000)
    rate = np.mean([verdict.established(int(k), n, alpha) for k in counts])
    assert rate <= alpha, rate
    # and it can fail: one exceedance in ten is not evidence at this level, two are
    assert not verdict.established(1, n, alpha) and verdict.established(3, n, alpha)


ROW = {
    "case": "D2",
    "severity": "0.4",
    "n_valid": "10",
    "detection_rate": "0.6",
    "auc": "0.96",
    "location_arima_robust_m": "25",
    "location_spread_arima_robust_m": "9.9",
    "detection_rate_deflection": "1",
    "auc_deflection": "1",
    "location_deflection_m": "12.75",
    "location_spread_deflection_m": "0.55",
    "extent_deflection_m": "0.6775",
    "true_extent_m": "0.667",
    "locatable_deflection": "1",
}


def test_a_state_sentence_says_who_detects_and_locates_and_who_cannot():
    text = verdict.sentence(ROW, "12.5", 10, 0.01)
    assert text.startswith("D2 40% (true 12.5 m): deflection detects 10 of 10, at 12.75 m, extent 0.68 m")
    assert "ARIMA detects 6 of 10, cannot locate it (scatter 9.9 m)" in text


def test_no_location_without_established_damage():
    row = {**ROW, "detection_rate_deflection": "0.1", "detection_rate": "0.1"}
    text = verdict.sentence(row, "12.5", 10, 0.01)
    assert "12.75" not in text and text.count("does not detect it") == 2, text


def test_a_family_flagging_a_state_no_more_than_the_healthy_one_does_not_detect_it():
    # 3 of 10 is far above 1 % nominal, but the healthy state's passages were flagged as often
    healthy = {
        **ROW,
        "case": "healthy",
        "severity": "0",
        "detection_rate": "0.3",
        "detection_rate_deflection": "0",
    }
    row = {**ROW, "detection_rate": "0.3"}
    text = verdict.sentence(row, "12.5", 10, 0.01, healthy)
    assert "ARIMA does not detect it (3 of 10, no more than the healthy state's 3 of 10)" in text, text
    assert "deflection detects 10 of 10" in text
    # one more than the healthy state is a detection again (the binomial test is the other guard)
    text = verdict.sentence({**row, "detection_rate": "0.4"}, "12.5", 10, 0.01, healthy)
    assert "ARIMA detects 4 of 10" in text, text


def test_the_deflection_familys_damage_is_what_its_mean_change_test_says():
    """With ``established_deflection`` in the summary, the deflection family's verdict follows
    the test of the state's mean change, whatever the count of single passages gives."""
    faint = {**ROW, "detection_rate_deflection": "0.1", "established_deflection": "1"}
    text = verdict.sentence(faint, "12.5", 10, 0.01)
    assert "deflection detects it in the mean of its passages (1 of 10 singly), at 12.75 m" in text, text
    noise = {**ROW, "detection_rate_deflection": "0.5", "established_deflection": "0"}
    text = verdict.sentence(noise, "12.5", 10, 0.01)
    assert "deflection does not detect it (5 of 10, its mean change within noise)" in text, text
    assert "12.75" not in text
    both = {**ROW, "established_deflection": "1"}
    assert "deflection detects 10 of 10, at 12.75 m" in verdict.sentence(both, "12.5", 10, 0.01)


def test_the_table_marks_an_estimate_that_is_not_a_location():
    healthy = {**ROW, "case": "healthy", "severity": "0", "detection_rate": "0"}
    healthy.update(detection_rate_deflection="0", location_deflection_m="nan", location_arima_robust_m="nan")
    table = front.summary_table([healthy, ROW], 10, 0.01)
    assert "deflection family" in table and "centre (m)" in table and "extent (m)" in table
    assert "12.75" in table and "12.75 †" not in table
    assert f"25.00 {front.NOT_A_LOCATION}" in table


def _luminance(hex_colour: str) -> float:
    c = np.array([int(hex_colour[i : i + 2], 16) / 255 for i in (1, 3, 5)])
    c = np.where(c <= 0.03928, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return float(c @ [0.2126, 0.7152, 0.0722])


def test_the_palette_has_nine_distinct_colours_readable_on_white():
    """WCAG 2's contrast ratio (L1 + 0.05) / (L2 + 0.05) of every colour against white >= 3."""
    assert len(set(PALETTE)) >= 9
    for colour in PALETTE:
        assert 1.05 / (_luminance(colour) + 0.05) >= 3.0, colour


def test_every_figure_has_a_caption_template_that_includes_its_own_caption(tmp_path):
    """One job draws all of a detection file's figures, so the report finds each figure's caption
    through a template of its own, written from the figures' table, which includes that
    figure's text (the monitoring chart's too, alike)."""
    from vbishm.outputs.figures import FIGURES, caption_template

    for figure in FIGURES:
        path = Path(caption_template(figure.name, tmp_path))
        assert path.parent == tmp_path.resolve() and path.stem == figure.name
        assert f".. include:: {{{{ snakemake.output.{figure.name}_caption }}}}" in path.read_text()
    assert sorted(p.stem for p in tmp_path.glob("*.rst")) == sorted(f.name for f in FIGURES)
