"""What the measured-record tests share: AR records, a campaign of CSV files, its manifest."""

import csv
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.signal import lfilter

from vbishm.measured.export import write_record

RATE = 100.0


SENSORS = (12.5, 25.0, 37.5)


CHANNELS = [{"column": f"a{x:g}", "x": x, "quantity": "acceleration", "units": "m s-2"} for x in SENSORS]


def ar_record(rng, phi, n=300):
    """Three sensors of AR(1) 'acceleration', m s-2: a stand-in for a measured passage."""
    return 0.01 * lfilter([1.0], [1.0, -phi], rng.standard_normal((len(SENSORS), n)), axis=1)


def write_csv(path: Path, values: np.ndarray, rate: float = RATE, names=None) -> None:
    names = names or [c["column"] for c in CHANNELS]
    time = np.arange(values.shape[1]) / rate
    write_record(path, time, dict(zip(names, values, strict=True)))


CAMPAIGN = (
    [("healthy", "baseline", 0.3)] * 8
    + [("healthy", "test", 0.3)] * 4
    + [("D1/0.3", "test", 0.6)] * 3
    + [("unknown", "test", 0.3)] * 6
    + [("unknown", "test", 0.6)] * 6
)


FAST = len(CAMPAIGN)  # the index of the record the speed rule excludes


def write_campaign(folder: Path, seed: int = 3) -> Path:
    rng = np.random.default_rng(seed)
    rows = []
    for i, (state, role, phi) in enumerate([*CAMPAIGN, ("healthy", "test", 0.3)]):
        name = f"records/{i:03d}.csv"
        write_csv(folder / name, ar_record(rng, phi))
        speed = 40.0 if i == FAST else 24.0 + 0.1 * i
        rows.append(
            {"file": name, "state": state, "role": role, "order": f"2026-03-01T08:{i:02d}:00", "speed": speed}
        )
    manifest_path = folder / "manifest.csv"
    with open(manifest_path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=["file", "state", "role", "order", "speed", "weight"])
        writer.writeheader()
        writer.writerows(rows)
    return manifest_path


def measured_config(manifest_path: str = "data/manifest.csv") -> dict:
    return {
        "study": "field",
        "source": "measured",
        "measured": {"manifest": manifest_path, "channels": CHANNELS, "select": {"speed": [0.0, 30.0]}},
        "damage": {"cases": {"D1": 25.0}},
        "features": {
            "arima": {"order": [1, 0, 1]},
            "order_selection": {"records": 1, "max_p": 1, "max_q": 1, "d": [0]},
            "deflection": {"enabled": False},
        },
        "detection": {"existence_sensor": 25.0},
        "plots": {"dpi": 60, "width": 4.0, "height": 3.0},
    }


def section(folder: Path, **changes) -> dict:
    return {"manifest": str(folder / "manifest.csv"), "channels": CHANNELS, **changes}


def break_campaign(folder: Path, case: str) -> tuple[int, str]:
    """Spoil one record (or the manifest) of a written campaign; returns (row, file) to be named."""
    rows = list(csv.DictReader(open(folder / "manifest.csv")))
    k = 5  # the sixth record: line 7 of the manifest
    target = folder / rows[k]["file"]
    values = ar_record(np.random.default_rng(9), 0.3)
    if case == "missing file":
        target.unlink()
    elif case == "unequal sampling rates":
        write_csv(target, values, rate=50.0)
    elif case == "too short":
        write_csv(target, values[:, :4])
    elif case == "NaN":
        values[1, 17] = np.nan
        write_csv(target, values)
    elif case == "overflow":  # a logger's overflow: finite, and beyond what a passage file may hold
        values[0, 17] = 1e300
        write_csv(target, values)
    elif case == "gap":
        time = np.arange(values.shape[1]) / RATE
        time[100:] += 0.5
        write_record(target, time, dict(zip([c["column"] for c in CHANNELS], values, strict=True)))
    elif case == "sensor count":
        write_csv(target, np.vstack([values, values[:1]]), names=[*(c["column"] for c in CHANNELS), "a50"])
    elif case == "duplicate row":
        rows[k + 1]["file"] = rows[k]["file"]
        with open(folder / "manifest.csv", "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
        return k + 3, rows[k]["file"]
    return k + 2, rows[k]["file"]


CASES = {
    "missing file": "does not exist",
    "unequal sampling rates": "unequal sampling rates",
    "too short": "too short",
    "NaN": "NaN",
    "overflow": "1e+300 m s-2 at sample 17",
    "gap": "gap",
    "sensor count": "not declared",
    "duplicate row": "duplicate row",
}


workflow = pytest.mark.workflow


def append_record(wd: Path, state: str, order: str, at: int | None = None) -> None:
    rng = np.random.default_rng(11)
    name = f"records/new-{state.replace('/', '-')}.csv"
    write_csv(wd / "data" / name, ar_record(rng, 0.3))
    lines = (wd / "data/manifest.csv").read_text().splitlines()
    row = f"{name},{state},test,{order},25.0,"
    lines.insert(len(lines) if at is None else at, row)
    (wd / "data/manifest.csv").write_text("\n".join(lines) + "\n")


def bad_workdir(tmp_path: Path, case: str) -> tuple[Path, int, str]:
    from helpers.workflow import make_workdir

    wd = make_workdir(tmp_path / "bad", measured_config())
    write_campaign(wd / "data")
    row, file = break_campaign(wd / "data", case)
    return wd, row, file


def rewrite_manifest(folder: Path, change) -> list[dict]:
    """The campaign's manifest with ``change(i, row)`` applied to every row; returns the rows."""
    rows = list(csv.DictReader(open(folder / "manifest.csv")))
    for i, r in enumerate(rows):
        change(i, r)
    with open(folder / "manifest.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return rows


def add_temperatures(folder: Path, values=None) -> list[float]:
    """A temperature column on the campaign's manifest; returns the temperatures written."""
    rows = rewrite_manifest(
        folder, lambda i, r: r.update(temperature=values[i] if values else round(-4.0 + 0.9 * i, 2))
    )
    return [r["temperature"] for r in rows]


def run_exported(wd: Path) -> None:
    """Run the measured study that the export wrote to ``wd/exported`` (its manifest relative to ``wd``)."""
    from helpers.workflow import snakemake

    study = yaml.safe_load((wd / "exported/config.yaml").read_text())
    study["measured"]["manifest"] = "exported/manifest.csv"
    (wd / "exported/config.yaml").write_text(yaml.safe_dump(study))
    snakemake(wd, "-j2", "detection", "--configfile", "exported/config.yaml")


def add_axles(folder: Path, spacings=None, loads=None) -> None:
    """Weigh-in-motion columns on the campaign's manifest: alternately a half car and a
    five-axle truck, or the given (text) lists."""

    def axles(i: int, r: dict) -> None:
        r["vehicle_class"] = "five_axle" if i % 2 else "two_axle"
        r["axle_spacings"] = spacings[i] if spacings else ("3.0 7.6 1.1 1.1" if i % 2 else "4.27")
        r["axle_loads"] = loads[i] if loads else ("55; 105; 78; 77; 76" if i % 2 else f"{36 + i}; 142")

    rewrite_manifest(folder, axles)
