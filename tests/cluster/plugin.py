"""The SLURM executor plugin beside the running environment, for cluster runs only.

Installed into the environment, Snakemake imports the plugin at every start, and the plugin
runs ``scontrol show config``: where no slurmctld answers, that waits about 9 s, on every
``snakemake`` call of the suite. So the ``[test]`` extra leaves the plugin out, and the runs
that are meant for a cluster get it from a folder of its own on ``PYTHONPATH``:
``pyproject.toml``'s ``[cluster]`` requirements, installed there with whatever they need
that the running environment lacks (its job-step plugin), and nothing the environment has.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tomllib
from importlib import metadata
from pathlib import Path

from packaging.requirements import Requirement

REPO = Path(__file__).resolve().parents[2]
PIP_TIMEOUT = 600  # s: a download from PyPI, or the wheel cache


def cluster_requirements() -> list[str]:
    """The ``[cluster]`` extra of pyproject.toml: one place says which plugin version."""
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    return list(project["optional-dependencies"]["cluster"])


def _installed(req: Requirement) -> bool:
    try:
        return req.specifier.contains(metadata.version(req.name), prereleases=True)
    except metadata.PackageNotFoundError:
        return False


def _pip(target: Path, requirements: list[str]) -> None:
    cmd = [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(target)]
    try:
        out = subprocess.run(cmd + requirements, capture_output=True, text=True, timeout=PIP_TIMEOUT)
    except subprocess.TimeoutExpired as exc:
        raise RuntimeError(f"pip install {requirements} did not finish within {PIP_TIMEOUT} s") from exc
    if out.returncode != 0:
        raise RuntimeError(f"pip install {requirements} into {target} failed:\n{out.stderr[-3000:]}")


def _missing(target: Path) -> list[str]:
    """Requirements of what ``target`` holds that neither it nor the running environment meets."""
    have = {d.metadata["Name"].lower().replace("_", "-") for d in metadata.distributions(path=[str(target)])}
    out = []
    for dist in metadata.distributions(path=[str(target)]):
        for text in dist.requires or []:
            req = Requirement(text)
            if req.marker is not None and not req.marker.evaluate({"extra": ""}):
                continue
            if req.name.lower().replace("_", "-") not in have and not _installed(req):
                out.append(str(req))
    return sorted(set(out))


def install(target: Path) -> dict[str, str]:
    """Install the plugin into ``target`` (once: a folder that has it is reused) and return the
    environment a cluster run of Snakemake needs: ``target`` first on ``PYTHONPATH``."""
    target = Path(target)
    marker = target / ".complete"
    if not marker.exists():
        target.mkdir(parents=True, exist_ok=True)
        _pip(target, cluster_requirements())
        for _ in range(5):  # the plugin's own requirements, then theirs
            missing = _missing(target)
            if not missing:
                break
            _pip(target, missing)
        marker.write_text("\n".join(cluster_requirements()) + "\n")
    path = os.pathsep.join(p for p in (str(target), os.environ.get("PYTHONPATH", "")) if p)
    return {**os.environ, "PYTHONPATH": path}
