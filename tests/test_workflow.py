"""The Snakemake workflow on a tiny study: reproducible, cached, incremental, resumable, strict."""

import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers.workflow import (  # noqa: F401 (the names other tests used to import from here)
    PER_PASSAGE,
    REPO,
    SNAKEMAKE,
    SNAKEMAKE_TIMEOUT,
    TINY,
    assert_same_arrays,
    changed,
    flip_used_bytes,
    make_workdir,
    netcdf_arrays,
    planned_jobs,
    planned_jobs_of,
    run_bounded,
    snakemake,
    snakemake_command,
    write_config,
)

pytestmark = pytest.mark.workflow


def test_a_run_that_hangs_fails_within_its_timeout_with_a_message(tmp_path):
    """What every test's Snakemake gets: a hang (a status query that never answers) ends the test
    with what it waited for, and no process of the group is left running."""
    child = tmp_path / "child.pid"
    hang = (
        "import subprocess, time; p = subprocess.Popen(['sleep', '300']); "
        f"open({str(child)!r}, 'w').write(str(p.pid)); time.sleep(300)"
    )
    start = time.monotonic()
    with pytest.raises(AssertionError, match="a hanging job did not finish within 3 s and was killed"):
        run_bounded([sys.executable, "-c", hang], "a hanging job", 3.0)
    assert time.monotonic() - start < 60
    pid = int(child.read_text())
    for _ in range(50):  # the killed group's child is reaped by init shortly after
        if not Path(f"/proc/{pid}").exists() or "Z" in Path(f"/proc/{pid}/stat").read_text().split()[2]:
            break
        time.sleep(0.1)
    else:
        raise AssertionError(f"the hanging job's child {pid} is still running")


IMPORT_LOG = str(REPO / "tests/import_log")


@pytest.fixture(scope="module")
def studies(tmp_path_factory):
    """The tiny study run twice from empty results/, with -j1 and with -j2."""
    runs = {}
    for jobs in ("1", "2"):
        wd = make_workdir(tmp_path_factory.mktemp(f"j{jobs}"), PER_PASSAGE)
        # the -j1 run's jobs say which library modules they imported (tests/import_log)
        env = {**os.environ, "VBISHM_IMPORT_LOG": str(wd / "imports.jsonl"), "PYTHONPATH": IMPORT_LOG}
        snakemake(wd, "-j", jobs, env=env if jobs == "1" else None)
        runs[jobs] = wd
    return runs


def test_j1_and_j2_give_bit_identical_files(studies):
    a = netcdf_arrays(studies["1"] / "results")
    b = netcdf_arrays(studies["2"] / "results")
    assert a.keys() == b.keys()
    assert any("detection.nc" in k for k in a)
    assert sum("passages" in k for k in a) == 4 + 2 * 2
    # a file per passage, and a store per state and role (healthy baseline and test, D1 test)
    assert sum("/deflection/" in k for k in a) == 4 + 2 * 2 + 3
    assert sum("/features/" in k and Path(k).stem.isdigit() for k in a) == 4 + 2 * 2
    assert_same_arrays(a, b)


def test_outputs_follow_the_contract(studies):
    import xarray as xr

    res = studies["2"] / "results" / "tiny"
    with xr.open_dataset(res / "passages/nominal/D1/0.4/test/000.nc") as ds:
        assert ds.acceleration.dims == ("sensor", "time")
        assert ds.acceleration.attrs["units"] == "m s-2"
        assert list(ds.sensor_x.values) == [12.5, 25.0, 37.5]
        assert ds.attrs["case"] == "D1" and ds.attrs["severity"] == 0.4
        assert ds.attrs["role"] == "test" and ds.attrs["bridge.span"] == 50.0
        assert "natural_frequency" in ds and "roughness" in ds
    with xr.open_dataset(res / "features/nominal/D1/0.4/test/000.nc") as ds:
        assert list(ds.term.values) == ["ar.L1", "ma.L1"]
        for name in ("const", "sigma2", "loglik", "aic", "bic", "converged", "adf_pvalue"):
            assert ds[name].dims == ("sensor",)
    with xr.open_dataset(res / "detection.nc") as ds:
        assert ds.mahalanobis_sq.dims == ("state", "observation", "sensor")
        assert list(ds.case.values) == ["healthy", "D1"]
        for name in ("damage_index", "threshold", "detection_rate", "auc"):
            assert name in ds
    summary = (res / "summary.csv").read_text()
    assert "detection_rate" in summary and "auc" in summary
    # the deflection family's zones: up to detection.zones.max, each with its columns
    assert "zones_deflection" in summary and "zone3_centre_high_m" in summary and "zone4_" not in summary
    for fig in (
        "existence", "location", "severity", "location_methods", "deflection_change", "zones",
        "passage_overview", "order_selection",
    ):  # fmt: skip
        assert (res / "figures" / f"{fig}.png").stat().st_size > 1000
    # warnings and progress land in the jobs' logs
    assert (res / "logs/features/nominal/D1/0.4/test/000.log").read_text().strip()


def test_report_gathers_the_figures_each_under_its_own_caption(studies, tmp_path):
    report = tmp_path / "report.html"
    snakemake(studies["2"], "--report", str(report))
    html = report.read_text()
    # one job draws all of a detection file's figures: each must still show its own caption
    captions = sorted((studies["2"] / "results/tiny/figures").glob("*.rst"))
    assert len(captions) >= 6, captions
    for caption in captions:
        heading = re.match(r"\*\*(.+?)\*\*", caption.read_text()).group(1)
        assert html.count(f"<strong>{heading}</strong>") == 1, (caption.name, heading)


CHROMIUM_FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    # this machine has no network: Chromium's own connections would be refused by the dozen
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


@pytest.fixture(scope="module")
def chromium():
    """Debian's headless Chromium (tests/browser/chromium.sh installs it if absent)."""
    pytest.importorskip("playwright", reason="pip install -e '.[test]'")
    found = subprocess.run(
        ["bash", str(REPO / "tests/browser/chromium.sh")], capture_output=True, text=True, timeout=900
    )
    if found.returncode == 3:
        pytest.skip(found.stderr.strip())
    assert found.returncode == 0, found.stderr
    return found.stdout.strip().splitlines()[-1]


def test_report_opens_on_the_answer_in_a_browser(studies, chromium, tmp_path):
    from playwright.sync_api import sync_playwright

    report = tmp_path / "report.html"
    snakemake(studies["2"], "--report", str(report))
    html = report.read_text()
    # each figure's own caption, with this study's numbers (the threshold of detection.nc)
    import xarray as xr

    with xr.open_dataset(studies["2"] / "results/tiny/detection.nc") as ds:
        s = int(np.argmin(np.abs(ds.sensor_x.values - TINY["detection"]["existence_sensor"])))
        threshold = float(ds.threshold.values[s])
    assert f"{threshold:.4g}" in html and "Passages above the line" in html
    from vbishm.detection.summary import read_summary

    rows = read_summary(studies["2"] / "results/tiny/summary.csv")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=CHROMIUM_FLAGS)
        try:
            for width, height in ((1280, 900), (1920, 1080)):
                page = browser.new_page(viewport={"width": width, "height": height})
                page.goto(report.as_uri())
                page.get_by_text("Study tiny: the answer").wait_for(timeout=30_000)
                page.wait_for_timeout(500)
                first_screen(page, rows, width, height)
                page.screenshot(path=str(tmp_path / f"first_screen_{width}.png"))
                page.close()
        finally:
            browser.close()


def first_screen(page, rows, width: int, height: int) -> None:
    """The verdict, the table and readable figures on the first screen, the page within the frame."""
    size = f"at {width} x {height}"

    def box(locator):
        b = locator.bounding_box()
        assert b, f"{locator} has no box {size}"
        return b

    def on_screen(locator, what):
        b = box(locator)
        assert b["y"] >= 0 and b["y"] + b["height"] <= height, f"{what} is off the first screen {size}: {b}"
        assert b["x"] >= 0 and b["x"] + b["width"] <= width, f"{what} is off the first screen {size}: {b}"

    # nothing wider than the viewport: no figure, legend or table cut at the right edge
    wide = page.evaluate(
        """() => [...document.querySelectorAll('*')].map(e => [e.tagName, e.getBoundingClientRect()])
            .filter(([t, r]) => r.width > 0 && r.right > document.documentElement.clientWidth + 1)
            .map(([t, r]) => `${t} ${Math.round(r.left)}-${Math.round(r.right)}`)"""
    )
    assert not wide, f"elements wider than the viewport {size}: {wide[:8]}"
    # Snakemake's report centres its landing page: the answer must start at its top, and the
    # graph of jobs come after it, not instead of it
    front = box(page.locator(".vb-front"))
    assert 0 <= front["y"] < 100, f"the page starts {front['y']:.0f} px down {size}"
    on_screen(page.get_by_text("Study tiny: the answer"), "the heading")
    more = page.locator(".vb-more img")
    for i in range(more.count()):
        b = box(more.nth(i))
        assert b["x"] + b["width"] <= width, f"figure {i} below the first runs off the page {size}"
    verdict = page.locator(".vb-verdict li")
    assert verdict.count() == len(rows), "one sentence per state"
    for i, r in enumerate(rows):
        text = verdict.nth(i).inner_text()
        name = "Healthy" if r["case"] == "healthy" else f"{r['case']} {float(r['severity']):.0%}"
        assert text.startswith(name), (text, name)
        assert ("false alarms" in text) if r["case"] == "healthy" else ("detect" in text), text
        on_screen(verdict.nth(i), f"the verdict on {name}")
    table = page.locator("table.vb-summary")
    assert table.count() == 1 and table.is_visible()
    on_screen(table, "the summary table")
    for heading in ("ARIMA", "centre (m)", "AUC"):
        assert table.get_by_text(heading).count() >= 1, f"the table's heading {heading!r}"
    figures = page.locator(".vb-row .vb-figures img")  # beside the table, on the first screen
    assert figures.count() >= 1
    # the method that works first, readable: at least 600 px wide and wholly on the first screen
    first = figures.nth(0)
    assert first.evaluate("i => i.complete && i.naturalWidth > 100"), "the first figure did not decode"
    assert box(first)["width"] >= 600, f"the first figure is {box(first)['width']:.0f} px wide {size}"
    on_screen(first, "the first figure")
    for i in range(figures.count()):
        assert box(figures.nth(i))["width"] >= 600, f"figure {i} is narrower than 600 px {size}"


def test_second_run_does_nothing(studies):
    assert planned_jobs(studies["2"]) == {}


def test_the_default_profile_is_loaded(studies):
    out = snakemake(studies["2"], "-n")
    assert "Using workflow specific profile profiles/default" in out.stdout + out.stderr


def result_bytes(results: Path) -> dict[str, bytes]:
    """Every netCDF and CSV result file's bytes (logs and timings left out)."""
    return {
        str(p.relative_to(results)): p.read_bytes()
        for p in sorted(results.rglob("*"))
        if p.suffix in (".nc", ".csv") and "benchmarks" not in p.parts
    }


def test_bundled_jobs_write_the_same_bytes_and_a_new_passage_reruns_one_bundle(tmp_path):
    wd = make_workdir(tmp_path / "study", PER_PASSAGE)
    snakemake(wd, "-j2", "detection")  # the stages that bundling changes, and what they feed
    res = wd / "results" / "tiny"
    per_passage = result_bytes(res)
    shutil.rmtree(res)
    write_config(wd, {**TINY, "passages_per_job": 3})
    plan = planned_jobs(wd)
    # 4 baseline passages in bundles of 3 and 1, two test passages per state in one
    assert plan["simulate_passage__000_002"] == 1 and plan["simulate_passage__003_003"] == 1
    assert plan["simulate_passage__000_001"] == 2 and "simulate_passage" not in plan
    snakemake(wd, "-j2", "detection")
    bundled = result_bytes(res)
    assert len(bundled) > 20 and bundled == per_passage
    assert (res / "logs/simulate/nominal/healthy/0/baseline/000-002.log").read_text().count("passage ") == 3
    # one more baseline passage: only the last baseline bundle, now 003-004, and what follows
    cfg = changed(lambda c: c["observations"].update(baseline=5))
    write_config(wd, {**cfg, "passages_per_job": 3})
    plan = planned_jobs(wd)
    for rule in ("simulate_passage", "fit_features", "deflection_features"):
        assert plan.get(f"{rule}__003_004") == 1 and f"{rule}__000_002" not in plan, plan
    assert "simulate_passage__000_001" not in plan and plan["detect"] == 1


def test_an_aligned_bundle_beyond_the_first_hundred_writes_the_bytes_of_one_job_a_passage(tmp_path):
    """A state of 103 baseline passages in bundles of 2: passages 100-101 are a job of the rule
    that makes offsets 00-01 of every hundred (``{hundreds}`` = 1); its files, asked for as a
    user asks for one file, equal one passage a job's."""
    obs = {**TINY["observations"], "baseline": 103}
    folder = "results/tiny/{}/nominal/healthy/0/baseline/{}.nc"
    wanted = [folder.format(family, p) for family in ("features", "deflection") for p in ("100", "101")]
    wd = make_workdir(tmp_path, {**TINY, "observations": obs, "passages_per_job": 1})
    found = {}
    for per_job in (1, 2):
        write_config(wd, {**TINY, "observations": obs, "passages_per_job": per_job})
        shutil.rmtree(wd / "results", ignore_errors=True)
        out = snakemake(wd, "-j2", *wanted)
        found[per_job] = {f: (wd / f).read_bytes() for f in [*wanted, folder.format("passages", "101")]}
    jobs = planned_jobs_of(out.stdout + out.stderr)
    stages = ("simulate_passage", "fit_features", "deflection_features")
    assert jobs == {f"{r}__each_hundred_00_01_baseline": 1 for r in stages}, jobs
    log = wd / "results/tiny/logs/simulate/nominal/healthy/0/baseline/100-101.log"
    assert log.read_text().count("passage ") == 2
    assert found[2] == found[1]


def test_the_slurm_profile_bundles_passages(studies, cluster_env):
    out = snakemake(studies["2"], "--profile", "profiles/slurm", "-n", "--forceall", env=cluster_env)
    text = out.stdout + out.stderr
    assert "Using profiles profiles/slurm and workflow specific profile profiles/default" in text
    jobs = planned_jobs_of(text)
    assert jobs["simulate_passage__000_003"] == 1 and jobs["simulate_passage__000_001"] == 2


@pytest.fixture
def copy_of(studies, tmp_path):
    def copy():
        wd = tmp_path / "study"
        shutil.copytree(studies["2"], wd, symlinks=True)
        return wd

    return copy


def test_reordering_config_keys_reruns_nothing(copy_of):
    wd = copy_of()
    (wd / "config/config.yaml").write_text(yaml.safe_dump(PER_PASSAGE, sort_keys=True))
    assert planned_jobs(wd) == {}


INCREMENTAL = {
    # change -> jobs it must plan (rules absent from the mapping must not run); the states'
    # stores are gathered again only where their passages changed
    "one more test seed": (
        lambda c: c["observations"].update(test=3),
        {"simulate_passage": 2, "fit_features": 2, "deflection_features": 2, "gather_state": 2, "detect": 1},
    ),
    "one more severity": (
        lambda c: c["damage"].update(severities=[0.4, 0.6]),
        {"simulate_passage": 2, "fit_features": 2, "deflection_features": 2, "gather_state": 1, "detect": 1},
    ),
    "one more baseline seed": (
        lambda c: c["observations"].update(baseline=5),
        {"simulate_passage": 1, "fit_features": 1, "deflection_features": 1, "gather_state": 1, "detect": 1},
    ),
    "another ARIMA order": (
        lambda c: c["features"]["arima"].update(order=[2, 0, 1]),
        {"fit_features": 8, "gather_state": 3, "detect": 1},
    ),
    "a deflection key": (
        lambda c: c["features"].update(deflection={"cutoff": 1.2}),
        {"deflection_features": 8, "gather_state": 3, "detect": 1},
    ),
    "a bridge parameter": (
        lambda c: c["bridge"].update(damping_ratio=0.04),
        {"simulate_passage": 8, "fit_features": 8, "deflection_features": 8, "gather_state": 3, "detect": 1},
    ),
}
DOWNSTREAM = {"all", "order_selection", "report_front"} | {
    "plot_detection", "plot_passage_overview", "plot_order_selection"
}  # fmt: skip


@pytest.mark.parametrize("what", list(INCREMENTAL))
def test_a_change_reruns_only_what_depends_on_it(copy_of, what):
    change, expected = INCREMENTAL[what]
    wd = copy_of()
    write_config(wd, changed(change, PER_PASSAGE))
    jobs = planned_jobs(wd)
    for rule, count in expected.items():
        assert jobs.get(rule) == count, (what, jobs)
    unexpected = set(jobs) - set(expected) - DOWNSTREAM
    assert not unexpected, (what, jobs)
    if "simulate_passage" not in expected:
        assert "simulate_passage" not in jobs
    # order selection reads the first baseline passages: new seeds and states leave it alone
    # (the passage overview shows the highest severity, so a new top severity redraws it)
    if what in ("one more test seed", "one more severity", "one more baseline seed"):
        assert "order_selection" not in jobs
    if what in ("one more test seed", "one more baseline seed"):
        assert "plot_passage_overview" not in jobs


def test_changing_figure_styling_reruns_only_figures(copy_of):
    wd = copy_of()
    write_config(wd, changed(lambda c: c["plots"].update(dpi=72), PER_PASSAGE))
    jobs = planned_jobs(wd)
    # the report's first page embeds the figures, so it follows them
    assert jobs and all(rule.startswith("plot_") or rule in ("all", "report_front") for rule in jobs), jobs


@pytest.mark.parametrize("when", [2, 6])
def test_killed_run_resumes_with_a_plain_rerun(studies, tmp_path, when):
    """kill -9 of the whole run (power loss, OOM killer) after `when` passages, then plain `snakemake -j2`."""
    wd = make_workdir(tmp_path / "killed", TINY)
    proc = subprocess.Popen(
        snakemake_command(wd, "-j", "2"),
        cwd=wd,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    deadline = time.time() + 120
    passages = wd / "results/tiny/passages"
    while time.time() < deadline and len(list(passages.rglob("*.nc"))) < when and proc.poll() is None:
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=60)
    # no half-written file under a final name
    for f in wd.rglob("*.nc"):
        assert not f.name.startswith(".")
    out = snakemake(wd, "-j", "2", check=False)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-3000:]
    assert_same_arrays(netcdf_arrays(studies["2"] / "results"), netcdf_arrays(wd / "results"))
    assert not list(wd.rglob(".*.tmp")), "a killed job's temporary file was left behind"


def start(wd: Path, *args: str) -> subprocess.Popen:
    """``snakemake -j2 <args>`` in the background, as a second terminal would start it."""
    return subprocess.Popen(
        snakemake_command(wd, "-j2", *args), cwd=wd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        text=True, start_new_session=True,
    )  # fmt: skip


def finish(proc: subprocess.Popen, what: str) -> str:
    try:
        out, _ = proc.communicate(timeout=SNAKEMAKE_TIMEOUT)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        raise AssertionError(f"{what} did not finish within {SNAKEMAKE_TIMEOUT:g} s") from None
    assert proc.returncode == 0, f"{what} failed:\n{out[-4000:]}"
    return out


def wait_for_locks(wd: Path, proc: subprocess.Popen) -> None:
    """Until the run has taken Snakemake's locks (it is past planning and running jobs)."""
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        if any((wd / ".snakemake/locks").glob("*.lock")):
            return
        time.sleep(0.05)
    raise AssertionError("the first run ended or never took its locks")


def test_a_second_run_of_a_running_study_is_refused_naming_the_first_and_harms_nothing(studies, tmp_path):
    wd = make_workdir(tmp_path / "twice", TINY)
    first = start(wd)
    wait_for_locks(wd, first)
    second = snakemake(wd, "-j2", check=False)
    assert second.returncode != 0
    said = second.stdout + second.stderr
    assert "study tiny is being run by another Snakemake in this folder" in said, said[-2000:]
    assert f"host and pid: {socket.gethostname()} {first.pid})" in said, said[-2000:]
    # a dry run meanwhile deletes nothing: the first run's locks are there after it
    snakemake(wd, "-n")
    assert any((wd / ".snakemake/locks").glob("*.lock")), "a dry run removed a running study's locks"
    finish(first, "the first run")
    assert_same_arrays(netcdf_arrays(studies["2"] / "results"), netcdf_arrays(wd / "results"))


OTHER = {**TINY, "study": "tiny-b", "observations": {**TINY["observations"], "seed": 7}}


@pytest.fixture(scope="module")
def other_alone(tmp_path_factory):
    wd = make_workdir(tmp_path_factory.mktemp("other"), OTHER)
    snakemake(wd, "-j2")
    return netcdf_arrays(wd / "results")


@pytest.mark.parametrize("delay", [0.0, 1.7, 4.1])
def test_two_studies_run_side_by_side_in_one_checkout_as_alone(studies, other_alone, tmp_path, delay):
    """Two terminals, one checkout: the default config and another study's, the second started
    a moment later; both finish, with the bytes each gives alone."""
    wd = make_workdir(tmp_path / "side", TINY)
    (wd / "config" / "other.yaml").write_text(yaml.safe_dump(OTHER, sort_keys=False))
    first = start(wd)
    time.sleep(delay)
    second = start(wd, "--configfile", "config/other.yaml")
    finish(first, "the default study's run")
    finish(second, "the other study's run")
    arrays = netcdf_arrays(wd / "results")
    alone = netcdf_arrays(studies["2"] / "results")
    assert_same_arrays({k: v for k, v in arrays.items() if k.startswith("tiny/")}, alone)
    assert_same_arrays({k: v for k, v in arrays.items() if k.startswith("tiny-b/")}, other_alone)


def test_the_predicted_disk_is_the_studys_within_a_fifth(studies):
    """The study-size line's disk, from the config alone, against the files the tiny study wrote
    (another bridge, speed and sensor count than the default study the model was fitted on)."""
    from vbishm import config
    from vbishm.plan import Plan

    predicted, _ = config.validate(Plan.from_file(studies["2"] / "config/config.yaml").config)
    results = studies["2"] / "results/tiny"
    files = [p for d in ("passages", "features", "deflection") for p in (results / d).rglob("*.nc")]
    stored = sum(p.stat().st_size for p in files)
    assert predicted.disk_mb == pytest.approx(stored / 1e6, rel=0.2), (predicted.disk_mb, stored / 1e6)


def test_a_study_that_drops_its_records_gives_the_same_results_and_heals(studies, tmp_path):
    """keep_records: false: every passage file is gone once fitted, the results are the kept
    study's bytes, a plain rerun does nothing, and a feature file moved aside is made again
    from its passage simulated anew."""
    typed = snakemake(make_workdir(tmp_path / "typed", TINY), "-n", "--config", "keep_records=false")
    assert "(records dropped once fitted)" in typed.stdout + typed.stderr, "--config keep_records=false"
    wd = make_workdir(tmp_path / "dropped", changed(lambda c: c.update(keep_records=False), PER_PASSAGE))
    out = snakemake(wd, "-j2")
    assert "(records dropped once fitted)" in out.stdout + out.stderr
    results = wd / "results/tiny"
    assert not list((results / "passages").rglob("*.nc")), "passage files were kept"
    kept = netcdf_arrays(studies["2"] / "results/tiny")
    dropped = netcdf_arrays(results)
    assert_same_arrays(dropped, {k: v for k, v in kept.items() if not k.startswith("passages/")})
    assert planned_jobs(wd) == {}
    feature = results / "features/nominal/D1/0.4/test/001.nc"
    feature.rename(feature.with_name("001.nc.corrupt"))
    assert planned_jobs(wd).get("simulate_passage") == 1
    snakemake(wd, "-j2")
    assert_same_arrays(netcdf_arrays(results), dropped)
    assert not list((results / "passages").rglob("*.nc"))


def test_grid_study_runs_and_growing_the_grid_runs_only_new_cells(tmp_path):
    import xarray as xr

    cfg = changed(lambda c: c.update(grid={"simulation.noise_ratio": [0.05]}), PER_PASSAGE)
    wd = make_workdir(tmp_path / "grid", cfg)
    snakemake(wd, "-j", "2")
    with xr.open_dataset(wd / "results/tiny/detectability.nc") as ds:
        assert ds.auc.dims == ("cell", "state", "sensor")
        assert list(ds.noise_ratio.values) == [0.05]
    assert (wd / "results/tiny/figures/pod.png").exists()
    assert (wd / "results/tiny/figures/auc_map.png").exists()
    assert (wd / "results/tiny/figures/location_map.png").exists()
    assert (wd / "results/tiny/figures/location_map_arima.png").exists()
    cfg["grid"]["simulation.noise_ratio"] = [0.05, 0.1]
    write_config(wd, cfg)
    jobs = planned_jobs(wd)
    assert jobs.get("simulate_passage") == 8 and jobs.get("fit_features") == 8
    assert jobs.get("detect_cell") == 1 and jobs.get("detectability") == 1


BAD = [
    (lambda c: c["bridge"].update(spna=50.0), "spna"),
    (lambda c: c["bridge"].update(span="long"), "span"),
    (lambda c: c["damage"].update(severities=[1.2]), "1.2"),
    (lambda c: c.update(sensors=[12.5, 60.0]), "sensors"),
    (lambda c: c["observations"].update(baseline=2), "observations.baseline"),
    (lambda c: c["vehicle"].update(model="tricycle"), "tricycle"),
    (lambda c: c["damage"].update(cases={"healthy": 10.0}), "healthy"),
    (lambda c: c["damage"].update(cases={"D1": 49.9}), "damage.cases.D1"),
    (lambda c: c["simulation"].update(sampling_rate=1000.0), "sampling_rate"),
]


@pytest.mark.parametrize(
    "change, key",
    BAD
    + [
        # issue 13: configs that used to be accepted, then gave nonsense or a late crash
        (lambda c: c.pop("study"), "study"),
        (lambda c: c.update(study=".."), "study"),
        (lambda c: c["damage"].update(severities=[0.4, 0.40000000001]), "damage.severities"),
        (lambda c: c["damage"].update(cases={"D1": [22.0, 25.0]}, length=5.0), "damage.cases.D1"),
        (lambda c: c["detection"].update(threshold={"level": float("nan")}), "detection.threshold.level"),
        (lambda c: c["vehicle"].update(speed=200.0), "vehicle.speed"),
        (lambda c: c.update(grid={"simulation.noise_ratoi": [0.1]}), "noise_ratoi"),
        (lambda c: c["damage"].update(cases={1: 25.0}), "damage.cases"),
        (lambda c: c["observations"].update(test=1_000_000), "observations"),
        (lambda c: c.update(sensors=[12.5, 25.0]), "sensors"),
        # issue 19: zones beyond what fits, and deflection from accelerations too noisy to work
        (lambda c: c["detection"].update(zones={"max": -1}), "detection.zones.max"),
        (lambda c: c["detection"].update(zones={"max": 99}), "detection.zones.max"),
        (
            lambda c: c["features"].update(deflection={"source": "acceleration"}),
            "features.deflection.source",
        ),
        # issue 20: the weather's nonsense
        (lambda c: c.update(environment={"temperature": {"mean": 75.0}}), "mean"),
        (
            lambda c: c.update(environment={"stiffness": {"coefficient": -0.05}}),
            "environment.stiffness.coefficient",
        ),
        (
            lambda c: c.update(environment={"campaign": {"duration_days": 1e-5}}),
            "environment.campaign.duration_days",
        ),
        (lambda c: c["detection"].update(compensation={"method": "regression"}), "detection.compensation"),
        (
            lambda c: c["detection"].update(compensation={"method": "latent", "components": 3}),
            "detection.compensation.components",
        ),
        (
            lambda c: c.update(environment={"campaign": {"schedule": "timeline", "baseline_days": 1}}),
            "environment.campaign.baseline_days",
        ),
        (
            lambda c: c.update(
                environment={"campaign": {"schedule": "timeline", "baseline_days": 2, "duration_days": 2.5}}
            ),
            "environment.campaign.duration_days",
        ),
        (
            lambda c: c.update(
                environment={"campaign": {"schedule": "timeline", "baseline_days": 2}},
                monitoring={"onset": {"state": "D1/0.4", "day": 1.0}},
            ),
            "monitoring.onset.day",
        ),
        (
            lambda c: c.update(
                environment={"campaign": {"schedule": "timeline", "baseline_days": 2}},
                monitoring={"onset": {"state": "D9/0.4", "day": 2.5}},
            ),
            "monitoring.onset.state",
        ),
        # the healthy reference's regimes: beyond the most, or more than the baseline holds
        (lambda c: c["detection"].update(compensation={"regimes": 4}), "detection.compensation.regimes"),
        (lambda c: c["detection"].update(compensation={"regimes": 0}), "detection.compensation.regimes"),
        (lambda c: c["detection"].update(compensation={"regimes": 2}), "detection.compensation.regimes"),
    ],
)
def test_bad_config_fails_before_any_job_naming_the_key(tmp_path, change, key):
    wd = make_workdir(tmp_path / "bad", changed(change))
    out = snakemake(wd, "-j", "1", check=False)
    assert out.returncode != 0
    assert key in out.stdout + out.stderr
    assert not (wd / "results").exists()


def test_duplicate_case_names_are_refused(tmp_path):
    wd = make_workdir(tmp_path / "dup", TINY)
    text = (wd / "config/config.yaml").read_text()
    text = text.replace("D1: 25.0", "D1: 25.0\n    D1: 12.5")
    (wd / "config/config.yaml").write_text(text)
    out = snakemake(wd, "-n", check=False)
    assert out.returncode != 0 and "D1" in out.stdout + out.stderr and "once" in out.stdout + out.stderr


def test_missing_config_file_is_an_error(tmp_path):
    wd = make_workdir(tmp_path / "missing", TINY)
    out = snakemake(wd, "-n", "--configfile", str(tmp_path / "nope.yaml"), check=False)
    assert out.returncode != 0 and "nope.yaml" in out.stdout + out.stderr


# -- issue 13: nothing lost, nothing stale, nothing silently wrong --------------------------


def test_another_config_file_cannot_take_over_a_study(copy_of):
    wd = copy_of()
    other = changed(lambda c: c["bridge"].update(n_elements=40), PER_PASSAGE)
    (wd / "config/other.yaml").write_text(yaml.safe_dump(other))
    before = netcdf_arrays(wd / "results")
    out = snakemake(wd, "-j", "2", "--configfile", "config/other.yaml", check=False)
    assert out.returncode != 0
    text = out.stdout + out.stderr
    assert "results/tiny/ was made by config ['config/config.yaml']" in text and "n_elements" in text
    assert_same_arrays(before, netcdf_arrays(wd / "results"))


def test_jobs_run_the_checkouts_library_and_record_it(studies):
    import netCDF4

    wd = studies["2"]
    for name in (
        "passages/nominal/D1/0.4/test/000.nc",
        "features/nominal/D1/0.4/test/000.nc",
        "detection.nc",
    ):
        with netCDF4.Dataset(wd / "results/tiny" / name) as ds:
            assert ds.getncattr("vbishm.path") == str(wd / "workflow/vbishm"), name
            assert ds.getncattr("vbishm.git_commit") and ds.getncattr("vbishm.version")
    with netCDF4.Dataset(wd / "results/tiny/detection.nc") as ds:
        # every setting upstream of the detection file is in its attributes
        assert ds.getncattr("physics.simulation.noise_ratio") == 0.05
        assert list(ds.getncattr("features.arima.order")) == [1, 0, 1]


def test_the_workflow_runs_as_a_snakemake_module_from_another_folder_to_the_same_bytes(studies, tmp_path):
    """Another repository's Snakefile uses this workflow as a module, by the path of its Snakefile."""
    wd = tmp_path / "another"
    (wd / "config").mkdir(parents=True)
    write_config(wd, TINY)
    snakefile = str(studies["2"] / "Snakefile")
    (wd / "Snakefile").write_text(
        'configfile: "config/config.yaml"\n\n\n'
        f"module vbishm:\n    snakefile:\n        {snakefile!r}\n    config:\n        config\n\n\n"
        "use rule * from vbishm as vbishm_*\n"
    )
    snakemake(wd, "-j2")
    assert_same_arrays(netcdf_arrays(wd / "results"), netcdf_arrays(studies["2"] / "results"))

    def rows(root):  # summary.csv bar its comment lines (they name the run's paths)
        text = (root / "results/tiny/summary.csv").read_text()
        return [line for line in text.splitlines() if not line.startswith("#")]

    assert rows(wd) == rows(studies["2"])


def test_every_module_a_job_imported_is_in_its_scripts_digest(studies):
    """What the digest reads from the import statements against what each job really imported."""
    from vbishm import digests

    jobs = [json.loads(line) for line in (studies["1"] / "imports.jsonl").read_text().splitlines()]
    assert {j["script"] for j in jobs} >= {"simulate_passage.py", "fit_features.py", "detect.py"}, jobs
    for job in jobs:
        missing = set(job["modules"]) - set(digests.script_modules(job["script"]))
        assert not missing, f"{job['script']} imported {sorted(missing)}, which its digest does not cover"


def rules_of_scripts() -> dict[str, set[str]]:
    """Rule names by the script they run, read from workflow/rules (``use rule`` inherits it)."""
    script_of, current = {}, None
    for smk in sorted((REPO / "workflow/rules").glob("*.smk")):
        for line in smk.read_text().splitlines():
            if m := re.match(r"\s*(?:rule (\w+):|use rule (\w+) as (\w+))", line):
                current = m.group(1) or m.group(3)
                if m.group(2) in script_of:
                    script_of[current] = script_of[m.group(2)]
            elif m := re.match(r'\s*f"(\w+)\{[\w.]+\}"', line):  # a bundle's rule: name{suffix}
                current = m.group(1)
            elif m := re.search(r'"\.\./scripts/(\w+\.py)"', line):
                script_of[current] = m.group(1)
    rules: dict[str, set[str]] = {}
    for rule, script in script_of.items():
        rules.setdefault(script, set()).add(rule)
    return rules


# one module of each floor, and modules no job imports (the plan's), which must rerun nothing;
# an edit to the kernel's C source is refused before any job until it is rebuilt (pip install)
EDITED = [
    "workflow/vbishm/bridge.py",
    "workflow/vbishm/features/arima.py",
    "workflow/vbishm/features/deflection.py",
    "workflow/vbishm/files/detection_file.py",
    "workflow/vbishm/detection/zones.py",
    "workflow/vbishm/plots/detection.py",
    "workflow/vbishm/verdict.py",
    "workflow/vbishm/config.py",
    "workflow/vbishm/guards.py",
]


@pytest.fixture(scope="module")
def study_rules(studies):
    """The rules of the tiny study's DAG."""
    out = snakemake(studies["2"], "-n", "--forceall")
    return set(planned_jobs_of(out.stdout + out.stderr))


@pytest.mark.parametrize("module", EDITED)
def test_editing_a_module_reruns_exactly_the_jobs_whose_scripts_import_it(copy_of, study_rules, module):
    """Snakemake's own answer to forcing the rules whose scripts import the module (and what
    follows them) is the job list of the edit's rerun."""
    from vbishm import digests

    wd = copy_of()
    name = module.removeprefix("workflow/").removesuffix(".py").replace("/", ".")
    by_script = rules_of_scripts()
    # every job of the study runs a script the parser found (or the reading above is wrong)
    assert study_rules - {"all"} <= {r for rules in by_script.values() for r in rules}, by_script
    forced = sorted(r for s, rules in by_script.items() if name in digests.script_modules(s) for r in rules)
    # only the rules this study has: forcing one it lacks (a measured study's monitor) adds it
    forced = [r for r in forced if r in study_rules]
    forcing = snakemake(wd, "-n", "--forcerun", *forced) if forced else None
    expected = planned_jobs_of(forcing.stdout + forcing.stderr) if forcing else {}
    with open(wd / module, "a") as fh:
        fh.write("\n# an edit\n")
    assert planned_jobs(wd) == expected, (module, forced)


def test_corrupt_feature_file_is_named_and_regenerated(copy_of, studies):
    wd = copy_of()
    target = wd / "results/tiny/features/nominal/D1/0.4/test/001.nc"
    flip_used_bytes(target)
    write_config(wd, changed(lambda c: c["detection"].update(threshold={"level": 0.95}), PER_PASSAGE))
    out = snakemake(wd, "-j", "2", check=False)
    assert out.returncode != 0
    assert "features/nominal/D1/0.4/test/001.nc" in out.stdout + out.stderr
    assert target.with_name("001.nc.corrupt").exists() and not target.exists()
    snakemake(wd, "-j", "2")
    again = netcdf_arrays(wd / "results/tiny/features")["nominal/D1/0.4/test/001.nc"]
    original = netcdf_arrays(studies["2"] / "results/tiny/features")["nominal/D1/0.4/test/001.nc"]
    assert_same_arrays({"f": again}, {"f": original})


def test_a_damaged_store_is_named_and_gathered_again_from_its_passages_files(copy_of, studies):
    """A state's store with flipped bytes: detection names it and moves it aside, and one plain
    run gathers it again from the feature files, fitting nothing."""
    wd = copy_of()
    store = wd / "results/tiny/features/nominal/D1/0.4/test.nc"
    flip_used_bytes(store)
    said = failing_run(wd)
    assert "features/nominal/D1/0.4/test.nc" in said, said[-3000:]
    assert store.with_name("test.nc.corrupt").exists() and not store.exists()
    planned = planned_jobs(wd)
    assert planned.get("gather_state") == 1, planned
    assert not {"simulate_passage", "fit_features", "deflection_features"} & set(planned), planned
    snakemake(wd, "-j2")
    assert_same_arrays(netcdf_arrays(studies["2"] / "results"), netcdf_arrays(wd / "results"))


def test_a_store_copied_over_another_states_is_named_and_healed(copy_of, studies):
    """Every checksum of the healthy state's store is sound at the damaged state's path; its
    own identity gives it away, and one rerun gathers the right one."""
    wd = copy_of()
    features = wd / "results/tiny/features/nominal"
    shutil.copy(features / "healthy/0/test.nc", features / "D1/0.4/test.nc")
    said = failing_run(wd)
    assert "not the store its path names: it says healthy/0/test, its path D1/0.4/test" in said, said[-3000:]
    snakemake(wd, "-j2")
    assert_same_arrays(netcdf_arrays(studies["2"] / "results"), netcdf_arrays(wd / "results"))


def test_the_stores_hold_exactly_what_the_per_passage_files_hold(studies):
    """Detection's matrices from the states' stores, and read from the per-passage files one by
    one as before the stores: every array and field identical."""
    from vbishm.detection import inputs
    from vbishm.plan import Plan

    wd = studies["2"]
    plan = Plan.from_config(yaml.safe_load((wd / "results/tiny/study.yaml").read_text())["config"])
    states = list(plan.states)
    stores = plan.detection_inputs("nominal")
    keys = plan.baseline_keys(), [k for st in states for k in plan.test_keys(st)]
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(wd)
        for pattern, prefix, load in (
            ("features/{cell}/{case}/{severity}/{role}/{seed}.nc", "", inputs.load_matrices),
            ("deflection/{cell}/{case}/{severity}/{role}/{seed}.nc", "deflection_", inputs.load_deflection),
        ):
            files = [plan.files(pattern, k, "nominal") for k in keys]
            one_by_one = load(*files, states)
            gathered = load(stores[f"{prefix}baseline"], stores[f"{prefix}test"], states)
            for field in one_by_one.__dataclass_fields__:
                a, b = getattr(one_by_one, field), getattr(gathered, field)
                if isinstance(a, np.ndarray):
                    assert a.dtype == b.dtype and np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), field
                else:
                    assert a == b, field


@pytest.fixture(scope="module")
def other_seed(tmp_path_factory):
    """The tiny study under its own name with another seed, as another checkout would hold it."""
    wd = make_workdir(tmp_path_factory.mktemp("seed8"), changed(lambda c: c["observations"].update(seed=8)))
    snakemake(wd, "-j", "2", "detection")
    return wd


def test_valid_files_that_are_not_theirs_are_named_and_healed_in_one_rerun(copy_of, studies, other_seed):
    """A baseline feature file copied over another and a deflection file of another study pass
    every checksum; their attributes give them away, both are moved aside by one failing run,
    and the next run regenerates them bit for bit."""
    wd = copy_of()
    features = wd / "results/tiny/features/nominal/healthy/0/baseline"
    shutil.copy(features / "001.nc", features / "000.nc")
    foreign = "results/tiny/deflection/nominal/D1/0.4/test/001.nc"
    shutil.copy(other_seed / foreign, wd / foreign)
    out = snakemake(wd, "-j", "2", check=False)
    said = out.stdout + out.stderr
    assert out.returncode != 0
    assert "baseline/000.nc" in said and "not the file its path names" in said, said[-3000:]
    assert "test/001.nc" in said, said[-3000:]
    assert (features / "000.nc.corrupt").exists() and (wd / (foreign + ".corrupt")).exists()
    snakemake(wd, "-j", "2")
    assert_same_arrays(
        netcdf_arrays(wd / "results/tiny/features"), netcdf_arrays(studies["2"] / "results/tiny/features")
    )
    assert_same_arrays(
        netcdf_arrays(wd / "results/tiny/deflection"), netcdf_arrays(studies["2"] / "results/tiny/deflection")
    )
    assert_same_arrays(
        {"d": netcdf_arrays(wd / "results")["tiny/detection.nc"]},
        {"d": netcdf_arrays(studies["2"] / "results")["tiny/detection.nc"]},
    )


def failing_run(wd: Path) -> str:
    """A plain ``snakemake -j2`` that must fail; what it printed."""
    out = snakemake(wd, "-j2", check=False)
    said = out.stdout + out.stderr
    assert out.returncode != 0, f"the run did not fail: {said[-3000:]}"
    return said


def test_a_healthy_feature_file_over_a_damaged_one_is_named_and_healed(copy_of, studies):
    wd = copy_of()
    features = wd / "results/tiny/features/nominal"
    shutil.copy(features / "healthy/0/test/001.nc", features / "D1/0.4/test/001.nc")
    said = failing_run(wd)
    assert "D1/0.4/test/001.nc" in said, said[-3000:]
    assert "its attributes say healthy/0/test/1, its path D1/0.4/test/1" in said, said[-3000:]
    assert (features / "D1/0.4/test/001.nc.corrupt").exists()
    snakemake(wd, "-j", "2")
    assert_same_arrays(netcdf_arrays(studies["2"] / "results"), netcdf_arrays(wd / "results"))


@pytest.mark.parametrize("name", ["detection.nc", "summary.csv"])
def test_another_studys_detection_file_is_refused_and_made_again(copy_of, studies, other_seed, name):
    """Another study's detection.nc or summary.csv, at this study's path with every checksum
    sound: the figures and the report page refuse it, it is moved aside, and one plain run
    makes the study again, captions included (the report page embeds the figures, whose
    metadata name the folder they were drawn in)."""
    wd = copy_of()
    # a table comes with its sidecar (summary.json), which holds its digest and settings
    for copied in {name, name.replace(".csv", ".json")}:
        shutil.copy(other_seed / "results/tiny" / copied, wd / "results/tiny" / copied)
    found = scrub(wd)  # the scrub says so too, from the study's run record
    listed = f"results/tiny/{name}: not this study's file"
    assert found.returncode == 1 and listed in found.stdout, found.stdout
    said = failing_run(wd)
    assert name in said and "not this study's file" in said, said[-3000:]
    assert (wd / "results/tiny" / f"{name}.corrupt").exists(), f"{name} was not moved aside"
    snakemake(wd, "-j2")
    assert_same_arrays(netcdf_arrays(studies["2"] / "results"), netcdf_arrays(wd / "results"))
    captions = [p.relative_to(wd) for p in (wd / "results/tiny/figures").glob("*.rst")]
    assert len(captions) >= 3
    for rel in captions:
        assert (wd / rel).read_text() == (studies["2"] / rel).read_text(), f"{rel} is not the clean run's"
    assert planned_jobs(wd) == {}


def test_a_passage_copied_over_another_is_resimulated_not_fitted(copy_of, studies):
    wd = copy_of()
    passages = wd / "results/tiny/passages/nominal/healthy/0/baseline"
    shutil.copy(passages / "001.nc", passages / "000.nc")
    out = snakemake(wd, "-j", "2", check=False)
    said = out.stdout + out.stderr
    assert out.returncode != 0 and "baseline/000.nc" in said and "not the file its path names" in said
    assert (passages / "000.nc.corrupt").exists()
    snakemake(wd, "-j", "2")
    assert_same_arrays(
        netcdf_arrays(wd / "results/tiny/passages"), netcdf_arrays(studies["2"] / "results/tiny/passages")
    )
    assert_same_arrays(
        netcdf_arrays(wd / "results/tiny/features"), netcdf_arrays(studies["2"] / "results/tiny/features")
    )


def test_truncated_passage_is_named_and_regenerated(copy_of, studies):
    wd = copy_of()
    target = wd / "results/tiny/passages/nominal/healthy/0/baseline/002.nc"
    target.write_bytes(target.read_bytes()[:5000])
    write_config(wd, changed(lambda c: c["features"]["arima"].update(order=[2, 0, 1]), PER_PASSAGE))
    out = snakemake(wd, "-j", "2", check=False)
    assert out.returncode != 0 and "baseline/002.nc" in out.stdout + out.stderr
    snakemake(wd, "-j", "2")
    again = netcdf_arrays(wd / "results/tiny/passages")["nominal/healthy/0/baseline/002.nc"]
    original = netcdf_arrays(studies["2"] / "results/tiny/passages")["nominal/healthy/0/baseline/002.nc"]
    assert_same_arrays({"p": again}, {"p": original})


def truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def edit_a_number(path: Path) -> None:
    """A valid CSV still: one digit of the first data row changed."""
    lines = path.read_text().splitlines(keepends=True)
    data = [i for i, line in enumerate(lines) if not line.startswith("#")]
    k = next(i for i in data[1:] if any(c.isdigit() for c in lines[i]))
    j = next(i for i, c in enumerate(lines[k]) if c.isdigit())
    lines[k] = lines[k][:j] + str((int(lines[k][j]) + 1) % 10) + lines[k][j + 1 :]
    path.write_text("".join(lines))


def garble(path: Path) -> None:
    path.write_bytes(bytes(range(128, 256)) * 8)


DAMAGES = {
    "truncated detection.nc": ("detection.nc", truncate),
    "an edited summary.csv": ("summary.csv", edit_a_number),
    "a half summary.csv": ("summary.csv", truncate),
    "a garbled order_selection.csv": ("order_selection.csv", garble),
}


@pytest.mark.parametrize("what", list(DAMAGES))
def test_a_damaged_output_is_named_moved_aside_and_made_again(copy_of, studies, what):
    """The job that reads it names it and moves it aside; the next plain run makes it again, and
    the study is what a clean run gives."""
    name, damage = DAMAGES[what]
    wd = copy_of()
    damage(wd / "results/tiny" / name)
    out = snakemake(wd, "-j2", check=False)
    said = out.stdout + out.stderr
    assert name in said and ("corrupt" in said or "moved to" in said), said[-3000:]
    assert (wd / "results/tiny" / f"{name}.corrupt").exists(), f"{name} was not moved aside"
    snakemake(wd, "-j2")
    assert_same_arrays(netcdf_arrays(studies["2"] / "results"), netcdf_arrays(wd / "results"))
    for table in ("summary.csv", "order_selection.csv"):
        fresh, clean = ((root / "results/tiny" / table).read_text() for root in (wd, studies["2"]))
        assert fresh == clean, table
    assert planned_jobs(wd) == {}, "the healed study is not complete"


def scrub(wd: Path, *args: str) -> subprocess.CompletedProcess:
    """``python -m vbishm.verify results/tiny``, as a user types it in the study's folder."""
    cmd = [sys.executable, "-m", "vbishm.verify", "results/tiny", *args]
    return run_bounded(cmd, "the scrub", 300, cwd=wd)


def test_the_scrub_lists_every_file_damaged_in_place_and_one_rerun_heals_them(copy_of, studies):
    """Bit rot that keeps the modification time: 20 files of every kind, invisible to Snakemake,
    each listed by the scrub; after --quarantine one plain run makes the study again."""
    from vbishm import verify

    wd = copy_of()
    res = wd / "results/tiny"
    files = [p for p in verify.study_files(res) if verify.checker(p)]

    def kind(p: Path) -> str:
        parts = p.relative_to(res).parts
        return parts[0] if p.suffix == ".nc" and len(parts) > 1 else p.suffix

    rng = np.random.default_rng(23)
    by_kind: dict[str, list[Path]] = {}
    for p in files:
        by_kind.setdefault(kind(p), []).append(p)
    chosen = {by_kind[k][rng.integers(len(by_kind[k]))] for k in by_kind}  # one of every kind
    rest = [p for p in files if p not in chosen]
    chosen |= {rest[i] for i in rng.choice(len(rest), size=20 - len(chosen), replace=False)}
    assert {kind(p) for p in chosen} == set(by_kind) >= {"passages", "features", "deflection", ".csv", ".png"}
    for i, p in enumerate(sorted(chosen)):
        st = p.stat()
        flip_used_bytes(p, n=40 if p.suffix == ".nc" else 4, seed=i)
        os.utime(p, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert planned_jobs(wd) == {}, "Snakemake saw the damage (the mtimes were meant to be kept)"
    found = scrub(wd)
    assert found.returncode == 1, found.stdout + found.stderr
    listed = {line.split(": ")[0] for line in found.stdout.splitlines() if line.startswith("results/")}
    assert listed == {str(p.relative_to(wd)) for p in chosen}, found.stdout
    assert scrub(wd, "--quarantine").returncode == 1
    snakemake(wd, "-j2")
    assert_same_arrays(netcdf_arrays(studies["2"] / "results"), netcdf_arrays(wd / "results"))
    for p in chosen:
        assert p.exists(), f"{p} was not made again"
    clean = scrub(wd)
    assert clean.returncode == 0 and "all good" in clean.stdout, clean.stdout
    assert planned_jobs(wd) == {}


def test_rounded_damage_zone_is_reported_to_the_user(tmp_path):
    wd = make_workdir(tmp_path / "rounded", changed(lambda c: c["damage"].update(length=3.0)))
    out = snakemake(wd, "-n")
    assert "Warning: damage.cases.D1: 3 m requested but 5 m of girder is damaged" in out.stdout + out.stderr


def test_reordering_the_cases_changes_nothing_but_order(tmp_path):
    """States travel by name: the same study with its cases listed the other way round gives
    the same numbers for every state, in the other order."""
    two = {"D1": 25.0, "D2": 12.5}
    runs = {}
    for name, cases in (("ab", two), ("ba", dict(reversed(list(two.items()))))):
        wd = make_workdir(tmp_path / name, changed(lambda c, cases=cases: c["damage"].update(cases=cases)))
        snakemake(wd, "-j", "2", "detection")  # a contract target: the figures are not compared
        runs[name] = netcdf_arrays(wd / "results")["tiny/detection.nc"]
    a, b = runs["ab"], runs["ba"]
    order = [0, 2, 1]  # healthy, D1, D2 <-> healthy, D2, D1
    for var in ("mahalanobis_sq", "damage_index", "detection_rate", "auc", "location_deflection_m"):
        np.testing.assert_array_equal(a[var][order], b[var], err_msg=var)
    np.testing.assert_array_equal(a["threshold"], b["threshold"])
