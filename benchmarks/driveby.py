"""The bridge's first frequency from the crossing truck, over speeds and ISO 8608 road classes.

The default study's bridge (2.007 Hz) and truck with every DOF instrumented (1 % accelerometer
noise), 20 passages per condition on a road each: each passage's estimate from the contact
points' axle residual (:func:`vbishm.features.driveby.axle_residual`), the state's pooled
estimate (the passages' median), and the resolution one crossing allows (v / L). The residual
weighs the bridge's line by 2 |sin(pi f d / v)| (d the axle spacing), blind at f = k v / d: where
f_b d / v lies near a whole number the estimate is pulled away from the bridge's frequency,
whatever the number of passages; at f_b d / v = k + 1/2 the line sits at the weight's peak.

The detectability map over the same speeds and roads: the same passages (same roads, speeds,
masses and noise) over the bridge with a 1 m zone at midspan at 60 %, the largest change of the
default study, and the AUC of their estimates against the healthy ones' (a damaged estimate
below a healthy one counts), the one-crossing detectability of the drive-by frequency.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import yaml

REPO = Path(__file__).resolve().parents[1]
SPEEDS = (5.0, 10.0, 15.0)
CLASSES = ("A", "B")
PASSAGES = 20
TARGET = 0.02
"""The pooled estimate's target at 10 m/s on class A: within 2 % of the FE model's."""
ZONE = (25.0, 1.0, 0.6)
"""The map's damaged state: centre (m), length (m), severity."""


def _setup(speed: float, iso_class: str):
    from snakemake.utils import validate

    from vbishm.simulation import from_config

    cfg = copy.deepcopy(yaml.safe_load((REPO / "config/config.yaml").read_text()))
    cfg["vehicle"]["speed"] = speed
    cfg["roughness"] = {"k": None, "iso_class": iso_class, "per_passage": True}
    cfg["simulation"]["vehicle_channels"] = ["body_bounce", "body_pitch", "front_axle", "rear_axle"]
    cfg["simulation"]["vehicle_noise_ratio"] = 0.01
    validate(cfg, str(REPO / "workflow/schemas/config.schema.yaml"), set_default=True)
    return from_config.passage_setup(cfg)


def _estimate(p, span: float, system, d: float, rate: float) -> float:
    """A passage's first frequency from its contact points' axle residual, Hz."""
    from vbishm.features.driveby import axle_residual, contact_acceleration, first_frequency

    on = p.time <= span / p.speed
    c = contact_acceleration(system, p.vehicle_records.measured, rate, 20.0)
    r = axle_residual(c[0], c[-1], d, p.speed, rate)
    return first_frequency(r[on], rate, (1.2, 3.0)).frequency_hz


def run(passages: int = PASSAGES) -> list[dict]:
    from vbishm.simulation.bridge.girder import DamageZone
    from vbishm.simulation.passage import simulate

    rows = []
    for iso_class in CLASSES:
        for speed in SPEEDS:
            setup = _setup(speed, iso_class)
            system = setup.vehicle.system()
            d = float(system.offsets[0] - system.offsets[-1])
            rate = setup.simulation.sampling_rate

            found, damaged = [], []
            zone = [DamageZone(*ZONE)]
            for i in range(passages):
                p = simulate(setup, study_seed=48, role="baseline", index=i)
                found.append(_estimate(p, setup.bridge.span, system, d, rate))
                q = simulate(setup, zone, study_seed=48, role="baseline", index=i)
                damaged.append(_estimate(q, setup.bridge.span, system, d, rate))
            f_b, f_d = float(p.natural_frequency[0]), float(q.natural_frequency[0])
            healthy_est, damaged_est = np.array(found), np.array(damaged)
            below = (damaged_est[:, None] < healthy_est[None, :]) + 0.5 * (
                damaged_est[:, None] == healthy_est[None, :]
            )
            pooled = float(np.median(found))
            phase = f_b * d / speed
            row = {
                "section": "driveby",
                "case": f"class {iso_class}, {speed:g} m/s: first frequency from the axle residual",
                "fe_hz": f_b,
                "pooled_hz": pooled,
                "pooled_error": pooled / f_b - 1,
                "passage_rms_hz": float(np.sqrt(np.mean((np.array(found) - f_b) ** 2))),
                "resolution_hz": speed / setup.bridge.span,
                "f_d_over_v": phase,
                "residual_weight": float(2 * abs(np.sin(np.pi * phase))),
                "damaged_fe_hz": f_d,
                "damaged_pooled_hz": float(np.median(damaged_est)),
                "auc_zone": float(below.mean()),
            }
            if iso_class == "A" and speed == 10.0:
                ok = abs(pooled / f_b - 1) <= TARGET
                row |= {"target": f"pooled within {TARGET:.0%}", "status": "met" if ok else "missed"}
                if not ok:
                    best = [f_b * d / (k + 0.5) for k in (0, 1)]
                    row["why"] = (
                        f"f_b d / v = {phase:.2f}, near the residual's null at 1 (blind at k v / d): "
                        "its weight 2 |sin(pi f d / v)| falls across the bridge's lobe; at "
                        f"v = f_b d / (k + 1/2) ({best[1]:.1f} or {best[0]:.1f} m/s for this truck) the "
                        "bridge sits at its peak"
                    )
            rows.append(row)
    return rows


if __name__ == "__main__":
    for row in run():
        print(row)
