"""The workflow's reruns: bundles, incremental changes, killed and concurrent runs, grids."""

import os
import shutil
import signal
import socket
import subprocess
import time
from pathlib import Path

import pytest
import yaml
from helpers.workflow import (
    PER_PASSAGE,
    SNAKEMAKE_TIMEOUT,
    TINY,
    assert_same_arrays,
    changed,
    make_workdir,
    netcdf_arrays,
    planned_jobs,
    planned_jobs_of,
    snakemake,
    snakemake_command,
    write_config,
)

pytestmark = pytest.mark.workflow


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
    from vbishm.study.checks import cross_keys as config
    from vbishm.study.plan import Plan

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
