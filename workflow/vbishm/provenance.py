"""What made a file: the code's version, git commit and location, and each stage's code digest.

A stage's digest hashes the source of the library modules its results depend
on. The workflow passes it to each rule as a parameter, so that editing the
physics reruns the simulations, editing the features reruns the fits, and
editing detection or plots reruns only those (Snakemake reruns a job whose
parameters changed).
"""

from __future__ import annotations

import hashlib
import subprocess
from functools import cache
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent

STAGES: dict[str, tuple[str, ...]] = {
    "simulate": (
        "bridge.py",
        "vehicle.py",
        "roughness.py",
        "interaction.py",
        "sampling.py",
        "passage.py",
        "config.py",
        "states.py",
        "io.py",
    ),
    "features": (
        "features/__init__.py",
        "features/arima.py",
        "features/kernel.py",
        "features/_arma.c",
        "features/statsmodels_engine.py",
        "features/stationarity.py",
        "features/selection.py",
        "io.py",
    ),
    "ingest": (
        "measured/units.py",
        "measured/readers.py",
        "measured/manifest.py",
        "measured/ingest.py",
        "passage.py",
        "states.py",
        "io.py",
    ),
    "deflection": ("features/deflection.py", "io.py"),
    "detect": ("detection/*.py", "states.py", "io.py"),
    "monitor": ("measured/monitoring.py", "detection/*.py", "states.py", "io.py"),
    "plots": ("plots.py", "report.py", "front.py", "verdict.py", "measured/figure.py"),
}
"""Library files each stage's results depend on (globs relative to the package)."""


def stage_digest(stage: str) -> str:
    """SHA-256 (16 hex digits) over the sources of one stage's modules, in name order."""
    h = hashlib.sha256()
    for pattern in STAGES[stage]:
        for path in sorted(PACKAGE.glob(pattern)):
            h.update(path.relative_to(PACKAGE).as_posix().encode())
            h.update(path.read_bytes())
    return h.hexdigest()[:16]


ENV = "VBISHM_CODE_IDENTITY"
"""Set by the workflow once per run, so that each job does not ask git again (50 ms a job)."""


@cache
def code_identity() -> dict[str, str]:
    """``vbishm.version``, ``vbishm.git_commit`` (``+dirty`` with uncommitted changes) and ``vbishm.path``."""
    import json
    import os
    from importlib.metadata import PackageNotFoundError, version

    known = os.environ.get(ENV)
    if known:
        identity = json.loads(known)
        if identity.get("vbishm.path") == str(PACKAGE):
            return identity

    try:
        lib = version("vbishm")
    except PackageNotFoundError:
        lib = "unknown"
    return {"vbishm.version": lib, "vbishm.git_commit": _git_commit(), "vbishm.path": str(PACKAGE)}


def _git_commit() -> str:
    try:
        head = subprocess.run(
            ["git", "-C", str(PACKAGE), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5
        )
        if head.returncode != 0:
            return "none (not a git checkout)"
        dirty = subprocess.run(
            ["git", "-C", str(PACKAGE), "status", "--porcelain", "--untracked-files=no", "--", "."],
            capture_output=True,
            text=True,
            timeout=5,
        )
        return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown (git not available)"
