"""Logger files as they come: timestamps, no time column, encodings, units in the header, extra
channels; each read into the passage the plain CSV of the same numbers gives, to the bit."""

from datetime import datetime, timedelta, timezone

import numpy as np
import pytest
from helpers.measured import CHANNELS, RATE, ar_record, section, write_csv

from vbishm.measured import declaration, ingest
from vbishm.measured.manifest import ManifestError

RECORD = {"file": "r", "order": "0", "speed": 25.0, "weight": None}
START = datetime(2022, 11, 4, 8, 36, 24, 897000)


def _without_units(channel: dict) -> dict:
    return {k: v for k, v in channel.items() if k != "units"}


def _plain(tmp_path, values):
    """The plain CSV (seconds, m s-2, UTF-8, commas) and its passage."""
    write_csv(tmp_path / "plain.csv", values)
    s = declaration.spec(section(tmp_path))
    return ingest.passage(str(tmp_path / "plain.csv"), s, RECORD, 50)[0]


def _logger(path, values, *, stamp, delimiter=",", encoding="utf-8", unit="[m s-2]", extra=True, time=True):
    """The same numbers as a logger writes them: a timestamp column, units in brackets in the
    header, a strain channel the study does not use, and a chosen encoding and separator."""
    names = [f"{c['column']} {unit}" for c in CHANNELS] + (["Strain [µm/m]"] if extra else [])
    head = (["Time (-)"] if time else []) + names
    lines = [delimiter.join(head)]
    for k in range(values.shape[1]):
        cells = [repr(float(v)) for v in values[:, k]] + (["12.5"] if extra else [])
        t = START + timedelta(microseconds=10_000 * k)
        lines.append(delimiter.join(([stamp(t)] if time else []) + cells))
    path.write_bytes(("\r\n".join(lines) + "\r\n").encode(encoding))


FORMS = {
    "ISO, space, milliseconds": dict(stamp=lambda t: t.isoformat(sep=" ", timespec="milliseconds")),
    "ISO, T, microseconds, a zone": dict(
        stamp=lambda t: t.replace(tzinfo=timezone(timedelta(hours=1))).isoformat(timespec="microseconds")
    ),
    "ISO, Z": dict(stamp=lambda t: t.isoformat(timespec="milliseconds") + "Z"),
    "Windows-1252, semicolons": dict(
        stamp=lambda t: t.isoformat(sep=" ", timespec="milliseconds"), delimiter=";", encoding="cp1252"
    ),
    "UTF-8 with BOM, tabs, (unit)": dict(
        stamp=lambda t: t.isoformat(sep=" ", timespec="milliseconds"),
        delimiter="\t",
        encoding="utf-8-sig",
        unit="(m/s2)",
    ),
}


@pytest.mark.parametrize("form", FORMS)
def test_a_logger_export_reads_into_the_plain_csvs_passage_to_the_bit(tmp_path, form):
    values = ar_record(np.random.default_rng(4), 0.3)
    plain = _plain(tmp_path, values)
    _logger(tmp_path / "logger.csv", values, **FORMS[form])
    channels = [_without_units(c) for c in CHANNELS]  # the header's units
    s = declaration.spec(
        section(tmp_path, channels=channels, time_column="Time (-)", ignore=["Strain [µm/m]"])
    )
    p, attrs = ingest.passage(str(tmp_path / "logger.csv"), s, RECORD, 50)
    assert p.acceleration.tobytes() == plain.acceleration.tobytes()
    assert p.time.tobytes() == plain.time.tobytes()
    assert attrs["measured"]["start"].startswith("2022-11-04T08:36:24.897")
    assert "Strain" in attrs["measured"]["ignored"]


def test_records_without_a_time_column_take_the_sampling_rate(tmp_path):
    values = ar_record(np.random.default_rng(5), 0.3)
    plain = _plain(tmp_path, values)
    _logger(tmp_path / "logger.csv", values, stamp=None, time=False, extra=False)
    s = declaration.spec(section(tmp_path, time_column=None, sampling_rate=RATE))
    p, _ = ingest.passage(str(tmp_path / "logger.csv"), s, RECORD, 50)
    assert p.acceleration.tobytes() == plain.acceleration.tobytes()
    assert p.time.tobytes() == plain.time.tobytes()
    # a CSV states no rate: without measured.sampling_rate its record is refused, by name
    (tmp_path / "logger.csv").replace(tmp_path / "plain.csv")
    with pytest.raises(ManifestError, match="plain.csv.*no sampling rate"):
        _check_one(tmp_path, declaration.spec(section(tmp_path, time_column=None)), "plain.csv")


def _check_one(tmp_path, s, name="logger.csv"):
    """The checks before any job over a one-record manifest of ``name``."""
    from vbishm.measured import checks, manifest

    (tmp_path / "manifest.csv").write_text(f"file,state,role,order,speed\n{name},healthy,baseline,0,25\n")
    plan = manifest.plan({**section(tmp_path), "channels": [dict(c) for c in CHANNELS]})
    return checks.check_all(plan, s, 50, cache=None)


@pytest.mark.parametrize(
    "spoil, said",
    [
        (lambda t, k: t - timedelta(seconds=1) if k == 120 else t, "time goes backwards at line 122"),
        (lambda t, k: t - timedelta(microseconds=10_000) if k == 120 else t, "time repeats at line 122"),
        (lambda t, k: t + timedelta(seconds=5) if k >= 200 else t, "a gap of 5.01 s"),
    ],
    ids=["backwards", "repeats", "jumps"],
)
def test_a_timestamp_column_that_goes_wrong_is_refused_naming_the_file_and_line(tmp_path, spoil, said):
    values = ar_record(np.random.default_rng(6), 0.3)
    seen = iter(range(values.shape[1]))
    _logger(
        tmp_path / "logger.csv",
        values,
        stamp=lambda t: spoil(t, next(seen)).isoformat(sep=" ", timespec="milliseconds"),
        extra=False,
    )
    s = declaration.spec(section(tmp_path, time_column="Time (-)"))
    with pytest.raises(ManifestError) as err:
        _check_one(tmp_path, s)
    assert "logger.csv" in str(err.value) and said in str(err.value), str(err.value)


@pytest.mark.parametrize(
    "unit, declared, ignore, said",
    [
        ("[g]", "m s-2", ["Strain [µm/m]"], "the file states 'g', measured.channels 'm s-2'"),
        ("[furlongs]", None, ["Strain [µm/m]"], "unit 'furlongs' of acceleration cannot be converted"),
        ("", None, ["Strain [µm/m]"], "no unit, neither in measured.channels nor in the file's header"),
        ("[m s-2]", "m s-2", [], "not declared ['Strain'] (declare them, or list them in measured.ignore)"),
        ("[m s-2]", "m s-2", ["Strain [µm/m]", "Load"], "measured.ignore names ['Load']"),
    ],
    ids=["contradicts", "unknown", "none", "extra channel", "ignored but absent"],
)
def test_a_unit_or_channel_that_does_not_fit_is_refused_naming_the_file_and_column(
    tmp_path, unit, declared, ignore, said
):
    values = ar_record(np.random.default_rng(7), 0.3)
    _logger(tmp_path / "logger.csv", values, stamp=lambda t: t.isoformat(sep=" "), unit=unit)
    channels = [{**c, "units": declared} if declared else _without_units(c) for c in CHANNELS]
    s = declaration.spec(section(tmp_path, channels=channels, time_column="Time (-)", ignore=ignore))
    with pytest.raises(ManifestError) as err:
        _check_one(tmp_path, s)
    assert "logger.csv" in str(err.value) and said in str(err.value), str(err.value)


def test_a_tdms_logger_file_reads_into_the_plain_csvs_passage_to_the_bit(tmp_path):
    """A National Instruments TDMS file (written with npTDMS, as a logger writes it: one group,
    a channel per sensor with its unit and sampling step, a strain channel ignored)."""
    from nptdms import ChannelObject, TdmsWriter

    values = ar_record(np.random.default_rng(8), 0.3)
    plain = _plain(tmp_path, values)
    step = {"wf_increment": 1.0 / RATE, "wf_start_time": np.datetime64("2022-11-04T08:36:24.897")}
    channels = [
        ChannelObject("Bridge", c["column"], v, properties={"unit_string": "m/s^2", **step})
        for c, v in zip(CHANNELS, values, strict=True)
    ]
    channels.append(
        ChannelObject(
            "Bridge", "Strain", np.full(values.shape[1], 12.5), properties={"unit_string": "um/m", **step}
        )
    )
    with TdmsWriter(tmp_path / "logger.tdms") as writer:
        writer.write_segment(channels)
    declared = [_without_units(c) for c in CHANNELS]
    s = declaration.spec(section(tmp_path, channels=declared, time_column=None, ignore=["Strain"]))
    p, attrs = ingest.passage(str(tmp_path / "logger.tdms"), s, RECORD, 50)
    assert p.acceleration.tobytes() == plain.acceleration.tobytes()
    assert p.time.tobytes() == plain.time.tobytes()
    assert attrs["measured"]["start"].startswith("2022-11-04T08:36:24.897")


def test_strain_force_and_inclination_are_declared_converted_and_carried(tmp_path):
    """The issue's logger: strain in µm/m at a sensor, a load cell in kN and an inclinometer in
    degrees, their units from the header; the strain reaches the passage in m/m at its sensor (NaN
    at the others), the others are carried in N and rad, to the bit of the numbers times their factors."""
    from vbishm.files.passage_file import read_passage, write_passage

    rng = np.random.default_rng(6)
    values = ar_record(rng, 0.3)
    extra = np.stack([40 + rng.standard_normal(values.shape[1]), 120 + rng.standard_normal(values.shape[1]),
                      0.01 * rng.standard_normal(values.shape[1])])  # fmt: skip
    names = [f"{c['column']} [m s-2]" for c in CHANNELS] + ["SG1 [µm/m]", "LC1 [kN]", "INC1 [deg]"]
    write_csv(tmp_path / "logger.csv", np.vstack([values, extra]), names=names)
    channels = [_without_units(c) for c in CHANNELS] + [
        {"column": "SG1", "x": 25.0, "quantity": "strain"},
        {"column": "LC1", "x": 0.0, "quantity": "force"},
        {"column": "INC1", "x": 50.0, "quantity": "inclination"},
    ]
    s = declaration.spec(section(tmp_path, channels=channels))
    p, attrs = ingest.passage(str(tmp_path / "logger.csv"), s, RECORD, 50)
    assert p.strain[1].tobytes() == (extra[0] * 1e-6).tobytes()
    assert np.isnan(p.strain[[0, 2]]).all()
    assert p.carried.names == ("force@0", "inclination@50") and p.carried.units == ("N", "rad")
    assert p.carried.values[0].tobytes() == (extra[1] * 1e3).tobytes()
    np.testing.assert_allclose(p.carried.values[1], np.deg2rad(extra[2]), rtol=1e-15)
    write_passage(tmp_path / "p.nc", p, {"case": "healthy", "severity": 0.0, "role": "test", "seed": 0,
                                         "bridge.span": 50.0})  # fmt: skip
    back = read_passage(
        tmp_path / "p.nc", ("acceleration", "strain")
    )  # a row of NaN is no gauge, not corruption
    assert back["strain"][1].tobytes() == p.strain[1].tobytes()


def test_a_strain_gauge_away_from_every_accelerometer_is_refused_naming_the_key(tmp_path):
    channels = [*CHANNELS, {"column": "SG1", "x": 20.0, "quantity": "strain", "units": "µm/m"}]
    with pytest.raises(Exception, match="measured.channels.*strain at"):
        declaration.spec(section(tmp_path, channels=channels))


def test_a_strain_unit_that_is_not_one_is_refused_naming_the_unit(tmp_path):
    channels = [*CHANNELS, {"column": "SG1", "x": 25.0, "quantity": "strain", "units": "kN"}]
    with pytest.raises(Exception, match="units.*a unit of strain"):
        declaration.spec(section(tmp_path, channels=channels))
