"""What a stored file says it is, against what its reader expects of it.

Checksums tell a damaged file from a sound one, not a sound file from the wrong one: a
passage copied over another, or another study's ``detection.nc``, passes them. Every file
records what it is, and its readers compare that with what they expect:

- a per-passage file (passage, features, deflection) its case, severity, role and passage
  index, against the path it sits at (the contract's ``<case>/<severity>/<role>/<seed>.nc``);
- an aggregate (``detection.nc``, ``summary.csv``, ``detectability.nc``) the settings it was
  made with, as a digest, against the digest the study's plan gives for it
  (:func:`vbishm.study.identity.expected_settings`).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vbishm.states import severity_label

LAYOUT_ROLES = ("baseline", "test", "unknown")

SETTINGS_GROUPS = ("physics", "features", "observations", "detection", "source", "measured")
"""The flattened attributes (``<group>.<key>``, or the group alone) that say what an aggregate
was made from: the upstream settings of its cell and its detection settings."""

SETTINGS_KEY = "settings_sha256"
"""The key of a summary table's sidecar (summary.json) that holds its detection file's settings digest."""


def identity_mismatch(path: str | os.PathLike, attrs: Mapping[str, Any]) -> str:
    """How a passage's or feature file's own identity (case, severity, role, passage index)
    differs from what its path names in the contract's ``<case>/<severity>/<role>/<seed>.nc``,
    or "" (also for a path outside that layout, or a file that does not say)."""
    p = Path(path)
    if len(p.parts) < 4 or p.parts[-2] not in LAYOUT_ROLES or not p.stem.isdigit():
        return ""
    if not all(k in attrs for k in ("case", "severity", "role", "seed")):
        return ""
    named = (p.parts[-4], p.parts[-3], p.parts[-2], int(p.stem))
    own = (str(attrs["case"]), severity_label(attrs["severity"]), str(attrs["role"]), int(attrs["seed"]))
    if named == own:
        return ""
    said, path_says = "/".join(map(str, own)), "/".join(map(str, named))
    return f"not the file its path names: its attributes say {said}, its path {path_says}"


def _plain(value: Any) -> Any:
    # a number and a numeric list alike become a list of floats: netCDF gives back a
    # one-element list as a scalar, and an int as a numpy int
    if isinstance(value, str):
        return value
    try:
        return [float(x) for x in np.asarray(value, dtype=float).ravel()]
    except (TypeError, ValueError):
        return str(value)


def _is_setting(key: str) -> bool:
    return key.split(".")[0] in SETTINGS_GROUPS


def settings_digest(attrs: Mapping[str, Any], cells: Sequence[str] = ()) -> str:
    """A 16-hex digest of the settings among flattened attributes ``attrs`` (the
    :data:`SETTINGS_GROUPS`' keys; others, such as provenance, left out), and of a map's
    ``cells``: the same for the job's parameters and for the file it wrote."""
    plain = {k: _plain(v) for k, v in sorted(attrs.items()) if _is_setting(k)}
    text = json.dumps([plain, [str(c) for c in cells]], sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def dataset_settings(ds) -> str:
    """The settings digest of a detection or detectability dataset, from its own attributes."""
    cells = [str(c) for c in ds["cell"].values] if "cell" in ds.coords else []
    return settings_digest(ds.attrs, cells)


def settings_mismatch(found: str | None, expected: str) -> str:
    """Why an aggregate made with settings ``found`` is not the study's (``expected``), or ""."""
    if found == expected:
        return ""
    if not found:
        return (
            f"not this study's file as far as it says: it has no settings digest (this study's "
            f"is {expected}); made by an older vbishm or copied in from elsewhere"
        )
    return (
        f"not this study's file: made with settings {found}, this study's are {expected} "
        "(another study's file, or one copied in from elsewhere)"
    )
