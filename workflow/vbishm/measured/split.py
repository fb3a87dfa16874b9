"""``python -m vbishm.measured.split``: continuous logger records cut into one record per vehicle crossing.

    python -m vbishm.measured.split config/bridge.yaml logger/2022-11-04.csv --out records/

Reads each record as the study's ``measured`` section declares it (its channels, units, time
column and encoding), finds the vehicle crossings in it (:mod:`vbishm.measured.crossings.events`: a
trigger on the strain gauges' quasi-static part, each crossing's speed, entry time and axles
by Moses' algorithm through the study's bridge, each crossing fitted as one of the study's
vehicle classes, :func:`vbishm.measured.crossings.axle_classes.study_classes`, unless
``--unknown-axles``), and writes each crossing as a record from the
front axle's arrival at the bridge (time 0, seconds, under the declared time column) until
``measured.events.post`` seconds after the rear axle's exit, its columns as the declaration
names them (the ignored ones too), and a manifest (``manifest.csv`` in ``--out``)
with one row per crossing: its file, ``state``/``role`` as given, its start as ``order`` (ISO
8601 where the record's time column has timestamps) and its speed; the study then runs on
that manifest. A manifest already in ``--out`` keeps its rows (a day of baseline, then the
monitored days), but those of the crossings written again. A record with no crossing is named
and left out; a vehicle from the far end is named and left out too (a passage's time 0 is its
front axle at the first support).

    python -m vbishm.measured.split config/bridge.yaml logger/2022-11-04.csv --out ambient/ --windows 60

cuts the records into consecutive fixed windows instead (:func:`windows`), for ambient-vibration
features: each window from time 0, its start as ``order`` and no speed, those a crossing
overlaps left out where the study declares strain gauges.
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any

import numpy as np

from vbishm.errors import ParameterError, StudyError


def split(
    cfg: dict[str, Any],
    record: Path,
    out: Path,
    state: str = "unknown",
    role: str = "test",
    classes: Sequence | None = None,
) -> list[dict]:
    """The manifest rows of one record's crossings, their records written to ``out``.

    Parameters
    ----------
    cfg : dict
        The study's config (its schema's defaults filled in): ``measured`` and ``bridge``.
    record : Path
        A continuous record.
    out : Path
        Where the crossings' records go.
    state, role : str
        Their manifest's ``state`` and ``role``.
    classes : sequence of AxleClass, optional
        The vehicle classes the crossings are fitted as
        (:func:`vbishm.measured.crossings.axle_classes.study_classes` of ``cfg`` where None; empty:
        each crossing's axles are found unknown).
    """
    from vbishm.measured.crossings.axle_classes import study_classes
    from vbishm.measured.crossings.events import identify
    from vbishm.simulation.bridge.modes import modal_analysis
    from vbishm.simulation.bridge.statics import moment_lines

    r = _read(cfg, record)
    s, raw, time, rate, unit, bridge = r.spec, r.raw, r.time, r.rate, r.unit, r.bridge
    gauges = _gauges(s)
    strain = np.stack([r.si[c] for c in gauges])
    spec, events = _events(cfg, strain, rate)
    modes = modal_analysis(bridge)
    x = np.array([c.x for c in gauges])
    lines, shapes = moment_lines(bridge, x), modes.shape(x, derivative=2)
    classes = study_classes(cfg) if classes is None else tuple(classes)
    rows = []
    for k, e in enumerate(events):
        window = slice(e.first, e.last + 1)
        c = identify(
            strain[:, window], time[window], time[e.rise], lines, shapes, modes.frequencies, spec, classes
        )
        at = f"{record.name} at {time[e.rise]:.2f} s"
        if c.speed < 0:
            print(f"{at}: a vehicle from the far end, left out (a passage starts at the first support)")
            continue
        exit_time = c.entry_time + (bridge.span + c.axle_offsets[-1]) / c.speed + spec.post
        # from the last sample before the entry, so that time 0 lies inside the record
        keep = (time > c.entry_time - 1.0 / rate) & (time <= exit_time)
        name = f"{record.stem}_{k:04d}.csv"
        _write(out / name, s.time_column, time[keep] - c.entry_time, *_columns(raw, s, unit, keep))
        order = _order(raw.start, time, c.entry_time)
        rows.append({"file": name, "state": state, "role": role, "order": order, "speed": f"{c.speed:.4g}"})
        kind = f"{c.vehicle_class}, {c.axles} axle(s)" if c.vehicle_class else f"{c.axles} axle group(s)"
        print(f"{at}: {name}, {c.speed:.2f} m/s, {kind} at {np.round(c.axle_offsets, 2).tolist()} m")
    if not rows:
        print(f"{record.name}: no crossing found, left out")
    return rows


def windows(
    cfg: dict[str, Any], record: Path, out: Path, seconds: float, state: str = "unknown", role: str = "test"
) -> list[dict]:
    """The manifest rows of one record's fixed windows, their records written to ``out``: for
    ambient-vibration features, consecutive windows of ``seconds`` from the record's start (a
    shorter rest is left out), each with its start as ``order`` and no speed. Where the study
    declares strain gauges, a window that a vehicle crossing overlaps (an event of
    :func:`vbishm.measured.crossings.events.find_events`, with its pre- and post-window) is named
    and left out: what a vehicle does is not ambient.

    Parameters
    ----------
    cfg : dict
        The study's config (its schema's defaults filled in): ``measured`` and ``bridge``.
    record : Path
        A continuous record.
    out : Path
        Where the windows' records go.
    seconds : float
        Each window's length, s.
    state, role : str
        Their manifest's ``state`` and ``role``.
    """
    r = _read(cfg, record)
    n = int(round(seconds * r.rate))
    if n < 2:
        raise ParameterError("--windows", seconds, f"at least two samples long ({2 / r.rate:g} s)")
    gauges = [c for c in r.spec.channels if c.quantity == "strain"]
    busy = np.zeros(r.time.size, bool)
    if gauges:
        for e in _events(cfg, np.stack([r.si[c] for c in gauges]), r.rate)[1]:
            busy[e.first : e.last + 1] = True
    rows, left = [], 0
    for k in range(r.time.size // n):
        keep = slice(k * n, (k + 1) * n)
        if busy[keep].any():
            left += 1
            continue
        name = f"{record.stem}_w{k:04d}.csv"
        t = r.time[keep]
        _write(out / name, r.spec.time_column, t - t[0], *_columns(r.raw, r.spec, r.unit, keep))
        rows.append({"file": name, "state": state, "role": role, "order": _order(r.raw.start, r.time, t[0]),
                     "speed": ""})  # fmt: skip
    rest = r.time.size % n
    print(
        f"{record.name}: {len(rows)} window(s) of {seconds:g} s"
        + (f"; {left} with a vehicle crossing, left out" if left else "")
        + (f"; the last {rest / r.rate:g} s, shorter than a window, left out" if rest else "")
        + ("" if gauges else " (no strain gauge declared: windows with traffic are not told apart)")
    )
    return rows


@dataclass(frozen=True, eq=False)
class _Record:
    """A continuous record read and checked as the ingest checks a record."""

    spec: Any
    raw: Any
    si: dict
    time: np.ndarray
    rate: float
    unit: dict
    bridge: Any


def _read(cfg: dict[str, Any], record: Path) -> _Record:
    """The record read as the study's ``measured`` section declares it, with the ingest's checks
    (declared and ignored columns, units, finite values in range, the rate)."""
    from vbishm.measured import declaration
    from vbishm.measured.checks import check_record, unit_of
    from vbishm.measured.readers import read
    from vbishm.simulation.from_config import bridge as bridge_of

    s = declaration.spec(cfg["measured"])
    bridge = bridge_of(cfg)
    raw = read(record, s.time_column, s.encoding)
    si, checked = check_record(raw, s, 2, bridge.span)
    rate = checked.sampling_rate
    time = raw.time if raw.time is not None else np.arange(checked.samples) / rate
    return _Record(s, raw, si, time, rate, {c: unit_of(c, raw) for c in s.channels}, bridge)


def _events(cfg: dict[str, Any], strain: np.ndarray, rate: float) -> tuple[Any, list]:
    """The study's event settings (``measured.events``) and the record's events, triggered on the
    gauge whose strain (gauge, time) spreads the most."""
    from vbishm.measured.crossings.events import EventSpec, find_events

    spec = EventSpec(**(cfg["measured"].get("events") or {}))
    return spec, find_events(strain[int(np.argmax(np.std(strain, axis=1)))], rate, spec)


def _gauges(s) -> list:
    """The declaration's strain channels by position; refused with fewer than two positions."""
    gauges = sorted((c for c in s.channels if c.quantity == "strain"), key=lambda c: c.x)
    if len({c.x for c in gauges}) < 2:
        raise ParameterError(
            "measured.channels",
            [c.column for c in gauges],
            "strain gauges at two positions at least (a speed)",
        )
    return gauges


def _columns(raw, s, unit: dict, keep: np.ndarray | slice) -> tuple[dict, dict]:
    """A crossing's columns and their units: every declared one, and the ignored ones (the
    declaration reads the crossing as it read the day)."""
    from vbishm.measured.readers import header_unit

    columns = {ch.column: raw.columns[ch.column][keep] for ch in s.channels}
    ignored = [header_unit(n)[0] for n in s.ignore]
    columns |= {n: raw.columns[n][keep] for n in ignored if n in raw.columns}
    units_of = {ch.column: unit[ch] for ch in s.channels} | {n: raw.units.get(n) for n in ignored}
    return columns, units_of


def _order(start: str | None, time: np.ndarray, entry: float) -> str:
    """A crossing's ``order``: the ISO 8601 time of its entry where the record has timestamps."""
    if start is None:
        return f"{entry:.3f}"
    return (datetime.fromisoformat(start) + timedelta(seconds=float(entry - time[0]))).isoformat(
        timespec="milliseconds"
    )


def _write(path: Path, time_column: str | None, time: np.ndarray, columns: dict, unit: dict) -> None:
    """A crossing's record: its time in seconds under the declaration's time column (none where it
    declares none) and each declared column with its unit in the header."""
    head = [f"{c} [{unit[c]}]" if unit.get(c) else c for c in columns]
    body = np.column_stack([*columns.values()])
    if time_column is not None:
        head, body = [time_column, *head], np.column_stack([time, body])
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(head)
        w.writerows([repr(float(v)) for v in row] for row in body)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m vbishm.measured.split", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("config", help="the study's config file (its measured section declares the channels)")
    parser.add_argument("records", nargs="+", type=Path, help="continuous records")
    parser.add_argument(
        "--out", type=Path, required=True, help="the folder of the crossings and their manifest"
    )
    parser.add_argument("--state", default="unknown", help="the crossings' state (manifest)")
    parser.add_argument("--role", default="test", help="their role (manifest)")
    parser.add_argument(
        "--windows",
        type=float,
        metavar="SECONDS",
        help="cut the records into fixed windows of this length for ambient-vibration features, "
        "not into crossings (windows a crossing overlaps are left out where strain gauges see it)",
    )
    parser.add_argument(
        "--unknown-axles",
        action="store_true",
        help="find each crossing's axles unknown, not as one of the study's vehicle classes "
        "(its traffic's classes, or its vehicle)",
    )
    args = parser.parse_args(argv)
    import yaml

    from vbishm.study.checks.config_file import check_schema, prepare_config
    from vbishm.study.plan import SCHEMA

    try:
        cfg = yaml.safe_load(Path(args.config).read_text())
        prepare_config(cfg)
        check_schema(cfg, str(SCHEMA))
        args.out.mkdir(parents=True, exist_ok=True)
        classes = () if args.unknown_axles else None

        def cut(r: Path) -> list[dict]:
            if args.windows is not None:
                return windows(cfg, r, args.out, args.windows, args.state, args.role)
            return split(cfg, r, args.out, args.state, args.role, classes)

        rows = [row for r in args.records for row in cut(r)]
    except (ParameterError, StudyError, OSError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    manifest = args.out / "manifest.csv"
    # a manifest already there keeps its rows but those of the crossings written again
    fresh = {r["file"] for r in rows}
    kept = [r for r in csv.DictReader(open(manifest))] if manifest.is_file() else []
    with open(manifest, "w", newline="") as f:
        w = csv.DictWriter(f, ["file", "state", "role", "order", "speed"])
        w.writeheader()
        w.writerows([r for r in kept if r["file"] not in fresh] + rows)
    what = "window(s)" if args.windows is not None else "crossing(s)"
    print(f"{len(rows)} {what} of {len(args.records)} record(s): {args.out / 'manifest.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
