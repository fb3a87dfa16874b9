"""Simulated continuous records: passages of a fleet's classes at drawn speeds, concatenated with
gaps, with the gauges' noise over the whole record, and the true crossings."""

from __future__ import annotations

import numpy as np

from vbishm.simulation.bridge.girder import Bridge
from vbishm.simulation.passage import PassageSetup, simulate_on_road
from vbishm.simulation.roughness import Roughness, road_profile
from vbishm.simulation.settings import Simulation
from vbishm.simulation.trucks import ArticulatedTruck, RigidTruck
from vbishm.simulation.vehicle import HalfCar

GAUGES = (2.0, 12.5, 25.0, 37.5, 48.0)
"""m: a gauge near each support and three along the span."""
MODELS = (HalfCar(), RigidTruck(), ArticulatedTruck())
"""The fleet's classes: two, three and five axles (the traffic study's)."""


def continuous_record(n: int = 20, seed: int = 5, rate: float = 100.0, noise: float = 0.1e-6, damage=()):
    """(strain (gauge, time), the truth as (entry time s, speed m/s, model) per crossing, the bridge,
    and the accelerations (gauge, time) at the gauges).

    Crossings at 8-20 m/s over class A roads, each the passage's record from the front axle's
    arrival to the rear axle's exit, 4-15 s apart; white noise of ``noise`` (m/m) on every gauge;
    the bridge in the state ``damage`` (DamageZone s).
    """
    rng = np.random.default_rng(seed)
    bridge = Bridge(n_modes=4)
    quiet = Simulation(strain_gauge_depth=1.0, strain_noise_ratio=0.0, displacement_noise_ratio=0.0)
    setup = PassageSetup(bridge=bridge, simulation=quiet, sensors=GAUGES)
    roughness = Roughness(k=None, iso_class="A")
    pieces, shaking, truth, at = [], [], [], 0.0
    for _ in range(n):
        gap = int(rng.uniform(4.0, 15.0) * rate)
        pieces.append(np.zeros((len(GAUGES), gap)))
        shaking.append(np.zeros((len(GAUGES), gap)))
        at += gap / rate
        model, speed = MODELS[rng.integers(len(MODELS))], float(rng.uniform(8.0, 20.0))
        p = simulate_on_road(setup, damage, road_profile(roughness, 200.0, rng), speed, vehicle=model)
        pieces.append(p.strain)
        shaking.append(p.acceleration)
        truth.append((at, speed, model))
        at += p.strain.shape[1] / rate
    pieces.append(np.zeros((len(GAUGES), int(5 * rate))))
    shaking.append(np.zeros((len(GAUGES), int(5 * rate))))
    strain, acceleration = np.concatenate(pieces, axis=1), np.concatenate(shaking, axis=1)
    acceleration = acceleration + 1e-3 * rng.standard_normal(acceleration.shape)
    return strain + noise * rng.standard_normal(strain.shape), truth, bridge, acceleration
