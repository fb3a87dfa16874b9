"""A plug-in family in a study as a user runs it: the example package installed with pip, its
stage cached and rerun alone when its code changes, a broken plug-in named while the built-in
families finish."""

import copy
import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers.workflow import (
    REPO,
    TINY,
    env_with_path,
    make_workdir,
    netcdf_arrays,
    planned_jobs_of,
    snakemake,
)

pytestmark = pytest.mark.workflow

MODAL = {"family": "modal", "params": {"bands": [[1.0, 4.0]], "vehicle_m": 5.0}}


@pytest.fixture(scope="module")
def site(modal_site) -> Path:
    return modal_site


def config(plugins: dict) -> dict:
    cfg = copy.deepcopy(TINY)
    cfg["simulation"] = {**cfg["simulation"], "free_vibration": 5.0}
    cfg["features"] = {**cfg["features"], "plugins": plugins}
    return cfg


@pytest.fixture(scope="module")
def study(site, tmp_path_factory) -> Path:
    wd = make_workdir(tmp_path_factory.mktemp("modal"), config({"modal": MODAL}))
    snakemake(wd, "-j2", env=env_with_path(site))
    return wd


def test_the_plugins_features_are_a_direct_call_of_its_function_on_the_stored_records(study, site):
    sys.path.insert(0, str(site))
    try:
        from vbishm_modal.family import modal_frequencies

        from vbishm.files.passage_file import read_passage
        from vbishm.files.plugin_file import read_plugin_features
        from vbishm.plugins.run import records_of

        results = study / "results/tiny"
        files = sorted((results / "plugin_modal").rglob("[0-9][0-9][0-9].nc"))
        assert len(files) == 4 + 2 * 2
        for f in files:
            stored = read_plugin_features(f)
            passage = read_passage(results / "passages" / f.relative_to(results / "plugin_modal"))
            direct = modal_frequencies(records_of(passage, ("acceleration",)), **MODAL["params"])
            assert stored["feature"] == list(direct.names)
            assert np.array_equal(stored["value"], direct.values, equal_nan=True)
            assert stored["attrs"]["plugin.name"] == "modal" and stored["attrs"]["plugin.version"] == "0.1.0"
            assert stored["attrs"]["plugin.distribution"] == "vbishm-modal 0.1.0"
    finally:
        sys.path.remove(str(site))


def test_the_plugins_summary_has_the_builtin_arima_familys_columns(study):
    with open(study / "results/tiny/plugins/modal/summary.csv", newline="") as fh:
        plugin = list(csv.DictReader(fh))
    with open(study / "results/tiny/summary.csv", newline="") as fh:
        builtin = next(csv.reader(fh))
    assert [r["case"] for r in plugin] == ["healthy", "D1"]
    for column in ("detection_rate", "false_alarm_rate", "auc", "threshold", "n_valid", "reference"):
        assert column in builtin and column in plugin[0], column
    assert float(plugin[0]["n_valid"]) == 2


def test_the_plugins_figures_are_the_builtin_ones_and_name_it(study):
    figures = study / "results/tiny/plugins/modal/figures"
    for name in ("existence", "location", "severity"):
        assert (figures / f"{name}.png").stat().st_size > 0, name
    assert "of the plug-in family modal's features" in (figures / "existence.rst").read_text()
    assert not (figures / "deflection_change.png").exists()  # the deflection family's own


def test_the_report_shows_the_plugins_answer_below_the_builtin_families(study, site, tmp_path):
    """The report's first screen has the plug-in's table, named by the family and its package,
    each state's detections those of its summary.csv (rate x valid passages)."""
    import re

    with open(study / "results/tiny/plugins/modal/summary.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    report = tmp_path / "report.html"
    snakemake(study, "--report", str(report), env=env_with_path(site))
    html = report.read_text()
    assert "Plug-in family modal" in html and "Study tiny: the answer" in html
    assert html.index("Study tiny: the answer") < html.index("Plug-in family modal")
    section = (study / "results/tiny/plugins/modal/report.rst").read_text()
    assert "plug-in modal 0.1.0 (vbishm-modal 0.1.0)" in section
    assert "deflection family" not in section  # its summary has those columns, empty
    cells = re.findall(r"<td>(\d+)/(\d+)</td>", section)
    said = [round(float(r["detection_rate"]) * float(r["n_valid"])) for r in rows]
    assert [int(k) for k, _ in cells] == said and {int(n) for _, n in cells} == {2}


def test_the_scrub_calls_a_plugin_studys_files_good(study, site):
    out = subprocess.run(
        [sys.executable, "-m", "vbishm.verify", "results/tiny"], cwd=study, capture_output=True, text=True,
        timeout=300, env=env_with_path(REPO / "workflow", site),
    )  # fmt: skip
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]


def test_editing_the_plugins_source_reruns_its_stage_and_detection_only(study, site, tmp_path):
    import shutil

    wd = tmp_path / "study"
    shutil.copytree(study, wd, symlinks=True)
    edited = tmp_path / "site"
    shutil.copytree(site, edited)
    before = {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in (wd / "results/tiny").rglob("*.nc")}
    with open(edited / "vbishm_modal" / "family.py", "a") as fh:
        fh.write("\n# an edit\n")
    out = snakemake(wd, "-n", env=env_with_path(edited))
    planned = planned_jobs_of(out.stdout + out.stderr)
    stages = {rule for rule in planned if rule.startswith("plugin_modal")}
    assert stages and set(planned) == stages | {"gather_plugin_modal", "detect_modal", "plot_modal", "all"}, (
        planned
    )
    snakemake(wd, "-j2", env=env_with_path(edited))
    for path, (data, mtime) in before.items():
        if "plugin_modal" in path.parts or "plugins" in path.parts:
            continue
        assert path.read_bytes() == data and path.stat().st_mtime_ns == mtime, path


BROKEN = """
import numpy as np
from vbishm.plugins.contract import Features, feature_family


def peak(records):
    return np.abs(records.acceleration).max(axis=1)[:, None]


@feature_family("broken", "1")
def broken(records):
    if records.attrs.get("case") == "D1":
        raise ZeroDivisionError("a damaged record divides by zero")
    return Features(("peak",), ("m s-2",), peak(records))


@feature_family("nans", "1")
def nans(records):
    return Features(("peak",), ("m s-2",), np.full_like(peak(records), np.nan))


@feature_family("shape", "1")
def shape(records):
    return Features(("peak",), ("m s-2",), peak(records).T)


@feature_family("unseeded", "1")
def unseeded(records):
    return Features(("peak",), ("m s-2",), peak(records) * np.random.uniform(1, 2))
"""


def test_a_broken_plugin_is_named_with_its_passage_and_the_builtin_families_finish(tmp_path):
    """Plug-ins in the study's folder that raise on the damaged passages, return NaN for every
    passage, the wrong shape, or draw unseeded random numbers: with ``-k`` the run fails naming
    each plug-in, the passage and what is wrong, and every built-in result is made."""
    names = ("broken", "nans", "shape", "unseeded")
    wd = make_workdir(tmp_path / "study", config({n: {"family": f"broken_family:{n}"} for n in names}))
    (wd / "broken_family.py").write_text(BROKEN)
    out = snakemake(wd, "-j2", "-k", check=False, env=env_with_path(wd))
    said = out.stdout + out.stderr
    assert out.returncode != 0
    assert "family 'broken' raised on results/tiny/passages/nominal/D1/0.4/test/" in said, said[-3000:]
    assert "ZeroDivisionError: a damaged record divides by zero" in said
    assert "family 'nans' gave no finite features for any baseline passage" in said
    assert "family 'shape' on results/tiny/passages/nominal/" in said and "values of shape (1, 3)" in said
    assert "family 'unseeded' on results/tiny/passages/nominal/" in said and "unseeded random numbers" in said
    results = wd / "results/tiny"
    for name in ("detection.nc", "summary.csv", "report.rst", "figures/existence.png"):
        assert (results / name).is_file(), name
    assert "tiny/detection.nc" in netcdf_arrays(wd / "results")
    assert not any((results / "plugins" / n / "detection.nc").exists() for n in names)


def test_a_family_of_another_folder_is_refused_before_any_job(tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "far_family.py").write_text(BROKEN)
    wd = make_workdir(tmp_path / "study", config({"far": {"family": "far_family:broken"}}))
    out = snakemake(wd, "-j2", check=False, env=env_with_path(elsewhere))
    said = out.stdout + out.stderr
    assert out.returncode != 0 and "features.plugins.far.family" in said and "allow_any_module" in said
    assert not (wd / "results/tiny/passages").exists()


DETECTOR = """
import numpy as np


class LargestZ:
    '''The largest |z| of a passage's features against the baseline's: a detector of the user's.'''

    def __init__(self, limit=3.0):
        self.limit = limit

    def fit(self, baseline):
        self.mean_, self.sd_ = baseline.mean(axis=0), baseline.std(axis=0, ddof=1)
        return self

    def score(self, x):
        return np.max(np.abs((np.asarray(x) - self.mean_) / self.sd_), axis=1)

    def threshold(self, level):
        return self.limit
"""


def test_a_detector_of_the_users_own_detects_a_plugin_family(site, tmp_path):
    """``features.plugins.<name>.detector`` names a class in the study's folder: the conformance
    suite passes it, and the plug-in's detection uses its scores and threshold."""
    wd = make_workdir(
        tmp_path / "study",
        config({"modal": {**MODAL, "detector": "largest_z:LargestZ", "detector_params": {"limit": 2.5}}}),
    )
    (wd / "largest_z.py").write_text(DETECTOR)
    sys.path.insert(0, str(wd))
    try:
        from largest_z import LargestZ

        from vbishm.plugins.conformance import check_detector

        assert check_detector(LargestZ)[-1] == "NaN handling"
    finally:
        sys.path.remove(str(wd))
    snakemake(wd, "-j2", env=env_with_path(wd, site))
    with open(wd / "results/tiny/plugins/modal/summary.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert {float(r["threshold"]) for r in rows} == {2.5}
    arrays = netcdf_arrays(wd / "results")["tiny/plugins/modal/detection.nc"]
    scores, limit = arrays["mahalanobis_sq"], 2.5
    rate = np.nansum(scores > limit, axis=1) / np.sum(np.isfinite(scores), axis=1)
    assert np.allclose(rate[:, 1], [float(r["detection_rate"]) for r in rows])


def test_the_builtin_families_on_the_contract_give_the_stages_features(study):
    """The deflection family as a plug-in declares it, on each stored passage, against the
    deflection stage's own feature file: the same numbers, to the bit (the default
    speed_error 0 maps time to position with the passage's own speed, as the plug-in does)."""
    from vbishm.files.deflection_file import read_deflection
    from vbishm.files.passage_file import read_passage
    from vbishm.plugins.builtin import deflection_lines
    from vbishm.plugins.conformance import check_family
    from vbishm.plugins.run import records_of

    results = study / "results/tiny"
    files = sorted((results / "deflection").rglob("[0-9][0-9][0-9].nc"))
    assert files
    records = []
    for f in files:
        passage = read_passage(
            results / "passages" / f.relative_to(results / "deflection"), ("displacement",)
        )
        rec = records_of(passage, ("displacement",))
        records.append(rec)
        got = deflection_lines(rec, cutoff=TINY_CUTOFF, position_step=TINY_STEP)
        stored = read_deflection(f)
        assert got.values.tobytes() == np.asarray(stored["deflection"]).tobytes(), f
    assert check_family(deflection_lines, records[:3], {"cutoff": TINY_CUTOFF})[-1] == "NaN handling"


TINY_CUTOFF, TINY_STEP = 1.0, 0.5
"""The tiny study's features.deflection settings (the schema's defaults)."""
