"""Crossings found in continuous records: simulated records of 20 crossings of a fleet's classes at
mixed speeds, with gaps and noise, where the true crossings, speeds and axles are known."""

import numpy as np
import pytest
from helpers.continuous_record import GAUGES, continuous_record

from vbishm.errors import ParameterError
from vbishm.measured.crossings.events import EventSpec, find_events, identify
from vbishm.simulation.bridge.modes import modal_analysis
from vbishm.simulation.bridge.statics import moment_lines

RATE = 100.0


@pytest.fixture(scope="module")
def record():
    strain, truth, bridge, _ = continuous_record()
    events = find_events(strain[GAUGES.index(25.0)], RATE)
    time = np.arange(strain.shape[1]) / RATE
    modes = modal_analysis(bridge)
    lines = moment_lines(bridge, GAUGES)
    shapes = modes.shape(np.array(GAUGES), derivative=2)
    found = [
        identify(
            strain[:, e.first : e.last + 1],
            time[e.first : e.last + 1],
            time[e.rise],
            lines,
            shapes,
            modes.frequencies,
        )
        for e in events
    ]
    return truth, events, found


def test_every_crossing_is_found_and_none_invented(record):
    truth, events, _ = record
    assert len(events) == len(truth)
    for (entry, speed, model), e in zip(truth, events, strict=True):
        leaves = entry + (50.0 + model.system().length) / speed
        assert e.first / RATE < entry and e.last / RATE > leaves  # the window holds the whole crossing


def _speed_errors(strain, truth, bridge) -> np.ndarray:
    """Each crossing's identified speed over its true one, less 1, found with the healthy lines."""
    events = find_events(strain[GAUGES.index(25.0)], RATE)
    time = np.arange(strain.shape[1]) / RATE
    modes = modal_analysis(bridge)
    lines, shapes = moment_lines(bridge, GAUGES), modes.shape(np.array(GAUGES), derivative=2)
    found = [
        identify(strain[:, e.first : e.last + 1], time[e.first : e.last + 1], time[e.rise], lines, shapes,
                 modes.frequencies)
        for e in events
    ]  # fmt: skip
    assert len(found) == len(truth)
    return np.array([c.speed / speed - 1 for (_, speed, _), c in zip(truth, found, strict=True)])


def test_a_zone_at_one_gauge_does_not_bias_the_speed(monkeypatch):
    """A 60 % zone at the 25 m gauge scales its strain by 2.5 and leaves its shape: with each
    gauge's own scale fitted, the speeds' mean error stays near that of the healthy bridge's
    records (within 0.6 %; the damaged modes are not the healthy ones the fit projects out),
    while a fit without the scales drifts at least three times as far."""
    from vbishm.measured.crossings import events as module
    from vbishm.simulation.bridge.girder import DamageZone

    strain, truth, bridge, _ = continuous_record(n=6, seed=11, damage=(DamageZone(25.0, 1.0, 0.6),))
    healthy = _speed_errors(*continuous_record(n=6, seed=11)[:3])
    scaled = _speed_errors(strain, truth, bridge)
    assert abs(scaled.mean() - healthy.mean()) < 0.006, (scaled, healthy)
    monkeypatch.setattr(module, "GAUGE_SCALE_ROUNDS", 0)
    plain = _speed_errors(strain, truth, bridge)
    assert abs(plain.mean() - healthy.mean()) > 3 * abs(scaled.mean() - healthy.mean()), (plain, scaled)


def test_each_crossings_speed_is_within_2_percent(record):
    truth, _, found = record
    errors = np.array([c.speed / speed - 1 for (_, speed, _), c in zip(truth, found, strict=True)])
    assert np.abs(errors).max() < 0.02, np.round(errors, 4)


def test_entry_times_are_within_a_tenth_of_a_second(record):
    """The front axle's arrival: within 0.1 s for 9 in 10 crossings; the others' light front axle
    blurs with the fit's ghosts of the axles' dynamic loads (docs/measured.md)."""
    truth, _, found = record
    errors = np.array([c.entry_time - entry for (entry, _, _), c in zip(truth, found, strict=True)])
    assert np.mean(np.abs(errors) < 0.1) >= 0.9, np.round(errors, 3)
    assert np.abs(errors).max() < 0.25, np.round(errors, 3)


def test_the_load_is_the_vehicles_weight_over_ei(record):
    """Moses' algorithm: the fitted load times EI over the gauges' depth (1 m) is the gross weight."""
    truth, _, found = record
    ratios = np.array(
        [c.load * 6.96e10 / m.system().static_loads.sum() for (_, _, m), c in zip(truth, found, strict=True)]
    )
    assert np.abs(ratios - 1).max() < 0.1, np.round(ratios, 3)


@pytest.fixture(scope="module")
def classified(record):
    """Each crossing of the record identified with the fleet's classes known (the three models
    the record was simulated with, each as its static axle loads and positions give it)."""
    from helpers.continuous_record import MODELS

    from vbishm.measured.crossings.axle_classes import AxleClass

    strain, truth, bridge, _ = continuous_record()
    classes = [AxleClass.of(type(m).__name__, m) for m in MODELS]
    events = find_events(strain[GAUGES.index(25.0)], RATE)
    time = np.arange(strain.shape[1]) / RATE
    modes = modal_analysis(bridge)
    lines, shapes = moment_lines(bridge, GAUGES), modes.shape(np.array(GAUGES), derivative=2)
    w = [slice(e.first, e.last + 1) for e in events]
    found = [
        identify(strain[:, s], time[s], time[e.rise], lines, shapes, modes.frequencies, classes=classes)
        for s, e in zip(w, events, strict=True)
    ]
    return truth, found


def test_with_the_fleets_classes_the_axles_are_right(classified, record):
    """The class, and so its axle count, right for 9 in 10 crossings where the axles found
    unknown are right for fewer; every entry within 0.1 s, the light front axle no longer lost."""
    truth, found = classified
    models = [m for _, _, m in truth]

    def share(cs, right) -> float:
        return float(np.mean([right(c, m) for m, c in zip(models, cs, strict=True)]))

    right = share(found, lambda c, m: c.vehicle_class == type(m).__name__)
    counts = share(found, lambda c, m: c.axles == m.system().offsets.size)
    unknown = share(record[2], lambda c, m: c.axles == m.system().offsets.size)
    assert right >= 0.9 and counts >= right and unknown < counts, (right, counts, unknown)
    errors = np.array([c.entry_time - entry for (entry, _, _), c in zip(truth, found, strict=True)])
    assert np.abs(errors).max() < 0.1, np.round(errors, 3)
    shares = [c.axle_shares for c in found]
    assert all(np.isclose(s.sum(), 1.0) and np.all(s > 0) for s in shares)


def test_a_class_is_its_models_axles_and_loads():
    from vbishm.measured.crossings.axle_classes import AxleClass
    from vbishm.simulation.trucks import RigidTruck

    model = RigidTruck()
    kind = AxleClass.of("rigid", model)
    system = model.system()
    assert kind.offsets[0] == 0 and np.all(np.diff(kind.offsets) > 0)
    assert np.allclose(np.diff(kind.offsets), -np.diff(system.offsets))
    assert np.isclose(sum(kind.shares), 1) and np.allclose(
        kind.shares, system.static_loads / system.static_loads.sum()
    )


@pytest.mark.parametrize("seed", range(10))
def test_a_record_without_traffic_has_no_event(seed):
    """Noise alone, its ends included (where a filter's padding can lift a stretch)."""
    rng = np.random.default_rng(seed)
    assert find_events(1e-7 * rng.standard_normal(60_000), RATE) == []


def test_bad_settings_are_refused_naming_the_key():
    with pytest.raises(ParameterError, match="events.speeds"):
        EventSpec(speeds=(20.0, 5.0))
    with pytest.raises(ParameterError, match="events.threshold"):
        EventSpec(threshold=0.0)
