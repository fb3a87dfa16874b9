"""What a new user meets first: the report command the run prints, a summary any CSV reader
reads, and a misspelt key's message that fits on a screen."""

import re
import shlex
from pathlib import Path

import pytest
import yaml
from helpers.workflow import TINY, make_workdir, snakemake

pytestmark = pytest.mark.workflow


@pytest.fixture(scope="module")
def two_studies(tmp_path_factory):
    """A checkout whose default config is one study ("default") and a second config file
    (config/mystudy.yaml) another, the second run as a user runs it; returns its folder and
    the run's output."""
    wd = make_workdir(tmp_path_factory.mktemp("mine"), {**TINY, "study": "default"})
    mine = {**TINY, "study": "mystudy", "observations": {**TINY["observations"], "seed": 11}}
    (wd / "config" / "mystudy.yaml").write_text(yaml.safe_dump(mine, sort_keys=False))
    run = snakemake(wd, "-j2", "--configfile", "config/mystudy.yaml")
    return wd, run.stdout + run.stderr


def test_the_report_command_the_run_prints_writes_that_studys_report(two_studies):
    wd, output = two_studies
    hint = re.search(r"report: (snakemake --report .*)", output)
    assert hint, output[-2000:]
    command = shlex.split(hint.group(1))
    assert "--configfile" in command and "config/mystudy.yaml" in command, command
    snakemake(wd, *command[1:])
    html = (wd / "results/mystudy/report.html").read_text()
    assert "Study mystudy: the answer" in html
    assert "Study default" not in html


def test_a_report_into_another_studys_folder_is_refused_naming_both(two_studies):
    wd, _ = two_studies
    out = snakemake(wd, "--report", "results/mystudy/report.html", check=False, timeout=120)
    assert out.returncode != 0
    text = out.stdout + out.stderr
    assert "mystudy" in text and "'default'" in text, text[-2000:]
    assert "--configfile config/mystudy.yaml" in text, text[-2000:]
    assert (
        not (wd / "results/mystudy/report.html").exists()
        or "Study default" not in (wd / "results/mystudy/report.html").read_text()
    )


def test_the_default_studys_hint_needs_no_configfile(tmp_path):
    from vbishm.pipeline.closing import report_command

    assert report_command("results/default", ["-j2"]) == "snakemake --report results/default/report.html"
    assert report_command("results/x", ["-j2", "--configfile", "a b.yaml", "--config", "k=1", "-n"]) == (
        "snakemake --report results/x/report.html --configfile 'a b.yaml' --config k=1"
    )
    assert report_command("results/x", ["--configfile=c.yaml", "all"]).endswith("--configfile=c.yaml")


def _shipped_and_fresh_summaries():
    repo = Path(__file__).resolve().parents[1]
    shipped = sorted((repo / "docs/summaries").rglob("summary.csv"))
    fresh = sorted((repo / "results").glob("*/summary.csv"))
    return shipped + fresh


@pytest.mark.parametrize("path", _shipped_and_fresh_summaries(), ids=str)
def test_any_csv_reader_reads_the_summary_as_it_is(path):
    import csv

    import pandas as pd

    table = pd.read_csv(path)
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(table.columns) == list(rows[0].keys())
    assert len(table) == len(rows) > 0
    assert list(table.columns[:2]) == ["case", "severity"]
    # each family's answer first: the deflection family's rate and place before the ARIMA's
    columns = list(table.columns)
    assert columns.index("location_deflection_m") < columns.index("detection_rate")
    assert columns.index("location_arima_robust_m") < columns.index("location_arima_sum_m")
    assert not any(c.startswith("#") for c in columns)
    assert table["case"].notna().all() and not table["case"].astype(str).str.startswith("#").any()
    # beside every interval, what it leaves out
    zoned = table[table["zones_deflection"] > 0]
    assert zoned["intervals_leave_out"].notna().all()
    assert zoned["intervals_leave_out"].astype(str).str.contains("the model's error").all()


def test_the_tiny_studys_summary_reads_and_its_sidecar_says_what_made_it(two_studies):
    import json

    import pandas as pd

    from vbishm.detection.dataset.summary import read_summary
    from vbishm.files.store import CorruptFileError

    wd, _ = two_studies
    path = wd / "results/mystudy/summary.csv"
    table = pd.read_csv(path)
    assert list(table["case"]) == ["healthy", "D1"]
    about = json.loads((wd / "results/mystudy/summary.json").read_text())
    assert about["settings_sha256"] and about["threshold"].startswith("f at level")
    # an edited number is caught through the sidecar
    data = path.read_bytes()
    path.write_bytes(data.replace(b"D1,0.4,", b"D1,0.5,", 1))
    with pytest.raises(CorruptFileError, match="checksum in summary.json"):
        read_summary(path)
    path.write_bytes(data)
    read_summary(path)


MISSPELT = [
    (("sensor",), "sensors"),
    (("damage", "severity"), "severities"),
    (("vehicle", "sped"), "speed"),
    (("observations", "basline"), "baseline"),
    (("features", "arima", "oder"), "order"),
    (("simulation", "noise_ration"), "noise_ratio"),
    (("detection", "existance_sensor"), "existence_sensor"),
    (("roughness", "per_pasage"), "per_passage"),
]


def _misspell(cfg: dict, path: tuple[str, ...], right: str) -> dict:
    import copy

    cfg = copy.deepcopy(cfg)
    node = cfg
    for part in path[:-1]:
        node = node.setdefault(part, {})
    node[path[-1]] = node.pop(right, 1)
    return cfg


def _schema_message(cfg: dict) -> str:
    from snakemake.utils import validate

    from vbishm.study.checks import messages

    repo = Path(__file__).resolve().parents[1]
    try:
        validate(cfg, str(repo / "workflow/schemas/config.schema.yaml"), set_default=True)
    except Exception as err:
        return str(messages.schema_error(err))
    raise AssertionError("the schema accepted it")


@pytest.mark.parametrize(
    ("path", "right"), MISSPELT, ids=lambda v: ".".join(v) if isinstance(v, tuple) else v
)
def test_a_misspelt_key_is_named_with_the_nearest_valid_one_in_ten_lines(path, right, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the full message is kept under .snakemake/
    text = _schema_message(_misspell(TINY, path, right))
    assert len(text.splitlines()) <= 10, text
    assert f"unknown key {path[-1]!r}" in text and f"did you mean {right!r}" in text, text
    if len(path) > 1:
        assert " in " + ".".join(path[:-1]) in text, text
    assert (tmp_path / ".snakemake/vbishm/schema_error.txt").stat().st_size > len(text)


@pytest.mark.parametrize("severity", [1.5, 0.95, 0.0, -0.2])
def test_one_range_for_severity_in_the_schema_the_checks_and_the_readme(severity, tmp_path, monkeypatch):
    from vbishm.study.checks.physics import MAX_SEVERITY

    monkeypatch.chdir(tmp_path)
    cfg = {**TINY, "damage": {**TINY["damage"], "severities": [severity]}}
    text = _schema_message(cfg)
    assert f"in (0, {MAX_SEVERITY:g}]" in text and "damage.severities[0]" in text, text
    readme = (Path(__file__).resolve().parents[1] / "config/README.md").read_text()
    assert f"each in (0, {MAX_SEVERITY:g}]" in readme


def test_a_misspelt_key_stops_snakemake_in_ten_lines(tmp_path):
    wd = make_workdir(tmp_path / "study", _misspell(TINY, ("sensor",), "sensors"))
    out = snakemake(wd, "-n", check=False, timeout=120)
    assert out.returncode != 0
    lines = (out.stdout + out.stderr).strip().splitlines()
    assert len(lines) <= 10, "\n".join(lines)
    assert any("did you mean 'sensors'?" in line for line in lines), lines


def _edit(cfg: dict, path: tuple, value) -> dict:
    import copy

    cfg = copy.deepcopy(cfg)
    node = cfg
    for part in path[:-1]:
        node = node.setdefault(part, {})
    node[path[-1]] = value
    return cfg


NAN, INF = float("nan"), float("inf")
PASS_THE_SCHEMA = [
    (("roughness", "spatial_frequency"), [0.02, INF], "roughness.spatial_frequency[1]"),
    (("roughness", "spatial_frequency"), [0.02, 1e5], "roughness.spatial_frequency"),
    (("plots", "width"), NAN, "plots.width"),
    (("plots", "height"), INF, "plots.height"),
    (("damage", "cases"), {"D1\n": 25.0}, "damage.cases"),
    (("study",), "tiny\n", "study"),
]


@pytest.mark.parametrize(("path", "value", "key"), PASS_THE_SCHEMA, ids=lambda v: repr(v)[:40])
def test_configs_the_schema_lets_through_are_refused_before_any_job(path, value, key, tmp_path):
    """Values the schema cannot see as bad (NaN and infinity compare false with its bounds, its
    patterns' $ matches before a final newline), which used to fail inside the jobs."""
    wd = make_workdir(tmp_path / "study", _edit(TINY, path, value))
    out = snakemake(wd, "-j2", check=False, timeout=120)
    text = out.stdout + out.stderr
    assert out.returncode != 0 and f"Invalid config: {key}" in text, text[-2000:]
    assert not (wd / "results").exists() or not any((wd / "results").rglob("*.nc")), "a job ran"


def _bomb(levels: int = 9) -> str:
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, levels)]
    return "laughs:\n" + "\n".join("  " + line for line in lines) + "\n"


@pytest.mark.parametrize("how", ["alias bomb", "a huge sensor list"])
def test_a_config_file_that_would_hang_the_checks_is_refused_at_once(how, tmp_path):
    cfg = {k: v for k, v in TINY.items() if how == "alias bomb" or k != "sensors"}
    wd = make_workdir(tmp_path / "study", cfg)
    text = (wd / "config/config.yaml").read_text()
    if how == "alias bomb":
        text += _bomb()
    else:
        text += "sensors: [" + ", ".join(["1.0"] * 400_000) + "]\n"
    (wd / "config/config.yaml").write_text(text)
    out = snakemake(wd, "-n", check=False, timeout=120)  # it used to run for over 120 s
    said = out.stdout + out.stderr
    assert out.returncode != 0 and "config.yaml" in said, said[-2000:]
    assert ("aliases" in said) if how == "alias bomb" else ("bytes" in said), said[-2000:]
    assert len(said.strip().splitlines()) <= 10, said
