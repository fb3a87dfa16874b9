"""The strain family's locator: its areas against closed forms and pycba, its intervals' coverage
and its false zones by Monte Carlo on areas drawn from the closed form, and the study's answer."""

import numpy as np
import pytest
from helpers.beams import elastic_two_spans, pycba_two_spans

from vbishm.detection.strain.templates import area_templates, line_areas
from vbishm.detection.strain.zone import locate
from vbishm.simulation.bridge.girder import Bridge, DamageZone

EI, SPAN = 6.96e10, 50.0
GAUGES = np.arange(5.0, 50.0, 5.0)


def test_a_simple_spans_line_areas_are_the_closed_form():
    """int_0^L m(x; a) da = x (L - x) / 2 on one simple span, over EI (and over (1 - s) EI inside a zone)."""
    bridge = Bridge(n_elements=100)
    np.testing.assert_allclose(line_areas(bridge, GAUGES), GAUGES * (SPAN - GAUGES) / 2 / EI, rtol=1e-6)
    damaged = line_areas(bridge, GAUGES, (DamageZone(25.0, 1.0, 0.4),))
    expected = GAUGES * (SPAN - GAUGES) / 2 / EI / np.where(GAUGES == 25.0, 0.6, 1.0)
    np.testing.assert_allclose(damaged, expected, rtol=1e-6)


def test_an_indeterminate_girders_line_areas_match_pycba():
    """Two spans on an elastic pier, one span softened by 40 %: the moment lines integrated from
    pycba's solutions at 201 load positions (Simpson), over each gauge's EI."""
    from scipy.integrate import simpson

    gauges = np.array([6.3, 12.5, 20.0, 31.0, 40.0])
    a = np.linspace(0.0, SPAN, 201)
    for ei_spans, damage in (([EI, EI], ()), ([EI, 0.6 * EI], (DamageZone(37.5, 25.0, 0.4),))):
        lines = []
        for at in a:
            x, moment, _ = pycba_two_spans(at, ei_spans)
            lines.append(np.interp(gauges, x, moment))
        rigidity = np.where(gauges > 25.0, ei_spans[1], ei_spans[0])
        theirs = simpson(np.array(lines), x=a, axis=0) / rigidity
        ours = line_areas(elastic_two_spans(EI), gauges, damage)
        np.testing.assert_allclose(ours, theirs, rtol=2e-3, atol=2e-3 * np.abs(theirs).max())


def test_a_simple_spans_templates_see_a_zone_only_at_a_gauge_inside_it():
    t = area_templates(Bridge(n_elements=100), GAUGES, 1.0)
    over = t.change[np.argmin(np.abs(t.centres - 25.0))] / t.healthy
    np.testing.assert_allclose(over, np.where(GAUGES == 25.0, 1.0, 0.0), atol=1e-4)  # s' exactly
    between = t.change[np.argmin(np.abs(t.centres - 12.5))] / t.healthy
    assert np.abs(between).max() < 1e-4


def test_on_two_spans_a_zone_between_gauges_moves_every_gauge_but_always_alike():
    """An indeterminate girder sheds moment: a zone at 12.5 m, between gauges, changes the areas.
    With one redundant (the pier's reaction) every zone that covers no gauge changes the moments
    by a multiple of the redundant's own moment line, so their templates are one shape: the
    gauges tell such a zone's size times its place, not its place (the locator's interval then
    spans them). Two spans on three rigid pinned supports (config/continuous.yaml's)."""
    from vbishm.simulation.bridge.supports import Support

    girder = Bridge(span=SPAN, spans=(25.0, 25.0), supports=(Support(),) * 3, n_elements=100)
    t = area_templates(girder, GAUGES, 1.0)
    between = t.change[np.argmin(np.abs(t.centres - 12.5))] / t.healthy
    assert np.abs(between).max() > 1e-3
    covers = np.any(np.abs(t.centres[:, None] - GAUGES[None, :]) <= 0.75, axis=1)
    shapes = t.change[~covers] / np.linalg.norm(t.change[~covers], axis=1, keepdims=True)
    assert np.abs(shapes @ shapes[0]).min() > 0.999
    inside = t.change[covers] / np.linalg.norm(t.change[covers], axis=1, keepdims=True)
    assert np.abs(inside @ shapes[0]).min() < 0.9  # a zone over a gauge has its own shape


def _areas(rng, n, factor, weight_spread=0.02, noise=0.02):
    """n passages' areas from the closed form: a weight 1 +- weight_spread (uniform) times each
    gauge's x (L - x) / 2 (times ``factor``), each area with its own relative noise."""
    weight = 1 + weight_spread * rng.uniform(-1, 1, (n, 1))
    clean = weight * GAUGES * (SPAN - GAUGES) / 2 * factor
    return clean * (1 + noise * rng.standard_normal((n, GAUGES.size)))


@pytest.mark.parametrize("severity", [0.2, 0.4])
def test_the_intervals_hold_the_truth_as_often_as_they_claim(severity):
    """200 studies of 20 baseline and 10 test passages with a zone at the 25 m gauge: the
    centre's and the severity's 95 % intervals each hold the truth in at least 0.90 (0.95 less
    three binomial standard errors of 200), and every study is given its zone."""
    t = area_templates(Bridge(n_elements=100), GAUGES, 1.0)
    rng = np.random.default_rng(20261225)
    factor = np.where(GAUGES == 25.0, 1 / (1 - severity), 1.0)
    centre = sev = found = 0
    for _ in range(200):
        z = locate(_areas(rng, 20, 1.0), _areas(rng, 10, factor), t, 0.95, 0.05, rng, draws=400)
        found += z.established
        centre += z.centre_low_m <= 25.0 <= z.centre_high_m
        sev += z.severity_low <= severity <= z.severity_high
    assert found == 200
    assert centre / 200 >= 0.90 and sev / 200 >= 0.90
    assert sev / 200 <= 0.995  # not wide for safety's sake either


def test_healthy_states_and_zones_no_gauge_sees_get_no_zone_more_often_than_the_rate():
    """100 healthy studies and 100 with a 40 % zone at 12.5 m (between gauges: the same areas):
    zones given at most 0.05 + three binomial standard errors of 100 (0.115) in each."""
    t = area_templates(Bridge(n_elements=100), GAUGES, 1.0)
    rng = np.random.default_rng(7)
    given = [sum(locate(_areas(rng, 20, 1.0), _areas(rng, 10, 1.0), t, 0.95, 0.05, rng, draws=400).established
                 for _ in range(100)) for _ in range(2)]  # fmt: skip
    assert max(given) / 100 <= 0.115


def _two_spans():
    from vbishm.simulation.bridge.supports import Support

    return Bridge(span=SPAN, spans=(25.0, 25.0), supports=(Support(),) * 3, n_elements=100)


def _drawn(rng, n, clean, weight_spread=0.02, noise=0.002):
    """n passages' areas about ``clean``: a weight 1 +- weight_spread (uniform), each area with its
    own relative noise (the continuous study's gauges away from the pier scatter by about 0.2 %)."""
    weight = 1 + weight_spread * rng.uniform(-1, 1, (n, 1))
    return weight * clean * (1 + noise * rng.standard_normal((n, clean.size)))


def test_on_two_spans_a_zone_between_gauges_is_detected_not_placed_and_its_severity_bounded():
    """100 studies of a 30 % zone at 12.5 m on two spans over one pier (between the gauges at 10
    and 15 m), areas from the FE statics (line_areas, against pycba above): each is established
    with the note that its centre cannot be placed, an interval over the candidates it cannot be
    told from (12.5 m among them), and a severity interval that holds 0.3 in at least 0.90 (bar
    the misfit test's false refusals, 3 at most)."""
    from vbishm.detection.strain.zone import APART

    girder, gauges = _two_spans(), np.array([5.0, 10.0, 15.0, 20.0, 30.0, 35.0, 40.0, 45.0])
    t = area_templates(girder, gauges, 1.0)
    healthy = line_areas(girder, gauges)
    damaged = line_areas(girder, gauges, (DamageZone(12.5, 1.0, 0.3),))
    rng = np.random.default_rng(12)
    held = apart = 0
    for _ in range(100):
        z = locate(_drawn(rng, 20, healthy), _drawn(rng, 10, damaged), t, 0.95, 0.05, rng, draws=400)
        assert z.established and np.isnan(z.centre_m)
        if z.note == APART:  # else the misfit test's own false refusals (0.5 % nominal)
            apart += 1
            assert z.centre_low_m <= 12.5 <= z.centre_high_m
            held += z.severity_low <= 0.3 <= z.severity_high
    assert apart >= 97 and held >= 0.90 * apart


def test_a_seized_bearing_is_not_placed_as_a_zone():
    """Two spans, the first abutment's bearing seized (config/continuous.yaml's B1 at 40 %): the
    change is established, and in at least 9 of 10 studies no one zone is said to explain it."""
    from vbishm.detection.strain.zone import MISFIT
    from vbishm.simulation.bridge.supports import BearingChange

    girder, gauges = _two_spans(), np.array([5.0, 10.0, 15.0, 20.0, 30.0, 35.0, 40.0, 45.0])
    t = area_templates(girder, gauges, 1.0)
    healthy = line_areas(girder, gauges)
    seized = line_areas(girder, gauges, (BearingChange(0, "seized", 0.4),))
    rng = np.random.default_rng(3)
    notes = [locate(_drawn(rng, 20, healthy), _drawn(rng, 10, seized), t, 0.95, 0.05, rng, draws=400).note
             for _ in range(10)]  # fmt: skip
    assert sum(note == MISFIT for note in notes) >= 9, notes


def test_too_few_baseline_passages_are_refused():
    t = area_templates(Bridge(n_elements=100), GAUGES, 1.0)
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="at least 11"):
        locate(_areas(rng, 10, 1.0), _areas(rng, 10, 1.0), t, 0.95, 0.05, rng)


def test_the_strain_studys_zone_holds_the_truth_where_statics_lets_a_gauge_see_it():
    """config/strain.yaml's shipped summary (kept in step with a fresh run by tests/test_readme.py):
    D1 over the 25 m gauge has a zone whose intervals hold its centre and severity; D2 and D3,
    between gauges on one simple span, and the healthy state have none."""
    import csv

    import yaml
    from helpers.workflow import REPO

    cfg = yaml.safe_load((REPO / "config/strain.yaml").read_text())
    with open(REPO / "docs/summaries/strain/plugins/strain/summary.csv") as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        centre = cfg["damage"]["cases"].get(r["case"])
        gauges = np.array(cfg["sensors"])
        seen = centre is not None and np.any(np.abs(gauges - centre) <= cfg["damage"]["length"] / 2)
        assert int(r["located_established"]) == int(bool(seen)), r["case"]
        if seen:
            assert float(r["located_low_m"]) <= centre <= float(r["located_high_m"])
            low, high = float(r["located_severity_low"]), float(r["located_severity_high"])
            assert low <= float(r["severity"]) <= high
