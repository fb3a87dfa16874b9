"""Crossings found in a day's continuous record: 24 h at 100 Hz on 9 strain gauges.

A bank of simulated crossings (the three classes of the traffic study at 8-20 m/s, class A
roads) placed at exponential headways (mean 60 s, at least the crossing's length apart), with
white noise of 0.1 microstrain on every gauge. Timed: the events of the whole day on the
midspan gauge (:func:`vbishm.measured.crossings.events.find_events`) against the target, beside numpy's
median of the same nine channels as the machine's reference; then each crossing's speed, entry
and axles (:func:`vbishm.measured.crossings.events.identify`) per crossing, and what the day's would take,
with the axles unknown and with the fleet's classes known (:mod:`vbishm.measured.crossings.axle_classes`).
"""

from __future__ import annotations

import time

import numpy as np

from vbishm.measured.crossings.axle_classes import AxleClass
from vbishm.simulation.trucks import ArticulatedTruck, RigidTruck
from vbishm.simulation.vehicle import HalfCar

MODELS = (HalfCar(), RigidTruck(), ArticulatedTruck())
"""The traffic study's three classes (two, three and five axles)."""
RATE = 100.0
GAUGES = (2.0, 7.5, 12.5, 18.75, 25.0, 31.25, 37.5, 42.5, 48.0)
HOURS = 24.0
TARGET_S = 60.0


def _bank(n: int = 12, seed: int = 3):
    from vbishm.simulation.bridge.girder import Bridge
    from vbishm.simulation.passage import PassageSetup, simulate_on_road
    from vbishm.simulation.roughness import Roughness, road_profile
    from vbishm.simulation.settings import Simulation

    rng = np.random.default_rng(seed)
    bridge = Bridge(n_modes=4)
    quiet = Simulation(strain_gauge_depth=1.0, strain_noise_ratio=0.0, displacement_noise_ratio=0.0)
    setup = PassageSetup(bridge=bridge, simulation=quiet, sensors=GAUGES)
    roughness = Roughness(k=None, iso_class="A")
    bank = []
    for _ in range(n):
        model, speed = MODELS[rng.integers(3)], float(rng.uniform(8.0, 20.0))
        p = simulate_on_road(setup, (), road_profile(roughness, 200.0, rng), speed, vehicle=model)
        bank.append((p.strain, speed, model.system().offsets.size))
    return bank, bridge


def _day(bank, seed: int = 4):
    rng = np.random.default_rng(seed)
    n = int(HOURS * 3600 * RATE)
    strain = 0.1e-6 * rng.standard_normal((len(GAUGES), n))
    at, placed = int(10 * RATE), []
    while True:
        piece, speed, axles = bank[rng.integers(len(bank))]
        if at + piece.shape[1] >= n - int(10 * RATE):
            break
        strain[:, at : at + piece.shape[1]] += piece
        placed.append((at / RATE, speed, axles))
        at += piece.shape[1] + int(rng.exponential(60.0) * RATE) + int(4 * RATE)
    return strain, placed


def run() -> list[dict]:
    from vbishm.measured.crossings.events import find_events
    from vbishm.simulation.bridge.modes import modal_analysis
    from vbishm.simulation.bridge.statics import moment_lines

    bank, bridge = _bank()
    strain, placed = _day(bank)
    t = time.perf_counter()
    np.median(strain, axis=1)
    reference = time.perf_counter() - t
    t = time.perf_counter()
    events = find_events(strain[GAUGES.index(25.0)], RATE)
    detect = time.perf_counter() - t
    starts = np.array([e.first for e in events]) / RATE
    ends = np.array([e.last for e in events]) / RATE
    held = sum(bool(np.any((starts <= entry) & (ends > entry))) for entry, _, _ in placed)
    rows = [
        {
            "section": "events",
            "case": f"events in {HOURS:g} h at {RATE:g} Hz on {len(GAUGES)} gauges "
            f"({strain.size / 1e6:.0f} M samples)",
            "wall_s": detect,
            "reference_median_s": reference,
            "ratio": detect / reference,
            "hours": HOURS,
            "rate_hz": RATE,
            "gauges": len(GAUGES),
            "samples": int(strain.size),
            "crossings": len(placed),
            "events": len(events),
            "crossings_found": held,
            "target": f"< {TARGET_S:g} s",
            "status": "met" if detect < TARGET_S and held == len(placed) == len(events) else "missed",
        }
    ]
    modes = modal_analysis(bridge)
    x = np.array(GAUGES)
    lines, shapes = moment_lines(bridge, x), modes.shape(x, derivative=2)
    clock = np.arange(strain.shape[1]) / RATE
    chosen = range(0, len(events), max(1, len(events) // 40))[:40]
    entries = np.array([p[0] for p in placed])
    rows.append(_identified(strain, events, chosen, clock, entries, placed, lines, shapes, modes, reference))
    classes = [AxleClass.of(type(m).__name__, m) for m in MODELS]
    rows.append(
        _identified(strain, events, chosen, clock, entries, placed, lines, shapes, modes, reference, classes)
    )
    return rows


def _identified(strain, events, chosen, clock, entries, placed, lines, shapes, modes, reference, classes=()):
    """Each chosen crossing's speed, entry and axles against the truth, and the time it took."""
    from vbishm.measured.crossings.events import identify

    t = time.perf_counter()
    errors = []
    for k in chosen:
        e = events[k]
        w = slice(e.first, e.last + 1)
        c = identify(strain[:, w], clock[w], clock[e.rise], lines, shapes, modes.frequencies, classes=classes)
        entry, speed, axles = placed[int(np.argmin(np.abs(entries - clock[e.rise])))]
        errors.append((c.speed / speed - 1, c.entry_time - entry, c.axles == axles))
    per = (time.perf_counter() - t) / len(chosen)
    errors = np.array(errors, dtype=float)
    how = "the fleet's classes known" if classes else "Moses' algorithm, the axles unknown"
    return {
        "section": "events",
        "case": f"each crossing's speed, entry and axles ({how}, 9 gauges, {len(chosen)} crossings)",
        "classes": len(classes),
        "identified": len(chosen),
        "ms_per_crossing": 1e3 * per,
        "day_s": per * len(events),
        "reference_median_s": reference,
        "speed_error_max": float(np.abs(errors[:, 0]).max()),
        "entry_within_0_1_s": float(np.mean(np.abs(errors[:, 1]) < 0.1)),
        "entry_error_max_s": float(np.abs(errors[:, 1]).max()),
        "axles_right": float(errors[:, 2].mean()),
        "target": "speeds within 2 %, entries within 0.1 s, axle counts right",
        "status": "met"
        if np.abs(errors[:, 0]).max() < 0.02 and np.all(np.abs(errors[:, 1]) < 0.1) and errors[:, 2].all()
        else "missed",
    }
