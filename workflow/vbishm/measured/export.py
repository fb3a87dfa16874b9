"""Write a simulated study's passages as a monitoring system would: CSV records and a manifest.

    python -m vbishm.measured.export results/smoke examples/smoke-measured \\
        --config config/smoke.yaml --monitor healthy/0:1 D1/0.4

Each passage becomes ``records/<nnnn>.csv``: a time column (s) and one column
per channel (``acc_<x>`` in m s-2, ``disp_<x>`` in mm), written with 17
significant digits, so that every double reads back to the same bits (mm are
exact only up to the conversion's rounding: use ``--displacement-units m`` for
bit-equal displacements). ``manifest.csv`` lists every record with its state,
role, order and speed (and the deck's measured temperature, where the study simulated the
weather); states given with ``--monitor`` become ``unknown``
records (``STATE:N``: the last N of the state's test records), appended after
the others in the order given, as a monitoring campaign would see damage
appear. ``config.yaml`` is the measured study of these records, with the
simulated study's bridge, vehicle, features and detection.
"""

from __future__ import annotations

import argparse
import csv
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from vbishm.states import HEALTHY

DIGITS = 17
"""Significant digits that make any double round-trip through text."""


def _passages(results: Path) -> list[tuple[str, str, str, str, Path]]:
    """(case, severity label, role, label, path) of a plain study's passages, in a fixed order."""
    out = []
    for path in sorted((results / "passages" / "nominal").glob("*/*/*/*.nc")):
        case, severity, role = path.parts[-4:-1]
        out.append((case, severity, role, path.stem, path))
    # baseline first, then the healthy test set, then the damaged states: a campaign's history
    rank = {"baseline": 0, "test": 1}
    return sorted(out, key=lambda p: (rank[p[2]], p[0] != HEALTHY, p[0], p[1], p[3]))


def _monitored(spec: Sequence[str], passages) -> list[tuple]:
    chosen = []
    for item in spec:
        state, _, count = item.partition(":")
        case, _, severity = state.partition("/")
        tests = [p for p in passages if p[:3] == (case, severity or "0", "test")]
        if not tests:
            raise SystemExit(f"--monitor {item}: no test passages of state {state}")
        chosen += tests[-int(count) :] if count else tests
    return chosen


def _channels(sensor_x, displacement_units: str) -> list[dict]:
    """The exported study's channel declaration: ``acc_<x>`` (m s-2), then ``disp_<x>``."""
    quantities = (("acc", "acceleration", "m s-2"), ("disp", "displacement", displacement_units))
    return [
        {"column": f"{prefix}_{x:g}", "x": float(x), "quantity": quantity, "units": unit}
        for prefix, quantity, unit in quantities
        for x in sensor_x
    ]


def write_record(path: Path, time: np.ndarray, columns: dict[str, np.ndarray]) -> None:
    """One record as CSV: ``time`` and each column, every value with :data:`DIGITS` digits."""
    names = ["time", *columns]
    table = np.column_stack([time, *columns.values()])
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(path, table, delimiter=",", header=",".join(names), comments="", fmt=f"%.{DIGITS}g")


def export(
    results: Path, out: Path, cfg: dict, monitor: Sequence[str] = (), displacement_units: str = "mm"
) -> Path:
    """Export ``results`` (a plain simulated study) to ``out``; returns the manifest's path."""
    import yaml

    from vbishm.features.deflection import DeflectionSpec, measured_speed
    from vbishm.files import passage_file
    from vbishm.measured.units import factor

    spec = DeflectionSpec.from_config(cfg.get("features", {}).get("deflection", {}))

    if cfg.get("keep_records") is False:
        raise SystemExit(
            f"{results}: the study drops its records once fitted (keep_records: false); run it "
            "with keep_records: true to export them"
        )
    passages = _passages(results)
    if not passages:
        raise SystemExit(f"{results}: no passages under passages/nominal (run the simulated study first)")
    unknown = _monitored(monitor, passages)
    ordered = [p for p in passages if p not in unknown] + unknown
    # the factor that takes each quantity from the passage file's SI unit to the exported one
    scale = {"acceleration": 1.0, "displacement": 1 / factor("displacement", displacement_units)}
    rows, channels = [], None
    for i, (case, severity, role, label, path) in enumerate(ordered):
        p = passage_file.read_passage(path, ("acceleration", "displacement"))
        channels = channels or _channels(p["sensor_x"], displacement_units)
        sensor = {float(xi): k for k, xi in enumerate(p["sensor_x"])}
        columns = {c["column"]: p[c["quantity"]][sensor[c["x"]]] * scale[c["quantity"]] for c in channels}
        name = f"records/{i:04d}.csv"
        write_record(out / name, p["time"], columns)
        state = (
            "unknown"
            if (case, severity, role, label, path) in unknown
            else (HEALTHY if case == HEALTHY else f"{case}/{severity}")
        )
        # what the simulated study's deflection family measured of the passage
        speed = measured_speed(p["attrs"], spec)
        row = {"file": name, "state": state, "role": role, "order": i, "speed": repr(speed), "weight": ""}
        if "passage_temperature_measured" in p["attrs"]:
            row["temperature"] = repr(float(p["attrs"]["passage_temperature_measured"]))
        if "passage_axle_loads" in p["attrs"]:
            row.update(_weighed(p["attrs"], spec, path))
        rows.append(row)
    with open(out / "manifest.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    keep = ("bridge", "vehicle", "damage", "features", "detection", "plots")
    study = {
        "study": f"{cfg['study']}-measured",
        "source": "measured",
        "measured": {"manifest": str(out / "manifest.csv"), "time_column": "time", "channels": channels},
        **{k: cfg[k] for k in keep if k in cfg},
        "observations": {"seed": cfg.get("observations", {}).get("seed", 0)},
    }
    (out / "config.yaml").write_text(yaml.safe_dump(study, sort_keys=False))
    return out / "manifest.csv"


def _weighed(attrs: dict, spec, path) -> dict[str, str]:
    """A fleet passage's weigh-in-motion columns: what the simulated study's deflection family
    measured of it (its speed and axle-load errors), the loads in kN."""
    from vbishm.features.deflection import measured_axles, measured_speed

    if int(attrs.get("passage_vehicles", 1)) > 1:
        # a manifest row is one vehicle: the other's axles would be lost, and its conditioning wrong
        raise ValueError(
            f"{path}: other vehicles shared the bridge in this passage (traffic.flow), and a manifest "
            "has no columns for them; export a study without traffic.flow"
        )
    offsets, loads = measured_axles(attrs, spec, measured_speed(attrs, spec))
    return {
        "vehicle_class": str(attrs["passage_vehicle_class"]),
        "axle_spacings": " ".join(repr(float(s)) for s in -np.diff(offsets)),
        "axle_loads": " ".join(repr(w / 1e3) for w in loads),
    }


def main(argv: Sequence[str] | None = None) -> None:
    import yaml

    ap = argparse.ArgumentParser(
        prog="python -m vbishm.measured.export", description=__doc__.split("\n\n")[0]
    )
    ap.add_argument("results", type=Path, help="results/<study> of a plain simulated study")
    ap.add_argument("out", type=Path, help="folder for records/, manifest.csv and config.yaml")
    ap.add_argument("--config", type=Path, required=True, help="the simulated study's config file")
    ap.add_argument(
        "--monitor", nargs="*", default=[], metavar="STATE[:N]", help="test records to write as unknown"
    )
    ap.add_argument("--displacement-units", default="mm", choices=["m", "mm"])
    args = ap.parse_args(argv)
    cfg = yaml.safe_load(args.config.read_text())
    manifest = export(args.results, args.out, cfg, args.monitor, args.displacement_units)
    study = args.out / "config.yaml"
    print(f"wrote {manifest} and {study}: snakemake -j2 --configfile {study}")


if __name__ == "__main__":
    main()
