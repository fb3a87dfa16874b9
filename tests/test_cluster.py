"""The tiny study on a real single-node SLURM, through the shipped profile, as a user runs it.

``tests/cluster/slurm.sh up`` installs (Debian), configures and starts SLURM on this machine;
the tests are skipped, with its reason, only where that is impossible (not root, no apt-get).
"""

import filecmp
import os
import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest
from helpers.workflow import (
    REPO,
    SNAKEMAKE_TIMEOUT,
    TINY,
    flip_used_bytes,
    make_workdir,
    planned_jobs_of,
    snakemake,
    snakemake_command,
)

pytestmark = [pytest.mark.workflow, pytest.mark.cluster]

SLURM = REPO / "tests/cluster/slurm.sh"
# a single node with a local disk shows a job's files at once: the latency a user there sets
# (docs/cluster.md); the profile's 60 s is paid four times by the failed-job test otherwise
PROFILE = ("--profile", "profiles/slurm", "--latency-wait", "5")
# the passage stages' rules (their names carry a bundle suffix): one cluster job per bundle
PASSAGE_STAGES = ("simulate_passage", "fit_features", "deflection_features")
# per-run files that are not results: logs, timings, the run record
NOT_RESULTS = {"logs", "benchmarks", "study.yaml"}


def _min_job_age() -> int | None:
    """MinJobAge (s) as ``scontrol show config`` states it, None where scontrol does not answer."""
    try:
        out = subprocess.run(["scontrol", "show", "config"], capture_output=True, text=True, timeout=15)
    except (OSError, subprocess.TimeoutExpired):
        return None
    for line in out.stdout.splitlines():
        if line.strip().startswith("MinJobAge"):
            return int("".join(ch for ch in line.split("=", 1)[1] if ch.isdigit()) or 0)
    return None


@pytest.fixture(scope="module")
def slurm():
    """A SLURM that answers; the daemons this fixture started are stopped, whatever happens."""
    up = subprocess.run(["bash", str(SLURM), "up"], capture_output=True, text=True, timeout=900)
    if up.returncode == 3:
        pytest.skip(up.stderr.strip())
    assert up.returncode == 0, f"SLURM did not start:\n{up.stdout}\n{up.stderr}"
    try:
        # the profile's status command is squeue, which the plugin keeps only where scontrol
        # answers with MinJobAge >= 120 s; otherwise it falls back to sacct, which without an
        # accounting database never answers: a run would wait forever, so say so instead
        age = _min_job_age()
        assert age is not None and age >= 120, (
            f"scontrol show config gave MinJobAge={age}: the plugin would fall back to sacct, "
            "which has no accounting database here to answer (tests/cluster/slurm.sh sets 300 s)"
        )
        yield up.stdout.strip()
    finally:
        if up.stdout.strip() == "started":
            subprocess.run(["bash", str(SLURM), "down"], check=False, timeout=60)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """One copy of the checkout with the tiny study, run locally (``snakemake -j2``) first: its
    results are the reference of every cluster run, which each start from no results in the
    same folder (files record the checkout's path, so a run elsewhere differs in that)."""
    wd = make_workdir(tmp_path_factory.mktemp("cluster"), TINY)
    snakemake(wd, "-j2")
    reference = tmp_path_factory.mktemp("local") / "tiny"
    shutil.copytree(wd / "results" / "tiny", reference)
    return wd, reference


def result_files(root: Path) -> list[Path]:
    return sorted(
        p.relative_to(root)
        for p in root.rglob("*")
        # a quarantined file (<name>.corrupt) is kept for inspection, not a result
        if p.is_file() and p.relative_to(root).parts[0] not in NOT_RESULTS and p.suffix != ".corrupt"
    )


def assert_same_results(a: Path, b: Path) -> None:
    """Every result file of ``a`` exists in ``b`` with the same bytes, and no other."""
    files = result_files(a)
    assert files and files == result_files(b)
    differ = [str(f) for f in files if not filecmp.cmp(a / f, b / f, shallow=False)]
    assert not differ, f"differ from the local run: {differ}"


def no_results(study) -> tuple[Path, Path]:
    wd, reference = study
    shutil.rmtree(wd / "results" / "tiny", ignore_errors=True)
    return wd, reference


def test_slurm_run_equals_the_local_run_and_a_rerun_does_nothing(slurm, study, cluster_env):
    wd, local = no_results(study)
    out = snakemake(wd, *PROFILE, env=cluster_env)
    text = out.stdout + out.stderr
    assert "has been submitted with SLURM jobid" in text
    # bundled: one job per state and role, not one per passage
    assert "simulate_passage__000_003" in text and "rule simulate_passage:" not in text
    # fused: a state's simulation, fit and deflection are one cluster job (group "passages"),
    # and no passage stage is submitted on its own
    submitted = re.findall(r"submitted with SLURM jobid (\d+) \(log: (\S+?)\)", text)
    states = 1 + 1 + len(TINY["damage"]["cases"]) * len(TINY["damage"]["severities"])
    fused = [job for job, log in submitted if "/group_passages_" in log]
    assert len(fused) == states, submitted
    alone = [log for _, log in submitted for stage in PASSAGE_STAGES if f"/rule_{stage}" in log]
    assert not alone, alone
    # each asked for one core (the profile's `cores: 1`): its fit and deflection one after the other
    for job in fused:
        info = subprocess.run(["scontrol", "show", "job", job], capture_output=True, text=True, timeout=30)
        assert "NumCPUs=1 " in info.stdout, info.stdout
    assert_same_results(local, wd / "results" / "tiny")
    again = snakemake(wd, *PROFILE, env=cluster_env)
    assert "Nothing to be done" in again.stdout + again.stderr


def running_job(rule: str, timeout: float = 300.0) -> str:
    """The SLURM id of a running job of ``rule`` (the plugin puts the rule in the comment)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        listing = subprocess.run(
            ["squeue", "-h", "-o", "%i %T %k"], capture_output=True, text=True, timeout=30
        ).stdout
        for line in listing.splitlines():
            job, state, comment = (line.split(None, 2) + ["", ""])[:3]
            if state == "RUNNING" and rule in comment:
                return job
        time.sleep(0.2)
    raise AssertionError(f"no running job of {rule} within {timeout} s")


def test_cancelled_job_leaves_nothing_complete_and_is_redone(slurm, study, cluster_env):
    wd, local = no_results(study)
    run = subprocess.Popen(
        snakemake_command(wd, *PROFILE),
        cwd=wd,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=cluster_env,
        start_new_session=True,
    )
    try:
        job = running_job("simulate_passage__000_003")
        cancelled = time.time()
        subprocess.run(["scancel", job], check=True, timeout=30)
        try:
            text, _ = run.communicate(timeout=SNAKEMAKE_TIMEOUT)
        except subprocess.TimeoutExpired:
            raise AssertionError(f"the run did not end within {SNAKEMAKE_TIMEOUT:g} s of scancel") from None
    finally:
        if run.poll() is None:
            os.killpg(run.pid, signal.SIGKILL)
    assert "CANCELLED" in text or "failed" in text, text[-3000:]
    # the profile retries it; whatever survives of the cancelled job was made after the cancel
    if run.returncode != 0:
        snakemake(wd, *PROFILE, env=cluster_env)
    res = wd / "results" / "tiny"
    baseline = sorted((res / "passages/nominal/healthy/0/baseline").glob("*.nc"))
    assert len(baseline) == 4 and all(p.stat().st_mtime > cancelled for p in baseline)
    assert not list(res.rglob("*.tmp*"))
    assert_same_results(local, res)
    again = snakemake(wd, *PROFILE, env=cluster_env)
    assert "Nothing to be done" in again.stdout + again.stderr


def test_failed_job_is_retried_reported_and_resumed_after_the_fix(slurm, study, cluster_env):
    wd, local = no_results(study)
    snakemake(wd, "-j2", "passages")  # the passages locally, then a corrupt one on the cluster
    res = wd / "results" / "tiny"
    flip_used_bytes(res / "passages/nominal/healthy/0/baseline/002.nc")
    out = snakemake(wd, *PROFILE, check=False, env=cluster_env)
    text = out.stdout + out.stderr
    assert out.returncode != 0
    log = "results/tiny/logs/features/nominal/healthy/0/baseline/000-003.log"
    assert log in text, text[-4000:]
    # the first attempt's log, as the run printed it (the retry rewrites the file)
    assert "is corrupt" in text and "moved to" in text
    assert "Trying to restart job" in text, "the profile's one retry"
    # finished jobs are kept: the fix (a plain rerun) redoes only the corrupt passage's bundle
    dry = snakemake(wd, *PROFILE, "-n", env=cluster_env)
    plan = planned_jobs_of(dry.stdout + dry.stderr)
    assert plan.get("simulate_passage__000_003") == 1 and "simulate_passage__000_001" not in plan
    assert plan.get("fit_features__000_003") == 1 and "fit_features__000_001" not in plan
    snakemake(wd, *PROFILE, env=cluster_env)
    assert (res / "passages/nominal/healthy/0/baseline/002.nc.corrupt").exists()
    assert_same_results(local, res)
