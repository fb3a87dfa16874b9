"""What the workflow tests share: a copy of this checkout to run Snakemake in as a user does,
the tiny study's config, and Snakemake run with a timeout."""

import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml

REPO = Path(__file__).resolve().parents[2]
TINY = yaml.safe_load((REPO / "tests/data/tiny.yaml").read_text())
# one job a passage, for the tests that follow single passages' jobs, logs and reruns (the
# studies fixture, which the healing and rerun tests copy); the others run TINY's default
# layout, a state's passages a job, as a user's study does (15 jobs fewer, 5 of its 22 CPU-s)
PER_PASSAGE = {**TINY, "passages_per_job": 1}


def make_workdir(path: Path, cfg: dict) -> Path:
    """A copy of this checkout (Snakefile, profiles, workflow) with ``cfg`` as its config,
    so that Snakemake runs there exactly as a user runs it: ``snakemake -j2`` in the folder."""
    path.mkdir(parents=True, exist_ok=True)
    shutil.copy2(REPO / "Snakefile", path / "Snakefile")
    ignore = shutil.ignore_patterns("__pycache__", "*.corrupt")
    for folder in ("profiles", "workflow"):
        shutil.copytree(REPO / folder, path / folder, ignore=ignore, dirs_exist_ok=True)
    (path / "config").mkdir(exist_ok=True)
    write_config(path, cfg)
    return path


def write_config(path: Path, cfg: dict) -> None:
    (path / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))


SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


def env_with_path(*folders: Path | str) -> dict[str, str]:
    """This process's environment with ``folders`` first on PYTHONPATH (a plug-in's install
    folder, a study folder holding a plug-in's module)."""
    inherited = os.environ.get("PYTHONPATH")
    return {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [*map(str, folders), inherited]))}


def snakemake_command(workdir: Path, *args: str) -> list[str]:
    """What a user types in the study's folder: ``snakemake <args>`` (the profile does the rest)."""
    return [SNAKEMAKE, *args]


# s: the longest a test's Snakemake may take (the tiny study runs in about 20 s, a SLURM run of
# it in a few minutes); a run that hangs (a status query that never answers) fails with this
SNAKEMAKE_TIMEOUT = 600.0


def run_bounded(cmd: list[str], what: str, timeout: float, **kw) -> subprocess.CompletedProcess:
    """``subprocess.run`` in a session of its own: past ``timeout`` the whole process group
    (Snakemake and its jobs) is killed and the test fails, saying what it waited for."""
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True, **kw
    )
    try:
        stdout, stderr = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        stdout, stderr = proc.communicate()
        raise AssertionError(
            f"{what} did not finish within {timeout:g} s and was killed:\n{stdout[-3000:]}\n{stderr[-5000:]}"
        ) from None
    return subprocess.CompletedProcess(cmd, proc.returncode, stdout, stderr)


def snakemake(
    workdir: Path, *args: str, check: bool = True, env=None, timeout: float = SNAKEMAKE_TIMEOUT
) -> subprocess.CompletedProcess:
    what = f"snakemake {' '.join(args)} in {workdir}"
    out = run_bounded(snakemake_command(workdir, *args), what, timeout, cwd=workdir, env=env)
    if check and out.returncode != 0:
        raise AssertionError(
            f"snakemake {' '.join(args)} failed:\n{out.stdout[-3000:]}\n{out.stderr[-5000:]}"
        )
    return out


def planned_jobs(workdir: Path) -> dict[str, int]:
    """Rule -> job count of a dry run ({} when nothing is to be done)."""
    out = snakemake(workdir, "-n")
    return planned_jobs_of(out.stdout + out.stderr)


def planned_jobs_of(text: str) -> dict[str, int]:
    """Rule -> job count of a dry run's printed job stats."""
    counts: dict[str, int] = {}
    if "Job stats:" not in text:
        return counts
    table = text.split("Job stats:")[1].split("\n\n")[0]
    for line in table.splitlines()[3:]:
        parts = line.split()
        if len(parts) == 2 and parts[0] != "total":
            counts[parts[0]] = int(parts[1])
    return counts


def flip_used_bytes(path: Path, n: int = 40, seed: int = 0) -> None:
    data = bytearray(path.read_bytes())
    used = np.flatnonzero(np.frombuffer(bytes(data), dtype=np.uint8))
    for pos in np.random.default_rng(seed).choice(used, size=n, replace=False):
        data[pos] ^= 0xFF
    path.write_bytes(bytes(data))


def changed(cfg_change, base: dict = TINY):
    """A copy of ``base`` (the tiny study) with ``cfg_change`` applied to it."""
    cfg = yaml.safe_load(yaml.safe_dump(base))
    cfg_change(cfg)
    return cfg


def netcdf_arrays(root: Path) -> dict[str, dict[str, np.ndarray]]:
    import netCDF4

    out = {}
    for f in sorted(root.rglob("*.nc")):
        with netCDF4.Dataset(f) as ds:
            ds.set_auto_mask(False)
            out[str(f.relative_to(root))] = {k: np.asarray(v[:]) for k, v in ds.variables.items()}
    return out


def assert_same_arrays(a: dict, b: dict) -> None:
    """Every variable of every file bit-identical (NaN where NaN)."""
    assert a.keys() == b.keys()
    for name in a:
        assert a[name].keys() == b[name].keys(), name
        for var, x in a[name].items():
            assert np.array_equal(x, b[name][var], equal_nan=x.dtype.kind == "f"), (name, var)
