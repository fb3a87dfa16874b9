"""What made a file: the code's version, git commit and location.

Each job records them in its outputs' attributes (:mod:`vbishm.pipeline.job`); what
decides whether a job reruns is its script's code digest (:mod:`vbishm.pipeline.digests`).
"""

from __future__ import annotations

import subprocess
from functools import cache
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent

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
