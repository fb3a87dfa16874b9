"""A measured study run as a user runs it: features, detection, monitoring, the scrub, bad records."""

import csv
import hashlib
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers.measured import (
    CASES,
    FAST,
    RATE,
    SENSORS,
    append_record,
    bad_workdir,
    measured_config,
    workflow,
    write_campaign,
)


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


LAG_FAMILY = """
from vbishm.plugins.contract import Features, feature_family


@feature_family("lag", "1")
def lag(records):
    a = records.acceleration - records.acceleration.mean(axis=1, keepdims=True)
    r1 = (a[:, 1:] * a[:, :-1]).sum(axis=1) / (a * a).sum(axis=1)  # each record's lag-1 correlation
    return Features(("r1",), ("1",), r1[:, None])
"""


@workflow
def test_a_plugin_family_gets_its_own_control_chart_and_the_builtin_one_is_unchanged(field, tmp_path):
    """The field's records with a plug-in (each sensor's lag-1 autocorrelation, which the AR(1)
    records' 0.3 to 0.6 step raises): its chart alarms where the damage starts, in a job of its
    own, and the built-in chart is the field study's to the byte."""
    from helpers.workflow import make_workdir, snakemake

    cfg = measured_config()
    cfg["features"]["plugins"] = {"lag": {"family": "lag_family:lag"}}
    wd = make_workdir(tmp_path / "study", cfg)
    (wd / "lag_family.py").write_text(LAG_FAMILY)
    write_campaign(wd / "data")
    out = snakemake(wd, "-j2")
    assert "plugins/lag/monitoring.csv" in out.stdout + out.stderr  # on the first screen too
    res = wd / "results/field"
    chart = list(csv.DictReader(line for line in open(res / "plugins/lag/monitoring.csv") if line[0] != "#"))
    assert [r["family"] for r in chart] == ["lag"] * 3
    for r in chart:
        assert 6 <= int(r["first_alarm"]) <= 10 and r["verdict"].startswith("ALARM"), r
    assert (res / "plugins/lag/figures/monitoring.png").stat().st_size > 5000
    assert "plug-in lag D² at x =" in (res / "plugins/lag/figures/monitoring.rst").read_text()
    builtin = field[0] / "results/field/monitoring.csv"
    assert (res / "monitoring.csv").read_bytes() == builtin.read_bytes()


@workflow
def test_the_scrub_calls_no_valid_measured_file_bad_and_names_a_source_edited_in_place(field, tmp_path):
    import os
    import shutil
    import subprocess
    import sys

    wd = tmp_path / "field"
    shutil.copytree(field[0], wd, symlinks=True)

    def scrub() -> str:
        cmd = [sys.executable, "-m", "vbishm.pipeline.scrub", "results/field"]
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


def test_a_declared_case_without_records_is_refused_before_any_job(tmp_path):
    """damage.cases declares D2, which no record names: refused, naming the case, not left out of
    every table without a word."""
    from helpers.measured import measured_config
    from helpers.workflow import make_workdir, snakemake

    cfg = measured_config()
    cfg["damage"] = {"cases": {"D1": 25.0, "D2": 12.5}}
    wd = make_workdir(tmp_path / "study", cfg)
    write_campaign(wd / "data")
    out = snakemake(wd, "-n", check=False, timeout=120)
    text = out.stdout + out.stderr
    assert out.returncode != 0 and "damage.cases.D2" in text and "D1" in text, text[-1500:]


def test_a_measured_study_may_declare_no_cases_and_a_simulated_one_may_not(tmp_path):
    """Without damage.cases a measured study's states are its manifest's (no location the
    simulated default cases would invent); a simulated study with none is refused by name."""
    from helpers.measured import measured_config
    from helpers.workflow import TINY, make_workdir, snakemake

    cfg = measured_config()
    cfg.pop("damage")
    wd = make_workdir(tmp_path / "measured", cfg)
    write_campaign(wd / "data")
    out = snakemake(wd, "-n", check=False, timeout=120)
    assert out.returncode == 0, (out.stdout + out.stderr)[-1500:]
    bad = make_workdir(tmp_path / "simulated", {**TINY, "damage": {**TINY["damage"], "cases": {}}})
    out = snakemake(bad, "-n", check=False, timeout=120)
    assert out.returncode != 0 and "damage.cases" in out.stdout + out.stderr
