"""How often the deflection family's 95 % zone intervals hold the truth, end to end on simulated studies.

Each study is the default study's physics with one 1 m zone whose centre (4-46 m), severity
(20 / 40 / 60 %) and nominal speed (7.5-15 m/s) are drawn, on a road of its own, 20 baseline and
10 test passages simulated and fitted as the workflow does (``vbishm.detection.deflection.coverage``). Rows:

- the calibration set (the draws ``detection.zones.model_error`` was set on) with and without
  that term, per severity: what the bootstrap over passages alone covers, and what the term adds;
- an independent validation set (other draws, other roads): the target, 0.90-0.98 for centres
  and extents;
- the same validation draws with a new road for every passage (``roughness.per_passage``): how
  much of the shortfall is the one road;
- the template's own error, noise-free passages under the calibration draws (RMS of the extent).
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

CALIBRATION = 120
VALIDATION = 120
NOISE_FREE = 60
TARGET = (0.90, 0.98)


def _config(per_passage: bool = False) -> dict:
    import copy
    from pathlib import Path

    from vbishm.study.plan import Plan

    cfg = copy.deepcopy(Plan.from_file(Path(__file__).resolve().parents[1] / "config/config.yaml").config)
    cfg["roughness"]["per_passage"] = per_passage
    return cfg


def _rows(label: str, outcomes, per_severity: bool = False) -> list[dict]:
    from vbishm.detection.deflection.coverage import coverage

    rows = []
    groups = [("", outcomes)]
    if per_severity:
        groups += [(f", {s:.0%}", [o for o in outcomes if o.draw.severity == s]) for s in (0.2, 0.4, 0.6)]
    for suffix, group in groups:
        c = coverage(group)
        for what in ("centre", "extent"):
            rows.append(
                {
                    "section": "coverage",
                    "case": f"{label}{suffix}: 95 % {what} intervals holding the truth",
                    "coverage": c[what],
                    "studies": int(c["judged"]),
                    "target": f"{TARGET[0]:.2f}-{TARGET[1]:.2f}" if not suffix else "",
                    "status": ("met" if TARGET[0] <= c[what] <= TARGET[1] else "missed")
                    if not suffix
                    else "",
                }
            )
    return rows


def run(
    calibration: int = CALIBRATION, validation: int = VALIDATION, noise_free: int = NOISE_FREE
) -> list[dict]:
    from vbishm.detection.deflection.coverage import (
        COVERAGE_SEED,
        draws,
        noise_free_error,
        outcome,
        simulate_study,
    )
    from vbishm.detection.deflection.zone_settings import ZoneSettings

    cfg = _config()
    level = float(cfg["detection"]["threshold"]["level"])
    shipped = ZoneSettings.from_config(cfg["detection"])
    plain = replace(shipped, model_error=0.0)
    t = time.perf_counter()
    with_term, without = [], []
    for d in draws(calibration, COVERAGE_SEED):
        study = simulate_study(cfg, d)
        with_term.append(outcome(study, shipped, level))
        without.append(outcome(study, plain, level))
    seconds = (time.perf_counter() - t) / max(calibration, 1)
    rows = _rows("calibration set, bootstrap over passages alone", without, per_severity=True)
    rows += _rows(f"calibration set, with model_error {shipped.model_error:g}", with_term, per_severity=True)
    checked = [outcome(simulate_study(cfg, d), shipped, level) for d in draws(validation, COVERAGE_SEED + 1)]
    rows += _rows("validation set (other draws and roads)", checked, per_severity=True)
    per_passage = _config(per_passage=True)
    roads = [
        outcome(simulate_study(per_passage, d), plain, level) for d in draws(validation, COVERAGE_SEED + 1)
    ]
    rows += _rows("validation draws, a new road per passage, bootstrap alone", roads)
    errors = np.array([noise_free_error(cfg, d) for d in draws(noise_free, COVERAGE_SEED)])
    rows.append(
        {
            "section": "coverage",
            "case": "the template's own error, noise-free passages (RMS of the extent)",
            "relative": float(np.sqrt(np.nanmean(errors[:, 1] ** 2))),
            "centre_rms_m": float(np.sqrt(np.nanmean(errors[:, 0] ** 2))),
            "draws": noise_free,
        }
    )
    rows.append({"section": "coverage", "case": "one simulated study, 30 passages and its fit", "s": seconds})
    return rows


if __name__ == "__main__":
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "workflow"))
    for row in run():
        print(row)
