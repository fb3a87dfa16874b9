"""The deflection feature file: one passage's quasi-static deflection (sensor, position), checked."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from vbishm.files.store import checked, flatten, require, set_attrs, variable, writing


def write_deflection(
    path: str | os.PathLike, sensor_x: np.ndarray, positions: np.ndarray, deflection: np.ndarray, attrs
) -> None:
    """Store one passage's quasi-static deflection (sensor, position) as a deflection feature file."""
    with writing(path) as ds:
        ds.createDimension("sensor", sensor_x.size)
        ds.createDimension("position", positions.size)
        variable(ds, "sensor_x", "f8", ("sensor",), sensor_x, "m", "sensor position from the left support")
        variable(
            ds,
            "position",
            "f8",
            ("position",),
            positions,
            "m",
            "front axle position from the bridge entrance",
        )
        variable(
            ds, "deflection", "f8", ("sensor", "position"), deflection, "m",
            "low-passed vertical displacement at the sensor (upward positive) with the front axle at "
            "position; NaN where the record does not reach", coordinates="sensor_x",
        )  # fmt: skip
        set_attrs(ds, flatten(attrs))
        ds.Conventions = "CF-1.8"
        ds.title = "vbishm quasi-static deflection of one passage"


def read_deflection(path: str | os.PathLike) -> dict[str, Any]:
    """Arrays and attributes of one deflection feature file, checked."""
    with checked(path) as ds:
        out = deflection_from(ds)
    check_deflection(path, out, out["attrs"])
    return out


def deflection_from(ds) -> dict[str, Any]:
    """What detection reads of an open deflection file: sensors, positions, deflection, attributes."""
    out = {name: ds[name][:].copy() for name in ("sensor_x", "position", "deflection")}
    out["attrs"] = {k: ds.getncattr(k) for k in ds.ncattrs()}
    return out


def check_deflection(path: str | os.PathLike, arrays: Mapping[str, Any], attrs: Mapping[str, Any]) -> None:
    """The range checks of deflections (one passage's, or a store's stacked along a first axis).

    Raises
    ------
    CorruptFileError
    """
    span = float(attrs.get("bridge.span", np.inf))
    w = arrays["deflection"]
    require(path, bool(np.all(np.isnan(w) | (np.abs(w) < span))), "|deflection| exceeds the span")
    finite = np.isfinite(w).reshape(w.shape[0], -1).any(axis=1) if w.ndim == 3 else np.isfinite(w).any()
    require(path, bool(np.all(finite)), "no finite deflection")
