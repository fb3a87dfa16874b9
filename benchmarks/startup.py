"""Snakemake's start-up with and without the SLURM executor plugin, side by side in one run.

    python benchmarks/run.py --only startup

A no-op dry run (``snakemake -n`` on a finished tiny study) in the running environment, which
``pip install -e '.[test]'`` makes without the plugin, and the same with the plugin on
PYTHONPATH, as ``pip install -e '.[cluster]'`` (and, before, the test extra) gives it. The
plugin runs ``scontrol show config`` at import: where SLURM's client is installed and no
slurmctld answers, that waits about 9 s; where there is no ``scontrol`` it fails at once.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "benchmarks" / "results"
TARGET_S = 0.5  # the test extra's no-op dry run within this of the plugin-free one


def _dry_run(wd: Path, env: dict[str, str]) -> float:
    exe = str(Path(sys.executable).with_name("snakemake"))
    t = time.perf_counter()
    out = subprocess.run([exe, "-n"], cwd=wd, capture_output=True, text=True, env=env, timeout=300)
    wall = time.perf_counter() - t
    if out.returncode or "Nothing to be done" not in out.stdout + out.stderr:
        raise RuntimeError(f"the no-op dry run failed:\n{out.stderr[-3000:]}")
    return wall


def _controller() -> str:
    if shutil.which("scontrol") is None:
        return "no scontrol on PATH"
    try:
        ok = subprocess.run(["scontrol", "ping"], capture_output=True, text=True, timeout=30).returncode == 0
    except subprocess.TimeoutExpired:
        ok = False
    return "scontrol installed, slurmctld answers" if ok else "scontrol installed, no slurmctld answers"


def run(repeat: int = 5) -> list[dict]:
    sys.path.insert(0, str(REPO / "benchmarks"))
    sys.path.insert(0, str(REPO / "tests" / "cluster"))
    import cluster
    import plugin

    with_plugin = plugin.install(OUT / "slurm-plugin")
    cfg = yaml.safe_load((REPO / "tests/data/tiny.yaml").read_text())
    with tempfile.TemporaryDirectory() as tmp:
        wd = cluster.workdir(Path(tmp), cfg)
        cluster.run(wd, "-j2")
        env = {**os.environ}
        env.pop("PYTHONPATH", None)
        plain = statistics.median(_dry_run(wd, env) for _ in range(repeat))
        loaded = statistics.median(_dry_run(wd, with_plugin) for _ in range(repeat))
    where = _controller()
    # the target holds by construction where the running environment has no plugin to load; where
    # it has one (the [test] extra grew it again), the plain run is the slow one: missed
    plugin_free = importlib.util.find_spec("snakemake_executor_plugin_slurm") is None
    return [
        {"section": "startup", "case": "no-op dry run, running environment", "median_s": plain,
         "target": f"within {TARGET_S} s of the plugin-free run (no plugin installed here: "
                   f"{plugin_free})", "status": "met" if plugin_free else "missed"},
        {"section": "startup", "case": f"no-op dry run with the SLURM plugin ({where})", "median_s": loaded,
         "extra_s": loaded - plain, "target": "", "status": ""},
    ]  # fmt: skip
