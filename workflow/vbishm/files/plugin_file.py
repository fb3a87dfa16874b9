"""A plug-in family's feature file: one passage's named features per sensor, checked.

The same layout for every plug-in (:mod:`vbishm.plugins`): ``value`` (sensor, feature),
``valid`` (sensor) where every feature of the sensor is finite, and as attributes each
feature's name and unit (``feature_names``, ``feature_units``), the passage's notes (numbers
not detected on) and the plug-in's identity.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from vbishm.files.store import checked, flatten, require, set_attrs, variable, writing

TITLE = "vbishm plug-in features of one passage"
NAMES_ATTR, UNITS_ATTR = "feature_names", "feature_units"
"""The attributes that hold the features' names and units, in ``value``'s order (JSON lists)."""


def write_plugin_features(
    path: str | os.PathLike,
    sensor_x: np.ndarray,
    names: Sequence[str],
    units: Sequence[str],
    values: np.ndarray,
    notes: Mapping[str, float],
    attrs: Mapping[str, Any],
) -> None:
    """Store one passage's plug-in features (``values``: sensor x feature, NaN where the record
    could not give one)."""
    values = np.asarray(values, dtype=float)
    with writing(path) as ds:
        ds.createDimension("sensor", values.shape[0])
        ds.createDimension("feature", values.shape[1])
        x = np.asarray(sensor_x, dtype=float)[: values.shape[0]]
        variable(ds, "sensor_x", "f8", ("sensor",), x, "m", "sensor position from the left support")
        # the names and units as attributes: a netCDF string variable costs a passage's file
        # more than its numbers do (benchmarks/plugins.py)
        ds.setncattr(NAMES_ATTR, json.dumps([str(t) for t in names]))
        ds.setncattr(UNITS_ATTR, json.dumps([str(t) for t in units]))
        what = "plug-in feature (its unit: feature_units)"
        variable(ds, "value", "f8", ("sensor", "feature"), values, "1", what, coordinates="sensor_x")
        valid = np.all(np.isfinite(values), axis=1).astype("i1")
        variable(
            ds, "valid", "i1", ("sensor",), valid, None, "every feature of the sensor finite (1) or not (0)"
        )
        set_attrs(ds, flatten(attrs))
        ds.setncattr("plugin.notes", json.dumps(dict(notes), sort_keys=True))
        ds.Conventions = "CF-1.8"
        ds.title = TITLE


def plugin_from(ds) -> dict[str, Any]:
    """What detection reads of an open plug-in feature file."""
    out = {name: ds[name][:].copy() for name in ("sensor_x", "value", "valid")}
    out["attrs"] = {k: ds.getncattr(k) for k in ds.ncattrs()}
    out["feature"] = json.loads(out["attrs"][NAMES_ATTR])
    return out


def check_plugin(path: str | os.PathLike, arrays: Mapping[str, Any], attrs: Mapping[str, Any]) -> None:
    """The range checks of plug-in features (one passage's, or a store's stacked): no infinite
    value, valid flags 0/1 and true to the values, sensors inside the span.

    Raises
    ------
    CorruptFileError
    """
    value, valid = np.asarray(arrays["value"], dtype=float), np.asarray(arrays["valid"])
    if np.isinf(value).any():
        require(path, False, "an infinite feature value")
    if not np.array_equal(valid.astype(bool), np.all(np.isfinite(value), axis=-1)):
        require(path, False, "valid flags that do not match the values")
    span = float(attrs.get("bridge.span", np.inf))
    x = arrays["sensor_x"]
    if not np.all((x > 0) & (x < span)):
        require(path, False, f"sensor_x {x} outside the span (0, {span}) m")


def read_plugin_features(path: str | os.PathLike) -> dict[str, Any]:
    """Arrays and attributes of one plug-in feature file, checked (:func:`check_plugin`).

    Raises
    ------
    CorruptFileError
    """
    with checked(path) as ds:
        out = plugin_from(ds)
    check_plugin(path, out, out["attrs"])
    return out
