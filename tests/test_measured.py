"""Measured records as a study's source: readers, checks before any job, ingest, monitoring."""

import csv
import hashlib
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.signal import lfilter

from vbishm.detection import monitoring
from vbishm.measured import checks, declaration, manifest, readers, units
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


# a campaign: healthy baseline and test records, a damaged state, then unknown records in which
# damage appears (the AR coefficient jumps), and one record too fast for the speed rule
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


# -- readers and units ---------------------------------------------------------------------------


def test_csv_records_round_trip_to_the_bit(tmp_path):
    rng = np.random.default_rng(0)
    values = rng.standard_normal((3, 500)) * 10.0 ** rng.integers(-12, 3, (3, 500))
    write_csv(tmp_path / "r.csv", values)
    raw = readers.read(tmp_path / "r.csv")
    for c, v in zip(CHANNELS, values, strict=True):
        assert raw.columns[c["column"]].tobytes() == v.tobytes()
    assert raw.time.tobytes() == (np.arange(500) / RATE).tobytes()


def test_the_three_formats_ingest_to_the_same_passage(tmp_path):
    from scipy.io import savemat

    from vbishm import io
    from vbishm.measured import ingest
    from vbishm.passage import Passage

    values = ar_record(np.random.default_rng(1), 0.3)
    time = np.arange(values.shape[1]) / RATE
    write_csv(tmp_path / "r.csv", values)
    savemat(
        tmp_path / "r.mat", {"fs": RATE, **{c["column"]: v for c, v in zip(CHANNELS, values, strict=True)}}
    )
    empty = np.zeros(0)
    own = Passage(
        time, np.array(SENSORS), values, np.full_like(values, np.nan), empty, empty, empty, 25.0, 1.0
    )
    io.write_passage(tmp_path / "r.nc", own, {"case": "healthy", "severity": 0.0, "role": "test", "seed": 0})
    s = declaration.spec(section(tmp_path))
    record = {"file": "r", "order": "0", "speed": 25.0, "weight": None}
    passages = {f: ingest.passage(str(tmp_path / f"r.{f}"), s, record, 50)[0] for f in ("csv", "mat", "nc")}
    for p in passages.values():
        assert p.acceleration.tobytes() == values.tobytes()
        np.testing.assert_allclose(p.time, time, rtol=0, atol=1e-12)


def test_units_are_converted_to_si():
    assert units.factor("acceleration", "g") == 9.80665  # CGPM 1901
    assert units.factor("acceleration", "gal") == 0.01
    assert units.factor("displacement", "mm") == 1e-3
    assert units.factor("displacement", "furlong") is None
    assert units.factor("acceleration", "mm") is None  # a length is no acceleration


def test_a_record_in_g_and_mm_is_stored_in_si(tmp_path):
    from vbishm.measured import ingest

    values = ar_record(np.random.default_rng(2), 0.3)
    names = ["ag", *[f"d{x:g}" for x in SENSORS], "a25", "a37.5"]
    table = np.vstack([values[0] / 9.80665, values * 1e3, values[1:]])
    write_csv(tmp_path / "r.csv", table, names=names)
    channels = [
        {"column": "ag", "x": 12.5, "quantity": "acceleration", "units": "g"},
        *[{"column": f"d{x:g}", "x": x, "quantity": "displacement", "units": "mm"} for x in SENSORS],
        *CHANNELS[1:],
    ]
    s = declaration.spec(section(tmp_path, channels=channels))
    p, _ = ingest.passage(str(tmp_path / "r.csv"), s, {"file": "r", "order": "0"}, 50)
    # converted values agree to a few ulp: the division and multiplication each round once
    np.testing.assert_allclose(p.acceleration, values, rtol=4e-16 * 4, atol=0)
    np.testing.assert_allclose(p.displacement, values, rtol=4e-16 * 4, atol=0)


# -- checks before any job, by the library -------------------------------------------------------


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


@pytest.mark.parametrize("case", list(CASES))
def test_a_bad_record_is_refused_naming_its_row_and_file(tmp_path, case):
    write_campaign(tmp_path)
    row, file = break_campaign(tmp_path, case)
    with pytest.raises(manifest.ManifestError) as err:
        s = declaration.spec(section(tmp_path))
        checks.check_all(manifest.plan(section(tmp_path)), s, 50, cache=None)
    text = str(err.value)
    assert f"row {row} " in text and file in text and CASES[case] in text


def test_a_file_stating_a_unit_that_cannot_be_converted_is_refused(tmp_path):
    import netCDF4

    from vbishm import io
    from vbishm.passage import Passage

    write_campaign(tmp_path)
    values, e = ar_record(np.random.default_rng(4), 0.3), np.zeros(0)
    no_displacement = np.full_like(values, np.nan)
    own = Passage(np.arange(300) / RATE, np.array(SENSORS), values, no_displacement, e, e, e, 25.0, 1.0)
    io.write_passage(tmp_path / "records/own.nc", own, {"case": "healthy"})
    with netCDF4.Dataset(tmp_path / "records/own.nc", "a") as ds:
        ds["acceleration"].units = "furlong fortnight-2"
    text = (tmp_path / "manifest.csv").read_text().replace("records/002.csv", "records/own.nc")
    (tmp_path / "manifest.csv").write_text(text)
    with pytest.raises(manifest.ManifestError, match=r"row 4 \(records/own.nc\).*furlong"):
        s = declaration.spec(section(tmp_path))
        checks.check_all(manifest.plan(section(tmp_path)), s, 50, cache=None)


def test_a_declared_unit_that_cannot_be_converted_names_the_key(tmp_path):
    bad = [{**CHANNELS[0], "units": "furlong"}, *CHANNELS[1:]]
    with pytest.raises(ValueError, match=r"measured\.channels\[0\]\.units"):
        declaration.spec(section(tmp_path, channels=bad))


def test_records_outside_a_select_rule_are_excluded_and_listed(tmp_path):
    write_campaign(tmp_path)
    plan = manifest.plan(section(tmp_path, select={"speed": [0.0, 30.0]}))
    assert [r.file for r, _ in plan.excluded] == [f"records/{FAST:03d}.csv"]
    assert "speed 40 m/s outside measured.select.speed [0, 30]" in plan.excluded_text()[0]
    assert len(plan.records) == len(CAMPAIGN)


def test_records_are_labelled_in_order_within_their_state(tmp_path):
    write_campaign(tmp_path)
    plan = manifest.plan(section(tmp_path, select={"speed": [0.0, 30.0]}))
    unknown = plan.unknown
    assert [r.label for r in unknown] == [f"{i:03d}" for i in range(12)]
    assert [r.order_key for r in unknown] == sorted(r.order_key for r in unknown)
    assert {r.key[:3] for r in plan.records} == {
        ("healthy", "0", "baseline"),
        ("healthy", "0", "test"),
        ("D1", "0.3", "test"),
        ("unknown", "nan", "test"),
    }


# -- detection on states of unequal size, and the control chart -----------------------------------


def test_padding_a_shorter_state_changes_none_of_its_distances():
    """Detection of padded states equals detection of each state alone: a record's D^2
    depends only on the baseline, and padding is excluded from every count."""
    from vbishm.detection import detect
    from vbishm.detection.inputs import _padded

    rng = np.random.default_rng(5)
    baseline = rng.standard_normal((30, 2, 3))
    sizes = (7, 4, 2)
    states = [rng.standard_normal((n, 2, 3)) + k for k, n in enumerate(sizes)]
    groups = [[{"c": x, "ok": np.ones(2, bool)} for x in s] for s in states]
    test, ok = _padded(groups, "c", np.nan), _padded(groups, "ok", False)
    padded = detect(test, ok, baseline, np.ones((30, 2), bool))
    for k, s in enumerate(states):
        alone = detect(s[None], np.ones((1, len(s), 2), bool), baseline, np.ones((30, 2), bool))
        np.testing.assert_array_equal(padded.mahalanobis_sq[k, : len(s)], alone.mahalanobis_sq[0])
        np.testing.assert_array_equal(padded.detection_rate[k], alone.detection_rate[0])
        np.testing.assert_array_equal(padded.n_valid[k], len(s))
    assert np.all(np.isnan(padded.mahalanobis_sq[2, 2:]))


@pytest.mark.parametrize("level", [0.95, 0.99])
def test_control_chart_false_alarm_rate_matches_the_threshold_level(level):
    """Monte Carlo: healthy unknown records (Gaussian coefficients, as the F threshold assumes)
    exceed the chart's threshold at 1 - level, over many baselines."""
    from vbishm.detection.mahalanobis import DetectionSettings

    rng = np.random.default_rng(np.random.SeedSequence(20261215))
    n_base, n_new, p, reps = 20, 25, 3, 800
    mean, a = rng.standard_normal(p), rng.standard_normal((p, p))
    rates = []
    for _ in range(reps):
        base = mean + rng.standard_normal((n_base, 1, p)) @ a
        new = mean + rng.standard_normal((n_new, 1, p)) @ a
        chart = monitoring.arima_chart(
            base, np.ones((n_base, 1), bool), new, np.ones((n_new, 1), bool),
            DetectionSettings(level=level), monitoring.AlarmRule(),
        )  # fmt: skip
        rates.append(chart.exceeds.mean())
    rates = np.array(rates)
    se = rates.std(ddof=1) / np.sqrt(reps)  # records share a baseline: the spread of replications
    assert abs(rates.mean() - (1 - level)) < 4 * se, (rates.mean(), se)


def test_the_run_rule_counts_exceedances_in_its_window():
    rng = np.random.default_rng(6)
    rule = monitoring.AlarmRule(window=5, exceedances=3)
    e = rng.random((400, 2)) < 0.3
    naive = np.array([[e[max(0, i - 4) : i + 1, s].sum() >= 3 for s in range(2)] for i in range(400)])
    np.testing.assert_array_equal(monitoring.alarms(e, rule), naive)


def test_the_run_rules_false_alarm_probability_is_the_binomial_tail():
    """Monte Carlo over independent healthy records: full windows that raise an alarm."""
    rng = np.random.default_rng(7)
    rule, p = monitoring.AlarmRule(window=5, exceedances=2), 0.05
    e = rng.random((400_000, 1)) < p
    alarm = monitoring.alarms(e, rule)[rule.window - 1 :, 0]
    expected = monitoring.alarm_probability(p, rule)
    exact = sum(
        __import__("math").comb(5, k) * p**k * (1 - p) ** (5 - k) for k in range(2, 6)
    )  # independent of scipy
    assert expected == pytest.approx(exact, rel=1e-12)
    se = np.sqrt(expected * (1 - expected) / alarm.size) * 3  # windows overlap: generous
    assert abs(alarm.mean() - expected) < 4 * se


# -- the workflow, as a user runs it --------------------------------------------------------------

workflow = pytest.mark.workflow


@pytest.fixture(scope="module")
def field(tmp_path_factory):
    from helpers.workflow import make_workdir, snakemake

    wd = make_workdir(tmp_path_factory.mktemp("field"), measured_config())
    write_campaign(wd / "data")
    out = snakemake(wd, "-j2")
    return wd, out.stdout + out.stderr


@workflow
def test_a_measured_study_runs_features_detection_and_monitoring(field):
    import xarray as xr

    wd, printed = field
    res = wd / "results/field"
    with xr.open_dataset(res / "passages/nominal/healthy/0/baseline/000.nc") as ds:
        source = Path(ds.attrs["source_file"])
        assert ds.attrs["source_sha256"] == hashlib.sha256((wd / source).read_bytes()).hexdigest()
        assert ds.attrs["sampling_rate"] == pytest.approx(RATE)
        assert list(ds.sensor_x.values) == list(SENSORS)
    with xr.open_dataset(res / "detection.nc") as ds:
        assert list(ds.state_label.values) == ["healthy/0", "D1/0.3"]
        assert ds.sizes["observation"] == 4  # the healthy test set; D1 has 3, padded
        assert list(ds.n_valid.values[:, 1]) == [4, 3]
    excluded = json.loads((res / "summary.json").read_text())["excluded_records"]
    assert any(f"row {FAST + 2} (records/{FAST:03d}.csv): speed 40 m/s outside" in e for e in excluded)
    chart = list(csv.DictReader(line for line in open(res / "monitoring.csv") if not line.startswith("#")))
    assert [r["family"] for r in chart] == ["arima"] * 3
    for r in chart:
        # damage appears at unknown record 6: the alarm follows within the window, not before
        assert 6 <= int(r["first_alarm"]) <= 10 and r["verdict"].startswith("ALARM"), r
    assert (res / "figures/monitoring.png").stat().st_size > 5000
    assert "ALARM" in (res / "report.rst").read_text()
    assert "monitoring" in printed and "ALARM" in printed


@workflow
def test_the_scrub_calls_no_valid_measured_file_bad_and_names_a_source_edited_in_place(field, tmp_path):
    import os
    import shutil
    import subprocess
    import sys

    wd = tmp_path / "field"
    shutil.copytree(field[0], wd, symlinks=True)

    def scrub() -> str:
        cmd = [sys.executable, "-m", "vbishm.verify", "results/field"]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=wd).stdout

    # acceleration-only records store NaN displacement, as documented: not damage
    assert "0 bad" in scrub() and "all good" in scrub()
    source = wd / "data/records/000.csv"
    stat = source.stat()
    text = source.read_text()
    digit = next(i for i in range(len(text) - 1, 0, -1) if text[i] in "123456789")
    source.write_text(text[:digit] + ("2" if text[digit] != "2" else "3") + text[digit + 1 :])
    os.utime(source, ns=(stat.st_atime_ns, stat.st_mtime_ns))  # size and mtime kept
    said = scrub()
    assert "1 bad" in said and "has changed since it was ingested" in said and "000.csv" in said, said


def append_record(wd: Path, state: str, order: str, at: int | None = None) -> None:
    rng = np.random.default_rng(11)
    name = f"records/new-{state.replace('/', '-')}.csv"
    write_csv(wd / "data" / name, ar_record(rng, 0.3))
    lines = (wd / "data/manifest.csv").read_text().splitlines()
    row = f"{name},{state},test,{order},25.0,"
    lines.insert(len(lines) if at is None else at, row)
    (wd / "data/manifest.csv").write_text("\n".join(lines) + "\n")


@workflow
@pytest.mark.parametrize(
    "state, at, reruns",
    [
        ("unknown", None, {"monitor", "plot_monitoring"}),
        # inserted above other rows: their row numbers change, their jobs do not; of the states'
        # stores only its own is gathered again
        ("healthy", 3, {"gather_state", "detect", "plot_detection"}),
    ],
)
def test_adding_a_record_runs_only_its_jobs(field, tmp_path, state, at, reruns):
    from helpers.workflow import planned_jobs

    wd = tmp_path / "copy"
    shutil.copytree(field[0], wd, symlinks=True)
    assert planned_jobs(wd) == {}
    append_record(wd, state, "2026-03-02T09:00:00", at)
    planned = planned_jobs(wd)
    assert planned.pop("ingest_record") == 1 and planned.pop("fit_features") == 1
    assert planned.get("gather_state", 0) <= 1, planned
    assert set(planned) == reruns | {"report_front", "all"}, planned


def bad_workdir(tmp_path: Path, case: str) -> tuple[Path, int, str]:
    from helpers.workflow import make_workdir

    wd = make_workdir(tmp_path / "bad", measured_config())
    write_campaign(wd / "data")
    row, file = break_campaign(wd / "data", case)
    return wd, row, file


@workflow
@pytest.mark.parametrize("case", list(CASES))
def test_a_bad_record_fails_the_run_before_any_job(tmp_path, case):
    from helpers.workflow import snakemake

    wd, row, file = bad_workdir(tmp_path, case)
    out = snakemake(wd, "-j1", check=False)
    text = out.stdout + out.stderr
    assert out.returncode != 0
    assert f"row {row} " in text and file in text and CASES[case] in text, text[-2000:]
    assert not (wd / "results").exists()


@workflow
def test_an_exported_simulated_study_gives_the_same_features_and_detection(tmp_path):
    """The tiny study, exported to CSV records (17 digits, SI units) and run as a measured study:
    every coefficient, deflection and detection variable equal to the bit."""
    import netCDF4
    import xarray as xr
    from helpers.workflow import TINY, make_workdir, snakemake

    from vbishm.measured.export import export

    wd = make_workdir(tmp_path / "tiny", TINY)
    snakemake(wd, "-j2", "detection")
    export(wd / "results/tiny", wd / "exported", TINY, displacement_units="m")
    cfg = yaml.safe_load((wd / "exported/config.yaml").read_text())
    cfg["measured"]["manifest"] = "exported/manifest.csv"
    (wd / "exported/config.yaml").write_text(yaml.safe_dump(cfg))
    snakemake(wd, "-j2", "detection", "--configfile", "exported/config.yaml")

    def arrays(path, name):
        with netCDF4.Dataset(path) as ds:
            ds.set_auto_mask(False)
            return ds[name][:]

    sim, meas = wd / "results/tiny", wd / "results/tiny-measured"
    for family, name in (("features", "coefficient"), ("deflection", "deflection")):
        files = sorted((sim / family).rglob("*.nc"))
        assert len(files) == 8 + 3  # a file per passage, a store per state and role
        for f in files:
            other = meas / f.relative_to(sim)
            np.testing.assert_array_equal(arrays(f, name), arrays(other, name), err_msg=str(f))
    with xr.open_dataset(sim / "detection.nc") as a, xr.open_dataset(meas / "detection.nc") as b:
        for name in a.data_vars:
            np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    # the command line's --monitor: the last N test records of a state become unknown, at the end
    from vbishm.measured.export import main

    config_file = wd / "tiny.yaml"
    config_file.write_text(yaml.safe_dump(TINY))
    out = wd / "monitored"
    main([str(sim), str(out), "--config", str(config_file), "--monitor", "healthy/0:1", "D1/0.4"])
    rows = list(csv.DictReader(open(out / "manifest.csv")))
    assert [r["state"] for r in rows] == ["healthy"] * 5 + ["unknown"] * 3
    assert [r["role"] for r in rows] == ["baseline"] * 4 + ["test"] * 4
    assert [int(r["order"]) for r in rows] == list(range(8))
    assert yaml.safe_load((out / "config.yaml").read_text())["source"] == "measured"


@pytest.mark.parametrize(
    ("text", "said"),
    [
        ("time,a\ns,m/s2\n0,1\n0.01,2\n", "line 2 is a row of units or names"),
        ("# made by a logger\ntime,a\n", "a header of 2 names and no rows of values"),
        ("", "an empty CSV file (no header row)"),
        ("# only a comment\n\n", "an empty CSV file (no header row)"),
        ("time,a\n0,1\n0.01,x\n", "at line 3, column 2 of the file"),
        ("# a comment\ntime,a\n0,1\n0.01,\n", "an empty field (a missing value) to float64 at line 4"),
    ],
)
def test_a_csv_records_trouble_is_named_as_such_with_the_files_own_line(tmp_path, text, said):
    path = tmp_path / "record.csv"
    path.write_text(text)
    with pytest.raises(readers.FormatError, match=re.escape(said)):
        readers.read_csv(path, "time")


def test_a_byte_order_mark_is_read_past(tmp_path):
    path = tmp_path / "record.csv"
    path.write_bytes(b"\xef\xbb\xbftime,acceleration\n0,1.5\n0.01,2.5\n")
    raw = readers.read_csv(path, "time")
    assert list(raw.columns) == ["acceleration"] and raw.columns["acceleration"].tolist() == [1.5, 2.5]
    assert raw.time.tolist() == [0.0, 0.01]


# -- a measured deck temperature (issue 20) ------------------------------------------------------------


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


def test_a_manifests_temperature_column_reaches_the_ingested_passage(tmp_path):
    from vbishm.measured.ingest import passage as ingest

    write_campaign(tmp_path)
    temps = add_temperatures(tmp_path)
    plan = manifest.plan(section(tmp_path))
    s = declaration.spec(section(tmp_path))
    by_file = {r.file: r for r in plan.records}
    first = by_file["records/000.csv"]
    assert first.temperature == temps[0]
    passage, _ = ingest(first.path, s, first.as_dict(), 30)
    assert passage.weather.temperature_measured == temps[0]


@pytest.mark.parametrize(
    "value, said", [("", "temperature missing"), ("warm", "not a number"), ("75", "outside")]
)
def test_a_missing_or_nonsense_temperature_is_refused_naming_its_row(tmp_path, value, said):
    write_campaign(tmp_path)
    rows = list(csv.DictReader(open(tmp_path / "manifest.csv")))
    temps = [5.0] * len(rows)
    temps[4] = value
    add_temperatures(tmp_path, temps)
    with pytest.raises(manifest.ManifestError) as err:
        manifest.plan(section(tmp_path))
    assert f"row 6 ({rows[4]['file']})" in str(err.value) and said in str(err.value), err.value


@workflow
def test_a_measured_study_with_temperatures_compensates_by_regression(tmp_path):
    import xarray as xr
    from helpers.workflow import make_workdir, snakemake

    cfg = measured_config()
    cfg["detection"]["compensation"] = {"method": "regression"}
    wd = make_workdir(tmp_path / "warm", cfg)
    write_campaign(wd / "data")
    temps = add_temperatures(wd / "data")
    snakemake(wd, "-j2", "detection")
    with xr.open_dataset(wd / "results/field/detection.nc") as ds:
        assert ds.attrs["compensation"] == "regression"
        # the baseline's records are the manifest's first 8 rows, in order
        np.testing.assert_array_equal(ds.baseline_temperature.values, temps[:8])
        assert np.isfinite(ds.auc_uncompensated.values).any()


def run_exported(wd: Path) -> None:
    """Run the measured study that the export wrote to ``wd/exported`` (its manifest relative to ``wd``)."""
    from helpers.workflow import snakemake

    study = yaml.safe_load((wd / "exported/config.yaml").read_text())
    study["measured"]["manifest"] = "exported/manifest.csv"
    (wd / "exported/config.yaml").write_text(yaml.safe_dump(study))
    snakemake(wd, "-j2", "detection", "--configfile", "exported/config.yaml")


@workflow
def test_an_exported_study_with_weather_gives_the_same_compensated_detection(tmp_path):
    """A simulated study with weather, exported (its temperatures in the manifest's column) and
    run as a measured study: the regression-compensated detection equal to the bit."""
    import netCDF4
    import xarray as xr
    from helpers.workflow import changed, make_workdir, snakemake

    from vbishm.measured.export import _passages, export

    def weather(c):
        c["environment"] = {}
        c["observations"] = {"baseline": 8, "test": 2, "seed": 7}
        c["detection"]["compensation"] = {"method": "regression"}

    cfg = changed(weather)
    wd = make_workdir(tmp_path / "tiny", cfg)
    snakemake(wd, "-j2", "detection")
    sim = wd / "results/tiny"
    export(sim, wd / "exported", cfg, displacement_units="m")
    rows = list(csv.DictReader(open(wd / "exported/manifest.csv")))
    # the export writes the passages in its own fixed order, one record each
    for r, (*_, path) in zip(rows, _passages(sim), strict=True):
        with netCDF4.Dataset(path) as ds:
            assert float(r["temperature"]) == float(ds.passage_temperature_measured), path
    run_exported(wd)
    with (
        xr.open_dataset(sim / "detection.nc") as a,
        xr.open_dataset(wd / "results/tiny-measured/detection.nc") as b,
    ):
        assert b.attrs["compensation"] == "regression"
        for name in ("mahalanobis_sq", "threshold", "auc", "auc_uncompensated", "temperature"):
            np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


# -- a weigh-in-motion measurement per record (issue 21) -----------------------------------------------


def add_axles(folder: Path, spacings=None, loads=None) -> None:
    """Weigh-in-motion columns on the campaign's manifest: alternately a half car and a
    five-axle truck, or the given (text) lists."""

    def axles(i: int, r: dict) -> None:
        r["vehicle_class"] = "five_axle" if i % 2 else "two_axle"
        r["axle_spacings"] = spacings[i] if spacings else ("3.0 7.6 1.1 1.1" if i % 2 else "4.27")
        r["axle_loads"] = loads[i] if loads else ("55; 105; 78; 77; 76" if i % 2 else f"{36 + i}; 142")

    rewrite_manifest(folder, axles)


def test_a_manifests_axle_columns_reach_the_ingested_passage_in_newtons(tmp_path):
    from vbishm.measured.ingest import passage as ingest

    write_campaign(tmp_path)
    add_axles(tmp_path)
    plan = manifest.plan(section(tmp_path))
    s = declaration.spec(section(tmp_path))
    by_file = {r.file: r for r in plan.records}
    for name, spacings, loads in (
        ("records/000.csv", [4.27], [36e3, 142e3]),
        ("records/001.csv", [3.0, 7.6, 1.1, 1.1], [55e3, 105e3, 78e3, 77e3, 76e3]),
    ):
        record = by_file[name]
        passage, _ = ingest(record.path, s, record.as_dict(), 30)
        assert list(passage.vehicle.axle_spacings) == spacings
        np.testing.assert_allclose(passage.vehicle.axle_loads, loads, rtol=1e-15)
        assert passage.vehicle.gross_weight == pytest.approx(sum(loads))


@pytest.mark.parametrize(
    "spacings, loads, said",
    [
        ("4.27", "36", "a load per axle"),
        ("4.27", "", "axle_loads missing"),
        ("-4.27", "36 142", "must be a finite number > 0"),
        ("4.27", "36 heavy", "not a number"),
    ],
)
def test_nonsense_axles_are_refused_naming_the_row(tmp_path, spacings, loads, said):
    write_campaign(tmp_path)
    rows = list(csv.DictReader(open(tmp_path / "manifest.csv")))
    s, w = ["4.27"] * len(rows), ["36 142"] * len(rows)
    s[4], w[4] = spacings, loads
    add_axles(tmp_path, s, w)
    with pytest.raises(manifest.ManifestError) as err:
        manifest.plan(section(tmp_path))
    assert f"row 6 ({rows[4]['file']})" in str(err.value) and said in str(err.value), err.value


@workflow
def test_an_exported_fleet_study_gives_the_same_conditioned_deflection(tmp_path):
    """A simulated fleet, exported (each passage's weigh-in-motion in the manifest's columns) and
    run as a measured study: its records conditioned on the same axles, the same answers."""
    import xarray as xr
    from helpers.workflow import changed, make_workdir, snakemake
    from test_traffic import FLEET

    from vbishm.measured.export import export

    def fleet(c):
        c.pop("vehicle")
        c["traffic"] = {**FLEET, "speed": {"mean": 19.0, "std": 2.0, "range": [16.0, 22.0]}}
        c["observations"] = {"baseline": 8, "test": 3, "seed": 7}

    cfg = changed(fleet)
    wd = make_workdir(tmp_path / "tiny", cfg)
    snakemake(wd, "-j2", "detection")
    sim = wd / "results/tiny"
    export(sim, wd / "exported", cfg, displacement_units="m")
    rows = list(csv.DictReader(open(wd / "exported/manifest.csv")))
    assert {r["vehicle_class"] for r in rows} <= set(FLEET["classes"]) and all(r["axle_loads"] for r in rows)
    run_exported(wd)
    with (
        xr.open_dataset(sim / "detection.nc") as a,
        xr.open_dataset(wd / "results/tiny-measured/detection.nc") as b,
    ):
        for name in (
            "deflection_statistic",
            "deflection_reference_statistic",
            "location_passage_deflection_m",
        ):
            # kN in the manifest: the loads come back within a rounding of the simulated study's
            np.testing.assert_allclose(a[name].values, b[name].values, rtol=1e-6, err_msg=name)


def test_the_export_refuses_a_study_that_drops_its_records(tmp_path):
    from vbishm.measured.export import export

    with pytest.raises(SystemExit, match=r"keep_records: false.*keep_records: true"):
        export(tmp_path / "results/tiny", tmp_path / "out", {"keep_records": False})


@pytest.mark.parametrize("records", [2, 5])
def test_a_chart_of_fewer_records_than_its_rule_needs_says_it_cannot_alarm(records, tmp_path):
    """Two unknown records under "3 of the last 5" cannot raise an alarm whatever they show: the
    summary row (monitoring.csv's verdict, which the headline and the report print) and the
    figure's caption say so, instead of "no alarm"; five records are charted as usual."""
    from vbishm.plots.monitoring import caption, control_chart
    from vbishm.plots.style import Style

    rule = monitoring.AlarmRule(window=5, exceedances=3)
    statistic = np.array([[5.0], [0.1], [0.2], [4.0], [0.3]])[:records]
    chart = monitoring.Chart(statistic, np.array([1.0]), 0.99, rule)
    rows = monitoring.summary_rows({"arima": (chart, [25.0])}, [f"t{i}" for i in range(records)])
    manifest = [{"order": f"t{i}", "path": f"r{i}.csv"} for i in range(records)]
    ds = monitoring.dataset({"arima": (chart, [25.0])}, manifest)
    text = caption(ds)
    if records < rule.exceedances:
        assert rows[0]["verdict"].startswith("cannot alarm: 2 record(s) charted, the rule needs at least 3")
        assert "cannot alarm" in text, text
    else:
        assert (
            rows[0]["verdict"] == "no alarm: exceedances as many as noise gives"
            or "alarm" in rows[0]["verdict"]
        )
        assert "cannot alarm" not in text and "cannot alarm" not in rows[0]["verdict"]
    monitoring.write_summary(rows, 0.99, rule, tmp_path / "monitoring.csv")
    assert ("cannot alarm" in (tmp_path / "monitoring.csv").read_text()) == (records < rule.exceedances)
    control_chart(ds, tmp_path / "chart.png", Style(dpi=40))
    assert (tmp_path / "chart.png").stat().st_size > 1000
