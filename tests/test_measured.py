"""Measured records as a study's source: readers, units, checks before any job, select rules."""

import numpy as np
import pytest
from helpers.measured import (
    CAMPAIGN,
    CASES,
    CHANNELS,
    FAST,
    RATE,
    SENSORS,
    ar_record,
    break_campaign,
    section,
    write_campaign,
    write_csv,
)

from vbishm.measured import checks, declaration, manifest, readers, units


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

    from vbishm.files import io
    from vbishm.measured import ingest
    from vbishm.simulation.passage import Passage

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

    from vbishm.files import io
    from vbishm.simulation.passage import Passage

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
