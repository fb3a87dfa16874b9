"""netCDF files of a study: passages, features, detection.

Passage and feature files are written with netCDF4 directly (its import is a
fraction of xarray's, and these are written once per job); they are CF-style
and open as ``xarray.open_dataset`` datasets with the contract's dims, coords
and attributes. Every file is written under a temporary name in the same
directory and renamed into place, so an interrupted job never leaves a file
that looks complete.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from .features import ArimaFit, ArimaSpec
from .passage import Passage

FORMAT = "NETCDF4"
COMPRESSION = {"zlib": True, "complevel": 4, "shuffle": True}


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary sibling of ``path``; rename it to ``path`` on success only."""
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = final.with_name(f".{final.name}.{os.getpid()}.tmp")
    try:
        yield tmp
        os.replace(tmp, final)
    finally:
        if tmp.exists():
            tmp.unlink()


def flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested mapping -> {"a.b.c": value} with netCDF-storable values."""
    out: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten(value, f"{name}."))
        elif value is None:
            continue
        elif isinstance(value, bool | np.bool_):
            out[name] = int(value)
        elif isinstance(value, list | tuple):
            if all(isinstance(v, int | float | np.number) and not isinstance(v, bool) for v in value):
                out[name] = np.asarray(value, dtype=float)
            else:
                out[name] = json.dumps(value)
        else:
            out[name] = value
    return out


def _set_attrs(obj, attrs: Mapping[str, Any]) -> None:
    for key, value in attrs.items():
        obj.setncattr(key, value)


def _variable(ds, name, dtype, dims, data, units=None, long_name=None, **extra):
    var = ds.createVariable(name, dtype, dims, **(COMPRESSION if len(dims) else {}))
    if units is not None:
        var.units = units
    if long_name is not None:
        var.long_name = long_name
    _set_attrs(var, extra)
    var[...] = data
    return var


def write_passage(path: str | os.PathLike, passage: Passage, attrs: Mapping[str, Any]) -> None:
    """Store one passage as the contract's passage file.

    Parameters
    ----------
    path : path-like
    passage : Passage
    attrs : mapping
        Global attributes: ``case``, ``severity``, ``role``, ``seed`` and every
        parameter used (nested mappings are flattened to dotted names).
    """
    import netCDF4

    with atomic_path(path) as tmp, netCDF4.Dataset(tmp, "w", format=FORMAT) as ds:
        ds.createDimension("time", passage.time.size)
        ds.createDimension("sensor", passage.sensor_x.size)
        ds.createDimension("x_road", passage.x_road.size)
        ds.createDimension("mode", passage.natural_frequency.size)
        _variable(
            ds,
            "time",
            "f8",
            ("time",),
            passage.time,
            "s",
            "time since the front axle reached the bridge",
            axis="T",
        )
        _variable(
            ds,
            "sensor_x",
            "f8",
            ("sensor",),
            passage.sensor_x,
            "m",
            "sensor position from the left support",
        )
        _variable(
            ds,
            "x_road",
            "f8",
            ("x_road",),
            passage.x_road,
            "m",
            "position along the road, 0 at the bridge entrance",
        )
        _variable(
            ds,
            "mode",
            "i4",
            ("mode",),
            np.arange(1, passage.natural_frequency.size + 1),
            None,
            "mode number",
        )
        _variable(
            ds,
            "acceleration",
            "f8",
            ("sensor", "time"),
            passage.acceleration,
            "m s-2",
            "vertical bridge acceleration at the sensor (upward positive)",
            coordinates="sensor_x",
        )
        _variable(
            ds,
            "displacement",
            "f8",
            ("sensor", "time"),
            passage.displacement,
            "m",
            "vertical bridge displacement at the sensor from static equilibrium (upward positive)",
            coordinates="sensor_x",
        )
        _variable(
            ds,
            "roughness",
            "f8",
            ("x_road",),
            passage.roughness,
            "m",
            "road profile elevation under the wheels",
        )
        _variable(
            ds,
            "natural_frequency",
            "f8",
            ("mode",),
            passage.natural_frequency,
            "Hz",
            "natural frequency of the bridge in this damage state",
        )
        _set_attrs(ds, flatten(attrs))
        ds.passage_speed = passage.speed
        ds.passage_mass_factor = passage.mass_factor
        ds.Conventions = "CF-1.8"
        label = " ".join(f"{k} {attrs.get(k)}" for k in ("case", "severity", "role", "seed"))
        ds.title = f"vbishm passage: {label}"


def read_acceleration(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
    """(sensor_x, acceleration (sensor, time), global attributes) of a passage file."""
    import netCDF4

    with netCDF4.Dataset(path) as ds:
        ds.set_auto_mask(False)
        attrs = {k: ds.getncattr(k) for k in ds.ncattrs()}
        return ds["sensor_x"][:].copy(), ds["acceleration"][:].copy(), attrs


def write_features(
    path: str | os.PathLike,
    sensor_x: np.ndarray,
    fits: list[ArimaFit],
    adf_pvalues: np.ndarray,
    spec: ArimaSpec,
    attrs: Mapping[str, Any],
) -> None:
    """Store the ARIMA fits of one passage (one per sensor) as the contract's feature file."""
    import netCDF4

    terms = spec.terms
    with atomic_path(path) as tmp, netCDF4.Dataset(tmp, "w", format=FORMAT) as ds:
        ds.createDimension("sensor", len(fits))
        ds.createDimension("term", len(terms))
        _variable(
            ds,
            "sensor_x",
            "f8",
            ("sensor",),
            np.asarray(sensor_x),
            "m",
            "sensor position from the left support",
        )
        tv = ds.createVariable("term", str, ("term",))
        tv.long_name = "ARIMA coefficient name (statsmodels convention)"
        for i, t in enumerate(terms):
            tv[i] = t
        coord = {"coordinates": "sensor_x"}
        _variable(
            ds,
            "coefficient",
            "f8",
            ("sensor", "term"),
            np.array([f.coefficients for f in fits]),
            "1",
            "ARIMA AR and MA coefficient",
            **coord,
        )
        per_sensor = [
            ("const", "m s-2", "process mean (statsmodels const)", [f.const for f in fits]),
            ("sigma2", "m2 s-4", "innovation variance", [f.sigma2 for f in fits]),
            ("loglik", "1", "exact Gaussian log-likelihood", [f.loglik for f in fits]),
            ("aic", "1", "Akaike information criterion", [f.aic for f in fits]),
            ("bic", "1", "Bayesian information criterion", [f.bic for f in fits]),
            ("adf_pvalue", "1", "augmented Dickey-Fuller p-value of the record", adf_pvalues),
        ]
        for name, units, long_name, data in per_sensor:
            _variable(
                ds,
                name,
                "f8",
                ("sensor",),
                np.asarray(data, dtype=float),
                units,
                long_name,
                **coord,
            )
        _variable(
            ds,
            "converged",
            "i1",
            ("sensor",),
            np.array([f.converged for f in fits], dtype="i1"),
            None,
            "optimiser converged (1) or not (0)",
            flag_values=np.array([0, 1], dtype="i1"),
            flag_meanings="failed converged",
            **coord,
        )
        _variable(
            ds,
            "nobs",
            "i4",
            ("sensor",),
            np.array([f.nobs for f in fits]),
            None,
            "observations fitted",
            **coord,
        )
        mv = ds.createVariable("fit_message", str, ("sensor",))
        mv.long_name = "optimiser report"
        for i, f in enumerate(fits):
            mv[i] = f.message
        _set_attrs(ds, flatten(attrs))
        ds.setncattr("features.arima.order", np.asarray(spec.order, dtype="i4"))
        ds.setncattr("features.arima.engine", spec.engine)
        ds.setncattr("features.arima.trend", spec.trend)
        ds.Conventions = "CF-1.8"
        ds.title = "vbishm ARIMA features of one passage"


def read_features(path: str | os.PathLike) -> dict[str, Any]:
    """Arrays and attributes of one feature file (netCDF4, no xarray)."""
    import netCDF4

    with netCDF4.Dataset(path) as ds:
        ds.set_auto_mask(False)
        out = {name: ds[name][:] for name in ("sensor_x", "coefficient", "converged")}
        out["term"] = list(ds["term"][:])
        out["attrs"] = {k: ds.getncattr(k) for k in ds.ncattrs()}
    return out
