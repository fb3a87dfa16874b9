"""Write a simulated study's passages as a logger records them: continuous files, and the study.

    python -m vbishm.measured.logger_export results/strain data/logger --config config/strain.yaml \\
        --states healthy D1/0.4 D1/0.6

Each state's passages of each role become one continuous record, ``logger/<state>_<role>.csv``:
the passages in order, each from its front axle's arrival to its rear axle's exit, 4 to 12 s of
quiet between them (each gauge's and accelerometer's noise, at the study's noise ratios of the
passages' RMS), written as a monitoring system's logger exports it: an ISO 8601 timestamp column
``Time (-)`` (100 Hz from 2022-11-04 08:00 plus an hour per file), accelerations in g and strains
in µm/m with their units in brackets in the header, a deck thermometer the study does not use
(``T1 [°C]``), semicolons, CRLF and Windows-1252. ``config.yaml`` beside them is the measured
study of their crossings (the gauges' declaration, the thermometer ignored, the simulated
study's bridge, vehicle, features and detection, and the exported states' cases; the
deflection family off, as a logger of strain gauges and accelerometers records no deflection).
``docs/measured.md`` runs it.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from datetime import datetime, timedelta
from pathlib import Path

import numpy as np

from vbishm.constants import GRAVITY
from vbishm.states import HEALTHY

START = datetime(2022, 11, 4, 8, 0, 0)
"""The first file's first sample."""
GAPS = (4.0, 12.0)
"""Seconds of quiet between crossings, drawn uniformly."""


def export_logger(results: Path, out: Path, cfg: dict, states: Sequence[str] = ()) -> list[Path]:
    """The continuous records of ``results`` (a plain simulated study with strain gauges) in
    ``out/logger``, and ``out/config.yaml``; returns the records' paths.

    Parameters
    ----------
    results, out : Path
        The simulated study's results, and where the logger's files go.
    cfg : dict
        The simulated study's config.
    states : sequence of str
        The states exported (``healthy``, ``D1/0.4``); all where empty. The measured study
        declares their cases.
    """
    import yaml

    from vbishm.files import passage_file

    sim = cfg.get("simulation", {})
    if sim.get("strain_gauge_depth") is None:
        raise SystemExit(f"{results}: a logger export needs strain gauges (simulation.strain_gauge_depth)")
    groups = _groups(results, states)
    rng = np.random.default_rng(np.random.SeedSequence([int(cfg["observations"]["seed"]), 8608]))
    written = []
    for hour, ((state, role), paths) in enumerate(groups.items()):
        records = [passage_file.read_passage(p, ("acceleration", "strain")) for p in paths]
        x, rate = records[0]["sensor_x"], 1.0 / float(np.diff(records[0]["time"][:2])[0])
        name = out / "logger" / f"{state.replace('/', '-')}_{role}.csv"
        _write(name, START + timedelta(hours=hour), rate, x, _day(records, sim, rate, rng))
        written.append(name)
    study = _study(cfg, out, x, {s.split("/")[0] for s, _ in groups})
    (out / "config.yaml").write_text(yaml.safe_dump(study, sort_keys=False, allow_unicode=True))
    return written


def _groups(results: Path, states: Sequence[str]) -> dict[tuple[str, str], list[Path]]:
    """The passages of each (state, role), in the export's order; only ``states`` where given."""
    from vbishm.measured.export import _passages

    groups: dict[tuple[str, str], list[Path]] = {}
    for case, severity, role, _, path in _passages(results):
        state = HEALTHY if case == HEALTHY else f"{case}/{severity}"
        if not states or state in states:
            groups.setdefault((state, role), []).append(path)
    missing = sorted(set(states) - {s for s, _ in groups})
    if missing:
        raise SystemExit(f"--states {missing}: no passages of these states in {results}")
    return groups


def _day(records: list[dict], sim: dict, rate: float, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """The passages one after another, quiet between them: each channel's noise at the study's
    ratio of the passages' mean RMS."""
    quantities = ("acceleration", "strain")
    noise = {q: np.mean([np.sqrt(np.mean(r[q] ** 2, axis=1)) for r in records], axis=0) for q in quantities}
    ratio = {
        "acceleration": float(sim.get("noise_ratio", 0.0)),
        "strain": float(sim.get("strain_noise_ratio", 0.02)),
    }
    pieces: dict[str, list[np.ndarray]] = {q: [] for q in quantities}
    for r in [*records, None]:
        quiet = int(rng.uniform(*GAPS) * rate)
        for q in quantities:
            pieces[q].append(ratio[q] * noise[q][:, None] * rng.standard_normal((noise[q].size, quiet)))
            if r is not None:
                pieces[q].append(r[q])
    return {q: np.concatenate(v, axis=1) for q, v in pieces.items()}


def _study(cfg: dict, out: Path, x: np.ndarray, exported: set[str]) -> dict:
    """The measured study of the crossings: the gauges' declaration and the simulated study's
    bridge, vehicle, features (the deflection family off), detection and the exported cases."""
    damage = cfg.get("damage", {})
    cases = {c: v for c, v in (damage.get("cases") or {}).items() if c in exported}
    channels = [{"column": f"A{v:g}", "x": float(v), "quantity": "acceleration"} for v in x]
    channels += [{"column": f"SG{v:g}", "x": float(v), "quantity": "strain"} for v in x]
    return {
        "study": f"{cfg['study']}-logger",
        "source": "measured",
        "measured": {
            "manifest": str(out / "crossings" / "manifest.csv"),
            "time_column": "Time (-)",
            "ignore": ["T1 [°C]"],
            "channels": channels,
        },
        **{k: cfg[k] for k in ("bridge", "vehicle", "detection", "plots") if k in cfg},
        # the cases of the states exported (the split labels each file's crossings with one)
        "damage": {"length": damage.get("length", 1.0), "cases": cases},
        "features": {**cfg.get("features", {}), "deflection": {"enabled": False}},
        "observations": {"seed": cfg.get("observations", {}).get("seed", 0)},
    }


def _write(path: Path, start: datetime, rate: float, x: np.ndarray, day: dict) -> None:
    """One logger file: timestamps, A<x> [g], SG<x> [µm/m], T1 [°C]; semicolons, CRLF, Windows-1252."""
    head = ["Time (-)", *(f"A{v:g} [g]" for v in x), *(f"SG{v:g} [µm/m]" for v in x), "T1 [°C]"]
    values = np.vstack([day["acceleration"] / GRAVITY, 1e6 * day["strain"]])
    lines = [";".join(head)]
    for k in range(values.shape[1]):
        t = (start + timedelta(microseconds=round(1e6 * k / rate))).isoformat(
            sep=" ", timespec="milliseconds"
        )
        lines.append(";".join([t, *(f"{v:.9g}" for v in values[:, k]), "12.5"]))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(("\r\n".join(lines) + "\r\n").encode("cp1252"))


def main(argv: Sequence[str] | None = None) -> None:
    import yaml

    ap = argparse.ArgumentParser(
        prog="python -m vbishm.measured.logger_export", description=__doc__.split("\n\n")[0]
    )
    ap.add_argument(
        "results", type=Path, help="results/<study> of a plain simulated study with strain gauges"
    )
    ap.add_argument("out", type=Path, help="folder for logger/ and config.yaml")
    ap.add_argument("--config", type=Path, required=True, help="the simulated study's config file")
    ap.add_argument("--states", nargs="*", default=[], metavar="STATE", help="healthy, D1/0.4 ... (all)")
    args = ap.parse_args(argv)
    written = export_logger(args.results, args.out, yaml.safe_load(args.config.read_text()), args.states)
    for path in written:
        print(f"wrote {path}")
    print(f"wrote {args.out / 'config.yaml'}")


if __name__ == "__main__":
    main()
