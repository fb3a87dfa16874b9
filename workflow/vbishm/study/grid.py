"""A grid study's cells: every combination of the ``grid`` values, each a set of overrides.

A cell is the study's config with dotted keys replaced (``simulation.noise_ratio: 0.05``),
labelled by its overrides (``noise_ratio=0.05``) in its paths.
"""

from __future__ import annotations

import copy
import itertools
from collections.abc import Mapping
from typing import Any

from vbishm.errors import ParameterError
from vbishm.simulation.from_config import OPERATION_KEYS, PHYSICS_SECTIONS, model_keys

GRID_SECTIONS = ("bridge", "vehicle", "roughness", "simulation", "environment")


def apply_overrides(cfg: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of ``cfg`` with dotted keys replaced (``{"simulation.noise_ratio": 0.05}``)."""
    out = copy.deepcopy(dict(cfg))
    for dotted, value in overrides.items():
        *parents, leaf = dotted.split(".")
        node = out
        for key in parents:
            if not isinstance(node.get(key), dict):
                raise ParameterError(f"grid.{dotted}", value, "a dotted key of an existing config section")
            node = node[key]
        node[leaf] = value
    return out


def _check_grid_key(cfg: Mapping[str, Any], key: str) -> None:
    section, _, leaf = key.partition(".")
    if section not in GRID_SECTIONS or not leaf:
        raise ParameterError(f"grid.{key}", key, f"a dotted key in one of {GRID_SECTIONS}")
    if section == "environment":
        # two levels deep (environment.temperature.seasonal_amplitude), in a study with weather
        if not isinstance(cfg.get("environment"), Mapping):
            raise ParameterError(
                f"grid.{key}", key, "a key of an environment: section, which this study has not"
            )
        known = {f"{g}.{k}" for g, sub in cfg["environment"].items() if isinstance(sub, Mapping) for k in sub}
        if leaf not in known:
            raise ParameterError(f"grid.{key}", leaf, f"a key of environment: one of {sorted(known)}")
        return
    known = set(cfg[section])
    if section == "vehicle":
        known |= set(OPERATION_KEYS) | set(model_keys(cfg["vehicle"].get("model", "half_car")))
    if leaf not in known:
        raise ParameterError(f"grid.{key}", leaf, f"a key of {section}: one of {sorted(known)}")


def grid_cells(cfg: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """Cell label -> overrides for every combination of the ``grid`` values.

    Without a grid the study is one cell, ``nominal``. Labels read like
    ``noise_ratio=0.05,speed_variation=0.1`` (the last part of each key).
    """
    grid = cfg.get("grid") or {}
    if not grid:
        return {"nominal": {}}
    keys = list(grid)
    for key in keys:
        _check_grid_key(cfg, key)
    cells: dict[str, dict[str, Any]] = {}
    for combo in itertools.product(*(grid[k] for k in keys)):
        label = ",".join(f"{k.split('.')[-1]}={v:g}" for k, v in zip(keys, combo, strict=True))
        if label in cells:
            raise ParameterError("grid", list(combo), f"values that differ in their path label ({label})")
        cells[label] = dict(zip(keys, combo, strict=True))
    return cells


def cell_physics(cfg: Mapping[str, Any], overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The physics sections of one cell: everything a passage depends on but its state and index."""
    cell = apply_overrides(cfg, overrides or {})
    return {k: cell[k] for k in PHYSICS_SECTIONS if k in cell}
