"""The settings each aggregate file of a study is made with, and the digest its readers expect.

A figure, the report page and the detectability map read ``detection.nc`` and ``summary.csv``
and trust what they say; another study's copy would pass every checksum. The detect job
stores its settings in the file's attributes, so a reader compares their digest
(:func:`vbishm.files.identity.settings_digest`) with the one the plan gives here.
"""

from __future__ import annotations

from pathlib import PurePosixPath
from typing import Any

from vbishm.files.identity import settings_digest
from vbishm.files.store import flatten
from vbishm.study.plan import NOMINAL, Plan, canonical

MAP = "detectability.nc"


def detection_settings(plan: Plan, in_sample: bool = False) -> dict[str, Any]:
    """The ``detection`` section a cell's detect job runs with (``in_sample``: the paper's
    protocol, the scored healthy passages as the reference)."""
    section = plan.config["detection"]
    return canonical({**section, "reference": "in_sample"} if in_sample else section)


def _cell_settings(plan: Plan, cell: str, in_sample: bool = False) -> dict[str, Any]:
    return flatten({**plan.upstream(cell), "detection": detection_settings(plan, in_sample)})


def expected_settings(plan: Plan, relative: str) -> str:
    """The settings digest the aggregate at ``relative`` (under results/<study>: a cell's
    ``detection.nc`` or ``summary.csv``, the in-sample pair, or ``detectability.nc``, and a
    plug-in family's under ``plugins/<name>/``) must carry."""
    parts = PurePosixPath(relative).parts
    if parts[-1] == MAP:  # the cells' own settings are the first cell's and the cells' labels
        first = next(iter(plan.cells))
        return settings_digest(_cell_settings(plan, first), cells=list(plan.cells))
    if parts[0] == "cells":
        return settings_digest(_cell_settings(plan, parts[1]))
    return settings_digest(_cell_settings(plan, NOMINAL, in_sample=parts[0] == "in_sample"))
