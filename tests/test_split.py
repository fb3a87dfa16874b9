"""``python -m vbishm.measured.split`` as a user runs it: a logger's continuous export (timestamps, units in
brackets, an extra channel, Windows-1252) cut into crossings and a manifest the study reads."""

import csv
import subprocess
import sys
from datetime import datetime, timedelta

import numpy as np
import yaml
from helpers.continuous_record import GAUGES, continuous_record

from vbishm.measured import declaration, ingest

START = datetime(2022, 11, 4, 8, 36, 24, 897000)


def _logger_export(path, strain, acceleration, rate=100.0):
    """The record as a logger writes it: ISO timestamps, accelerations in g and strains in µm/m
    (units in brackets), a temperature channel, semicolons, Windows-1252, CRLF."""
    head = ["Time (-)"] + [f"A{x:g} [g]" for x in GAUGES] + [f"SG{x:g} [µm/m]" for x in GAUGES] + ["T1 [°C]"]
    lines = [";".join(head)]
    for k in range(strain.shape[1]):
        t = (START + timedelta(microseconds=round(1e6 * k / rate))).isoformat(
            sep=" ", timespec="milliseconds"
        )
        cells = [f"{a / 9.80665:.8g}" for a in acceleration[:, k]] + [f"{1e6 * e:.6g}" for e in strain[:, k]]
        lines.append(";".join([t, *cells, "12.5"]))
    path.write_bytes(("\r\n".join(lines) + "\r\n").encode("cp1252"))


def _config(folder):
    channels = [{"column": f"A{x:g}", "x": x, "quantity": "acceleration"} for x in GAUGES]
    channels += [{"column": f"SG{x:g}", "x": x, "quantity": "strain"} for x in GAUGES]
    cfg = {
        "study": "logger",
        "source": "measured",
        "bridge": {"span": 50.0, "flexural_rigidity": 6.96e10, "mass_per_length": 6818.5, "n_modes": 4},
        "measured": {"manifest": str(folder / "crossings" / "manifest.csv"), "channels": channels,
                     "time_column": "Time (-)", "ignore": ["T1 [°C]"]},
    }  # fmt: skip
    path = folder / "logger.yaml"
    path.write_text(yaml.safe_dump(cfg, allow_unicode=True))
    return path, cfg


def _split(config, record, out):
    """``python -m vbishm.measured.split CONFIG RECORD --out OUT``, as a user types it."""
    argv = [sys.executable, "-m", "vbishm.measured.split", str(config), str(record), "--out", str(out)]
    return subprocess.run(argv, capture_output=True, text=True, timeout=600)


def test_a_continuous_logger_export_becomes_one_record_per_crossing(tmp_path):
    strain, truth, _, acceleration = continuous_record(n=6, seed=11)
    _logger_export(tmp_path / "day.csv", strain, acceleration)
    config, cfg = _config(tmp_path)
    run = _split(config, tmp_path / "day.csv", tmp_path / "crossings")
    assert run.returncode == 0, run.stderr
    rows = list(csv.DictReader(open(tmp_path / "crossings" / "manifest.csv")))
    assert len(rows) == len(truth), run.stdout
    s = declaration.spec(cfg["measured"])
    for row, (entry, speed, _) in zip(rows, truth, strict=True):
        assert abs(float(row["speed"]) / speed - 1) < 0.02
        when = datetime.fromisoformat(row["order"])
        assert abs((when - START).total_seconds() - entry) < 0.25
        p, _ = ingest.passage(
            str(tmp_path / "crossings" / row["file"]), s, {**row, "speed": float(row["speed"])}, 50
        )
        # time 0, the front axle's entry, inside the record
        assert -0.01 < p.time[0] <= 0 and np.isfinite(p.strain).all()


def test_a_record_without_crossings_is_named_and_left_out(tmp_path):
    rng = np.random.default_rng(2)
    quiet = 0.1e-6 * rng.standard_normal((len(GAUGES), 3000))
    _logger_export(tmp_path / "night.csv", quiet, 1e-3 * rng.standard_normal(quiet.shape))
    config, _ = _config(tmp_path)
    run = _split(config, tmp_path / "night.csv", tmp_path / "crossings")
    assert run.returncode == 0, run.stderr
    assert "night.csv: no crossing found, left out" in run.stdout
    assert list(csv.DictReader(open(tmp_path / "crossings" / "manifest.csv"))) == []
    assert sorted(p.name for p in (tmp_path / "crossings").iterdir()) == ["manifest.csv"]


def test_the_split_fits_each_crossing_as_one_of_the_studys_classes(tmp_path):
    """A study with config/traffic.yaml's fleet: each crossing's printed class has the true model's
    axle count (5 of 6 at least), and with --unknown-axles the axles are found unknown instead."""
    strain, truth, _, acceleration = continuous_record(n=6, seed=11)
    _logger_export(tmp_path / "day.csv", strain, acceleration)
    config, cfg = _config(tmp_path)
    from helpers.workflow import REPO

    fleet = yaml.safe_load((REPO / "config/traffic.yaml").read_text())["traffic"]
    cfg["traffic"] = {"speed": fleet["speed"], "classes": fleet["classes"]}
    config.write_text(yaml.safe_dump(cfg, allow_unicode=True))
    run = _split(config, tmp_path / "day.csv", tmp_path / "crossings")
    assert run.returncode == 0, run.stderr
    said = [line for line in run.stdout.splitlines() if " m/s, " in line]
    assert len(said) == len(truth), run.stdout
    counts = [int(line.split(" axle(s)")[0].rsplit(" ", 1)[1]) for line in said]
    right = sum(n == model.system().offsets.size for n, (_, _, model) in zip(counts, truth, strict=True))
    assert right >= 5, run.stdout
    argv = [sys.executable, "-m", "vbishm.measured.split", str(config), str(tmp_path / "day.csv"),
            "--out", str(tmp_path / "unknown"), "--unknown-axles"]  # fmt: skip
    unknown = subprocess.run(argv, capture_output=True, text=True, timeout=600)
    assert unknown.returncode == 0 and "axle group(s)" in unknown.stdout, unknown.stderr


def test_fixed_windows_for_ambient_vibration_leave_out_the_crossings(tmp_path):
    """--windows 2: consecutive 2 s windows of the day, each its samples to the bit with time 0 at
    its start and its start time as order; none overlaps a true crossing, and those between
    crossings are all there."""
    from vbishm.measured.readers import read

    strain, truth, bridge, acceleration = continuous_record(n=3, seed=4)
    _logger_export(tmp_path / "day.csv", strain, acceleration)
    config, cfg = _config(tmp_path)
    argv = [sys.executable, "-m", "vbishm.measured.split", str(config), str(tmp_path / "day.csv"),
            "--out", str(tmp_path / "ambient"), "--windows", "2"]  # fmt: skip
    run = subprocess.run(argv, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    rows = list(csv.DictReader(open(tmp_path / "ambient" / "manifest.csv")))
    day = read(tmp_path / "day.csv", "Time (-)", "auto")
    busy = [(entry, entry + (bridge.span + model.system().length) / speed) for entry, speed, model in truth]
    starts = []
    for row in rows:
        start = (datetime.fromisoformat(row["order"]) - START).total_seconds()
        k = int(round(start * 100))
        window = read(tmp_path / "ambient" / row["file"], "Time (-)", "auto")
        assert window.time[0] == 0 and window.time.size == 200 and row["speed"] == ""
        for column, values in window.columns.items():
            assert values.tobytes() == day.columns[column][k : k + 200].tobytes(), column
        assert all(start + 2 <= a or start >= b for a, b in busy)
        starts.append(start)
    s = declaration.spec(cfg["measured"])
    p, _ = ingest.passage(str(tmp_path / "ambient" / rows[0]["file"]), s, {**rows[0], "speed": None}, 50)
    assert p.time[0] == 0 and p.acceleration.shape == (len(GAUGES), 200)
    # the events' pre- and post-windows (measured.events: 2 s each), and a second of the trigger's rise
    margin = 3.0
    quiet = [2.0 * k for k in range(strain.shape[1] // 200)
             if all(2 * k + 2 + margin <= a or 2 * k >= b + margin for a, b in busy)]  # fmt: skip
    assert set(quiet) <= set(starts) and len(starts) < strain.shape[1] // 200, run.stdout
    assert "with a vehicle crossing, left out" in run.stdout
