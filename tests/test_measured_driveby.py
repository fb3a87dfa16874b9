"""Drive-by records before any job: the crossing vehicle's measured accelerometers through the
measured-records path into the passage file's vehicle_acceleration, a record without its speed
refused, and a drive-by band the records' rate cannot give refused."""

import csv
from pathlib import Path

import numpy as np
import pytest
from helpers.measured import CHANNELS, ar_record, measured_config, section, write_campaign, write_csv

from vbishm.constants import GRAVITY
from vbishm.measured import declaration, ingest

VEHICLE = [
    {"column": "front", "quantity": "vehicle_acceleration", "dof": "front_axle", "units": "g"},
    {"column": "body", "quantity": "vehicle_acceleration", "dof": "body_bounce", "units": "m s-2"},
]
RECORD = {"file": "r", "order": "0", "speed": 10.0, "weight": None}
REPO = Path(__file__).resolve().parents[1]


def test_a_vehicles_channels_reach_the_passage_file_in_si_units(tmp_path):
    from vbishm.files.passage_file import read_passage, write_passage
    from vbishm.plugins.run import records_of

    rng = np.random.default_rng(1)
    bridge, truck = ar_record(rng, 0.3), ar_record(rng, 0.5)[:2]
    names = [c["column"] for c in CHANNELS] + ["front", "body"]
    write_csv(tmp_path / "r.csv", np.vstack([bridge, truck]), names=names)
    s = declaration.spec(section(tmp_path, channels=[*CHANNELS, *VEHICLE]))
    p, _ = ingest.passage(str(tmp_path / "r.csv"), s, RECORD, 50)
    assert p.vehicle_records.channels == ("front_axle", "body_bounce")
    assert p.vehicle_records.measured[0].tobytes() == (truck[0] * GRAVITY).tobytes()
    assert p.vehicle_records.measured[1].tobytes() == truck[1].tobytes()
    write_passage(tmp_path / "p.nc", p, {"case": "healthy", "severity": 0.0, "role": "test", "seed": 0})
    back = read_passage(tmp_path / "p.nc", ("acceleration", "vehicle_acceleration"))
    rec = records_of(back, ("vehicle_acceleration",))
    assert rec.vehicle_channels == ("front_axle", "body_bounce")
    np.testing.assert_array_equal(rec.vehicle_acceleration, p.vehicle_records.measured)


def test_a_wheel_deflectometers_record_reaches_the_wheel_family_in_si_units(tmp_path):
    """A measured deflectometer column in mm: the passage file's wheel_deflection in m, and the
    drive-by flexibility family reads it as it reads a simulation's (the nominal truck's weight)."""
    from types import MappingProxyType

    from vbishm.files.passage_file import read_passage, write_passage
    from vbishm.plugins.driveby import wheel_flexibility
    from vbishm.plugins.run import records_of

    rng = np.random.default_rng(4)
    bridge = ar_record(rng, 0.3, 600)  # 6 s at 100 Hz: the wheel's 5 s on the deck at 10 m/s
    t = np.arange(bridge.shape[1]) / 100.0
    a = np.clip(10.0 * t, 0.0, 50.0)
    wheel_mm = -1e-5 * a**2 * (50.0 - a) ** 2  # mm: the line of a point load's flexibility in shape
    names = [c["column"] for c in CHANNELS] + ["tsd"]
    write_csv(tmp_path / "r.csv", np.vstack([bridge, wheel_mm]), names=names)
    channels = [*CHANNELS, {"column": "tsd", "quantity": "wheel_deflection", "units": "mm"}]
    s = declaration.spec(section(tmp_path, channels=channels))
    p, _ = ingest.passage(str(tmp_path / "r.csv"), s, RECORD, 50)
    assert p.wheel_deflection.tobytes() == (wheel_mm * 1e-3).tobytes()
    attrs = {"case": "healthy", "severity": 0.0, "role": "test", "seed": 0, "bridge.span": 50.0}
    write_passage(tmp_path / "p.nc", p, attrs)
    back = read_passage(tmp_path / "p.nc", ("acceleration", "wheel_deflection"))
    back["attrs"]["passage_speed"] = 10.0
    rec = records_of(back, ("wheel_deflection",))
    np.testing.assert_array_equal(rec.wheel_deflection, p.wheel_deflection)
    out = wheel_flexibility(rec, weight_error=0.0)
    assert out.values.shape == (len(s.sensor_x), 2) and np.all(np.isfinite(out.values))
    assert np.all(out.values[:, 0] < 0)  # upward positive: the deck goes down under the wheel
    assert isinstance(rec.attrs, MappingProxyType)


def test_a_second_deflectometer_is_refused_by_key(tmp_path):
    wheel = {"column": "tsd", "quantity": "wheel_deflection", "units": "mm"}
    with pytest.raises(Exception, match=r"measured.channels\[4\].quantity"):
        declaration.spec(section(tmp_path, channels=[*CHANNELS, wheel, {**wheel, "column": "tsd2"}]))


def test_a_vehicle_channel_needs_its_dof_named_by_key(tmp_path):
    bad = [*CHANNELS, {"column": "front", "quantity": "vehicle_acceleration", "units": "g"}]
    with pytest.raises(Exception, match=r"measured.channels\[3\].dof"):
        declaration.spec(section(tmp_path, channels=bad))


def test_a_drive_by_record_without_its_speed_is_refused_naming_the_record_and_the_column(tmp_path):
    """Before any job: the row and file named, and the column the speed belongs in."""
    from helpers.workflow import make_workdir, snakemake

    cfg = measured_config()
    cfg["measured"]["channels"] = [*CHANNELS, VEHICLE[1]]
    cfg["measured"].pop("select")
    wd = make_workdir(tmp_path / "study", cfg)
    manifest = write_campaign(wd / "data")
    rows = list(csv.DictReader(open(manifest)))
    rng = np.random.default_rng(2)
    for r in rows:  # every record with the truck's body accelerometer beside the bridge's
        n = 300
        names = [c["column"] for c in CHANNELS] + ["body"]
        write_csv(
            wd / "data" / r["file"],
            np.vstack([ar_record(rng, 0.3, n), ar_record(rng, 0.4, n)[:1]]),
            names=names,
        )
    rows[4]["speed"] = ""
    with open(manifest, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    out = snakemake(wd, "-n", check=False, timeout=120)
    text = out.stdout + out.stderr
    assert out.returncode != 0, text[-1500:]
    assert "row 6" in text and rows[4]["file"] in text and "column speed" in text, text[-1500:]


def test_a_drive_by_band_above_the_nyquist_frequency_is_refused_before_any_job(tmp_path):
    """config/driveby.yaml asking its first frequency up to 60 Hz of 100 Hz records: refused by
    key, with the numbers, before any job (the family would otherwise fail inside its jobs)."""
    import yaml
    from helpers.workflow import make_workdir, snakemake

    cfg = yaml.safe_load((REPO / "config/driveby.yaml").read_text())
    cfg["features"]["plugins"]["driveby"]["params"]["band"] = [1.2, 60.0]
    wd = make_workdir(tmp_path / "study", cfg)
    out = snakemake(wd, "-n", check=False, timeout=120)
    text = out.stdout + out.stderr
    assert out.returncode != 0, text[-1500:]
    assert "features.plugins.driveby.params" in text and "50 Hz" in text and "100 Hz" in text, text[-1500:]
