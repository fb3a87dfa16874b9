"""Every file schema of a study (passage, features, detection), written safely and read checked.

Passage and feature files are written with netCDF4 directly (its import is a
fraction of xarray's, and these are written once per job); they are CF-style
and open as ``xarray.open_dataset`` datasets with the contract's dims, coords
and attributes.

Nothing lost, nothing silently wrong:

- every file is written under a temporary name in the same directory, flushed
  to disk (``fsync``) and renamed into place, so an interrupted job never leaves
  a file that looks complete; a temporary file that a killed job left behind is
  swept when its output is written again;
- every variable carries HDF5's Fletcher-32 checksum, and the attributes, the
  dimensions and the string variables a SHA-256 (``content_sha256``), so a
  flipped byte in data or metadata is detected when the file is read;
- values with a physical range (sensor positions, accelerations, coefficients
  of a stationary and invertible ARMA) are checked on reading.

A file that fails a check raises :class:`CorruptFileError`, which names it.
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
from .states import severity_label

FORMAT = "NETCDF4"
COMPRESSION = {"zlib": True, "complevel": 4, "shuffle": True, "fletcher32": True}
CHECKSUM_ATTR = "content_sha256"
OWN_ATTRS = ("title", "Conventions", CHECKSUM_ATTR, "rule", "source", "vbishm.stage_digest")
"""Global attributes that describe a file itself, not the settings upstream of it."""
IDENTITY_ATTRS = (
    "case",
    "severity",
    "role",
    "seed",
    "observations.seed",
    "bridge.span",
    "bridge.flexural_rigidity",
)
"""What a feature file keeps of its passage's attributes as attributes of its own (what detection
reads and the range checks use); the rest travels as one JSON attribute, ``upstream``: a file
with 60 attributes opens and checks several times slower, and detection reads thousands."""


def upstream_attrs(passage_attrs: Mapping[str, Any]) -> dict[str, Any]:
    """A feature file's attributes from its passage's: the identity ones, and ``upstream`` (JSON)."""
    settings = {
        k: _canonical(v)
        for k, v in passage_attrs.items()
        if k not in OWN_ATTRS and not k.startswith("wildcards.")
    }
    own = {k: passage_attrs[k] for k in IDENTITY_ATTRS if k in passage_attrs}
    return {**own, "upstream": json.dumps(settings, sort_keys=True, default=str)}


class CorruptFileError(OSError):
    """A stored file cannot be read, fails its checksum or a range check, or is not the file its
    path names; ``found`` maps every such input found to its reason (``path`` and ``reason``
    are the first)."""

    def __init__(self, path: str | os.PathLike, reason: str, more: Mapping[str, str] | None = None):
        self.path = str(path)
        self.reason = reason
        self.found = {self.path: reason, **{str(p): why for p, why in (more or {}).items()}}
        others = [p for p in self.found if p != self.path]
        tail = f" (and {len(others)} more: {', '.join(others)})" if others else ""
        super().__init__(f"{path}: {reason}{tail}")

    @classmethod
    def of(cls, found: Mapping[str, str]) -> CorruptFileError:
        """One error for every bad input found (path -> reason)."""
        (path, reason), *_ = found.items()
        return cls(path, reason, found)


def _fsync(path: Path, directory: bool = False) -> None:
    if directory and os.name == "nt":  # directories cannot be opened on Windows
        return
    fd = os.open(path, os.O_RDONLY | (getattr(os, "O_DIRECTORY", 0) if directory else 0))
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary sibling of ``path``; on success, flush it to disk and rename it to ``path``.

    Temporary siblings of the same output left by a killed job are removed
    first: Snakemake never runs two jobs for one output at once.
    """
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    for stale in final.parent.glob(f".{final.name}.*.tmp"):
        stale.unlink(missing_ok=True)
    tmp = final.with_name(f".{final.name}.{os.getpid()}.tmp")
    try:
        yield tmp
        _fsync(tmp)
        os.replace(tmp, final)
        _fsync(final.parent, directory=True)
    finally:
        if tmp.exists():
            tmp.unlink()


def quarantine(path: str | os.PathLike) -> Path:
    """Move a corrupt file aside (``<name>.corrupt``), so that a rerun regenerates it."""
    bad = Path(path)
    target = bad.with_name(bad.name + ".corrupt")
    try:
        os.replace(bad, target)
    except FileNotFoundError:
        # two jobs read the same bad input (a passage's two feature jobs): one moved it already
        if not target.exists():
            raise
    return target


def _canonical(value: Any) -> Any:
    if isinstance(value, str):
        return value
    # netCDF returns a length-1 array attribute as a scalar: compare both as lists
    return np.atleast_1d(np.asarray(value)).tolist()


def content_digest(ds) -> str:
    """SHA-256 of what Fletcher-32 does not cover: attributes, dimensions, string variables."""
    import hashlib

    parts: dict[str, Any] = {
        "attrs": {k: _canonical(ds.getncattr(k)) for k in sorted(ds.ncattrs()) if k != CHECKSUM_ATTR},
        "dims": {k: len(v) for k, v in sorted(ds.dimensions.items())},
    }
    for name, var in sorted(ds.variables.items()):
        entry = {
            "dims": list(var.dimensions),
            "dtype": str(var.dtype),
            "attrs": {k: _canonical(var.getncattr(k)) for k in sorted(var.ncattrs())},
        }
        if var.dtype is str:
            entry["data"] = [str(v) for v in np.atleast_1d(var[:])]
        parts[name] = entry
    return hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()


def _seal(path: Path) -> None:
    """Store the content digest, computed from the file as written (read back)."""
    import netCDF4

    with netCDF4.Dataset(path, "a") as ds:
        ds.setncattr(CHECKSUM_ATTR, content_digest(ds))


@contextmanager
def checked(path: str | os.PathLike):
    """Open a vbishm netCDF file for reading; any failure to read it, or a bad digest, is a
    :class:`CorruptFileError` naming the file. Fletcher-32 is verified as data are read."""
    import netCDF4

    if not Path(path).exists():
        raise FileNotFoundError(path)
    try:
        ds = netCDF4.Dataset(path)
    except Exception as exc:  # HDF5 reports a damaged file in many ways
        raise CorruptFileError(path, f"not a readable netCDF file ({type(exc).__name__}: {exc})") from None
    try:
        ds.set_auto_mask(False)
        stored = ds.getncattr(CHECKSUM_ATTR) if CHECKSUM_ATTR in ds.ncattrs() else None
        if stored is None:
            raise CorruptFileError(path, f"no {CHECKSUM_ATTR} attribute (not written by this vbishm)")
        if stored != content_digest(ds):
            raise CorruptFileError(path, "attributes or metadata differ from their checksum")
        yield ds
    except CorruptFileError:
        raise
    except Exception as exc:  # a damaged chunk, attribute or variable, however HDF5 reports it
        raise CorruptFileError(path, f"read failed ({type(exc).__name__}: {exc})") from None
    finally:
        ds.close()


@contextmanager
def _writing(path: str | os.PathLike):
    """A new netCDF file at ``path``: written aside, sealed with its digest, then renamed in."""
    import netCDF4

    with atomic_path(path) as tmp:
        with netCDF4.Dataset(tmp, "w", format=FORMAT) as ds:
            yield ds
        _seal(tmp)


def _require(path, ok: bool, what: str) -> None:
    if not ok:
        raise CorruptFileError(path, f"out of range: {what}")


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


PASSAGE_VARIABLES = (
    # name, dims, units, long_name, extra attributes
    ("time", ("time",), "s", "time since the front axle reached the bridge", {"axis": "T"}),
    ("sensor_x", ("sensor",), "m", "sensor position from the left support", {}),
    ("x_road", ("x_road",), "m", "position along the road, 0 at the bridge entrance", {}),
    ("acceleration", ("sensor", "time"), "m s-2",
     "vertical bridge acceleration at the sensor (upward positive)", {"coordinates": "sensor_x"}),
    ("displacement", ("sensor", "time"), "m",
     "vertical bridge displacement at the sensor from static equilibrium (upward positive)",
     {"coordinates": "sensor_x"}),
    ("roughness", ("x_road",), "m", "road profile elevation under the wheels", {}),
    ("natural_frequency", ("mode",), "Hz", "natural frequency of the bridge in this damage state", {}),
)  # fmt: skip
"""The passage file's float variables (the contract's passage schema), from :class:`Passage` fields."""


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
    with _writing(path) as ds:
        ds.createDimension("time", passage.time.size)
        ds.createDimension("sensor", passage.sensor_x.size)
        ds.createDimension("x_road", passage.x_road.size)
        ds.createDimension("mode", passage.natural_frequency.size)
        modes = np.arange(1, passage.natural_frequency.size + 1)
        _variable(ds, "mode", "i4", ("mode",), modes, None, "mode number")
        for name, dims, units, long_name, extra in PASSAGE_VARIABLES:
            _variable(ds, name, "f8", dims, getattr(passage, name), units, long_name, **extra)
        _set_attrs(ds, flatten(attrs))
        ds.passage_speed = passage.speed
        ds.passage_mass_factor = passage.mass_factor
        ds.Conventions = "CF-1.8"
        label = " ".join(f"{k} {attrs.get(k)}" for k in ("case", "severity", "role", "seed"))
        ds.title = f"vbishm passage: {label}"


MAX_ACCELERATION = 1e3
"""m s-2: no bridge deck under traffic comes near it; a larger stored value is corruption."""


LAYOUT_ROLES = ("baseline", "test", "unknown")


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


def read_passage(path: str | os.PathLike, variables=("acceleration",)) -> dict[str, Any]:
    """Arrays and global attributes of a passage file, checked.

    Returns ``{"sensor_x", "time", <each of variables>, "attrs"}``.

    Raises
    ------
    CorruptFileError
        Unreadable, a checksum that does not match, or a value out of its range.
    """
    with checked(path) as ds:
        attrs = {k: ds.getncattr(k) for k in ds.ncattrs()}
        out = {name: ds[name][:].copy() for name in ("sensor_x", "time", *variables)}
    mismatch = identity_mismatch(path, attrs)
    _require(path, not mismatch, mismatch)
    span = float(attrs.get("bridge.span", np.inf))
    x, t = out["sensor_x"], out["time"]
    _require(path, bool(np.all((x > 0) & (x < span))), f"sensor_x {x} outside the span (0, {span}) m")
    _require(path, t.size > 1 and bool(np.all(np.diff(t) > 0)), "time is not increasing")
    for name in variables:
        v = out[name]
        _require(path, bool(np.all(np.isfinite(v))), f"{name} has non-finite values")
    if "acceleration" in out:
        peak = float(np.abs(out["acceleration"]).max())
        _require(path, peak < MAX_ACCELERATION, f"|acceleration| {peak:.3g} m s-2 >= {MAX_ACCELERATION:g}")
    if "displacement" in out:
        peak = float(np.abs(out["displacement"]).max())
        _require(path, peak < span, f"|displacement| {peak:.3g} m exceeds the span")
    out["attrs"] = attrs
    return out


def read_acceleration(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
    """(sensor_x, acceleration (sensor, time), global attributes) of a passage file, checked."""
    out = read_passage(path)
    return out["sensor_x"], out["acceleration"], out["attrs"]


FIT_VARIABLES = (
    # name, units, long_name (one value per sensor, from ArimaFit fields)
    ("const", "m s-2", "process mean (statsmodels const)"),
    ("sigma2", "m2 s-4", "innovation variance"),
    ("loglik", "1", "exact Gaussian log-likelihood"),
    ("aic", "1", "Akaike information criterion"),
    ("bic", "1", "Bayesian information criterion"),
)


def _strings(ds, name: str, dim: str, values, long_name: str) -> None:
    var = ds.createVariable(name, str, (dim,))
    var.long_name = long_name
    for i, v in enumerate(values):
        var[i] = v


def _per_sensor(ds, fits: list[ArimaFit], adf_pvalues: np.ndarray) -> None:
    """The fit statistics of a feature file, one value per sensor."""
    coord = {"coordinates": "sensor_x"}
    for name, units, long_name in FIT_VARIABLES:
        values = np.array([getattr(f, name) for f in fits], dtype=float)
        _variable(ds, name, "f8", ("sensor",), values, units, long_name, **coord)
    adf = np.asarray(adf_pvalues, dtype=float)
    _variable(
        ds,
        "adf_pvalue",
        "f8",
        ("sensor",),
        adf,
        "1",
        "augmented Dickey-Fuller p-value of the record",
        **coord,
    )
    converged = np.array([f.converged for f in fits], dtype="i1")
    flags = {"flag_values": np.array([0, 1], dtype="i1"), "flag_meanings": "failed converged", **coord}
    _variable(
        ds, "converged", "i1", ("sensor",), converged, None, "optimiser converged (1) or not (0)", **flags
    )
    nobs = np.array([f.nobs for f in fits])
    _variable(ds, "nobs", "i4", ("sensor",), nobs, None, "observations fitted", **coord)
    _strings(ds, "fit_message", "sensor", [f.message for f in fits], "optimiser report")


def write_features(
    path: str | os.PathLike,
    sensor_x: np.ndarray,
    fits: list[ArimaFit],
    adf_pvalues: np.ndarray,
    spec: ArimaSpec,
    attrs: Mapping[str, Any],
) -> None:
    """Store the ARIMA fits of one passage (one per sensor) as the contract's feature file."""
    with _writing(path) as ds:
        ds.createDimension("sensor", len(fits))
        ds.createDimension("term", len(spec.terms))
        x = np.asarray(sensor_x)
        _variable(ds, "sensor_x", "f8", ("sensor",), x, "m", "sensor position from the left support")
        _strings(ds, "term", "term", spec.terms, "ARIMA coefficient name (statsmodels convention)")
        coefficients = np.array([f.coefficients for f in fits])
        _variable(
            ds, "coefficient", "f8", ("sensor", "term"), coefficients, "1", "ARIMA AR and MA coefficient",
            coordinates="sensor_x",
        )  # fmt: skip
        _per_sensor(ds, fits, adf_pvalues)
        _set_attrs(ds, flatten(attrs))
        ds.setncattr("features.arima.order", np.asarray(spec.order, dtype="i4"))
        ds.setncattr("features.arima.engine", spec.engine)
        ds.setncattr("features.arima.trend", spec.trend)
        ds.Conventions = "CF-1.8"
        ds.title = "vbishm ARIMA features of one passage"


def read_features(path: str | os.PathLike) -> dict[str, Any]:
    """Arrays and attributes of one feature file (netCDF4, no xarray), checked.

    The coefficients of a stationary AR polynomial of order p (and of an
    invertible MA one) are bounded by the binomial coefficients, so by 2^max(p, q):
    a larger stored value is corruption, not a fit.

    Raises
    ------
    CorruptFileError
    """
    with checked(path) as ds:
        out = {name: ds[name][:].copy() for name in ("sensor_x", "coefficient", "converged")}
        out["term"] = [str(t) for t in ds["term"][:]]
        out["attrs"] = {k: ds.getncattr(k) for k in ds.ncattrs()}
    coef, conv = out["coefficient"], out["converged"]
    order = max(
        len([t for t in out["term"] if t.startswith("ar.")]),
        len([t for t in out["term"] if t.startswith("ma.")]),
    )
    bound = 2.0**order * (1 + 1e-9)
    ok = ~np.isfinite(coef) | (np.abs(coef) <= bound)
    _require(path, bool(np.all(ok)), f"coefficient beyond the stationary/invertible bound {bound:g}")
    _require(path, bool(np.all(np.isin(conv, (0, 1)))), f"converged flags {conv} are not 0/1")
    span = float(out["attrs"].get("bridge.span", np.inf))
    x = out["sensor_x"]
    _require(path, bool(np.all((x > 0) & (x < span))), f"sensor_x {x} outside the span (0, {span}) m")
    return out


def write_deflection(
    path: str | os.PathLike, sensor_x: np.ndarray, positions: np.ndarray, deflection: np.ndarray, attrs
) -> None:
    """Store one passage's quasi-static deflection (sensor, position) as a deflection feature file."""
    with _writing(path) as ds:
        ds.createDimension("sensor", sensor_x.size)
        ds.createDimension("position", positions.size)
        _variable(ds, "sensor_x", "f8", ("sensor",), sensor_x, "m", "sensor position from the left support")
        _variable(
            ds,
            "position",
            "f8",
            ("position",),
            positions,
            "m",
            "front axle position from the bridge entrance",
        )
        _variable(
            ds, "deflection", "f8", ("sensor", "position"), deflection, "m",
            "low-passed vertical displacement at the sensor (upward positive) with the front axle at "
            "position; NaN where the record does not reach", coordinates="sensor_x",
        )  # fmt: skip
        _set_attrs(ds, flatten(attrs))
        ds.Conventions = "CF-1.8"
        ds.title = "vbishm quasi-static deflection of one passage"


def read_deflection(path: str | os.PathLike) -> dict[str, Any]:
    """Arrays and attributes of one deflection feature file, checked."""
    with checked(path) as ds:
        out = {name: ds[name][:].copy() for name in ("sensor_x", "position", "deflection")}
        out["attrs"] = {k: ds.getncattr(k) for k in ds.ncattrs()}
    span = float(out["attrs"].get("bridge.span", np.inf))
    w = out["deflection"]
    _require(path, bool(np.all(np.isnan(w) | (np.abs(w) < span))), "|deflection| exceeds the span")
    _require(path, bool(np.any(np.isfinite(w))), "no finite deflection")
    return out


DETECTION_VARIABLES = (
    # name, dims, units, long_name; the data come from DetectionResult fields of the same name
    (
        "mahalanobis_sq",
        ("state", "observation", "sensor"),
        "1",
        "squared Mahalanobis distance from the reference",
    ),
    ("damage_index", ("state", "sensor"), "1", "damage index: sum of squared distances over observations"),
    ("threshold", ("sensor",), "1", "decision threshold on D^2"),
    ("detection_rate", ("state", "sensor"), "1", "fraction of test passages above the threshold"),
    ("auc", ("state", "sensor"), "1", "ROC AUC of the state's D^2 against the healthy test set"),
    ("n_valid", ("state", "sensor"), None, "converged test fits used"),
    ("n_reference", ("sensor",), None, "converged reference fits used"),
)
LOCATION_VARIABLES = (
    ("estimated_location", "sensor with the largest damage index"),
    ("location_error", "distance from the estimated location to the nearest damage centre"),
    ("estimated_location_ratio", "sensor with the largest damage index relative to the healthy test set"),
    ("location_ratio_error", "distance from the ratio-based location to the nearest damage centre"),
)


def _with_units(units, long_name) -> dict[str, str]:
    return {"long_name": long_name, **({"units": units} if units else {})}


def _state_coords(states, mats) -> dict[str, tuple]:
    m = {"units": "m"}
    damaged = "girder length that loses stiffness (whole elements)"
    return {
        "case": ("state", [st.case for st in states]),
        "severity": ("state", [st.severity for st in states], _with_units("1", "fraction of EI lost")),
        "state_label": ("state", [st.label for st in states]),
        "damage_centres": ("state", [",".join(f"{c:g}" for c in st.centres) for st in states]),
        "damage_length": ("state", [float(st.length) for st in states], m),
        "damaged_length": ("state", [float(st.damaged_length) for st in states], _with_units("m", damaged)),
        "seed": ("observation", mats.test_passages, {"long_name": "test passage index"}),
        "baseline_seed": (
            "baseline_observation",
            mats.baseline_passages,
            _with_units(None, "baseline passage index"),
        ),
        "sensor_x": ("sensor", mats.sensor_x, _with_units("m", "sensor position")),
        "term": ("term", mats.terms),
    }


def detection_dataset(
    mats, res, location: Mapping[str, np.ndarray], rho: np.ndarray, attrs: Mapping[str, Any]
):
    """The contract's detection file as an xarray dataset.

    Parameters
    ----------
    mats : vbishm.detection.study.ParameterMatrices
    res : vbishm.detection.DetectionResult
    location : mapping
        The :data:`LOCATION_VARIABLES`, each (state,), m.
    rho : ndarray (state, sensor)
        Spearman's rho of the damage index against severity.
    attrs : mapping
        Global attributes: settings, provenance, notes.
    """
    import xarray as xr

    in_sample = attrs.get("reference") == "in_sample"
    variables = {
        name: (dims, getattr(res, name), _with_units(units, long_name))
        for name, dims, units, long_name in DETECTION_VARIABLES
    }
    variables["mahalanobis_sq"][2]["long_name"] += " (in-sample)" if in_sample else " (held-out baseline)"
    ref_name = (
        "in-sample D^2 of the reference passages"
        if in_sample
        else "leave-one-out D^2 of the baseline passages"
    )
    variables["reference_mahalanobis_sq"] = (("reference_observation", "sensor"), res.reference_sq,
                                             _with_units("1", ref_name))  # fmt: skip
    for name, long_name in LOCATION_VARIABLES:
        variables[name] = (("state",), location[name], _with_units("m", long_name))
    rho_name = "Spearman rho of damage index vs severity for the state's case"
    variables["severity_spearman"] = (("state", "sensor"), rho, _with_units("1", rho_name))
    variables["coefficient_test"] = (("state", "observation", "sensor", "term"), mats.test, {"units": "1"})
    variables["coefficient_baseline"] = (
        ("baseline_observation", "sensor", "term"),
        mats.baseline,
        {"units": "1"},
    )
    ds = xr.Dataset(variables, coords=_state_coords(mats.states, mats))
    ds.attrs.update({"title": "vbishm damage detection", "Conventions": "CF-1.8", **attrs})
    return ds


def write_dataset(ds, path: str | os.PathLike) -> None:
    """Write an xarray dataset (detection, detectability) with checksums, safely."""
    encoding = {
        name: {"zlib": True, "complevel": 4, "fletcher32": True}
        for name in [*ds.data_vars, *ds.coords]
        if ds[name].dtype.kind in "fiub" and ds[name].ndim
    }
    attrs = {k: (json.dumps(v) if isinstance(v, list | tuple | dict) else v) for k, v in ds.attrs.items()}
    with atomic_path(path) as tmp:
        ds.assign_attrs(attrs).to_netcdf(tmp, engine="netcdf4", encoding=encoding)
        _seal(tmp)


def open_dataset(path: str | os.PathLike):
    """A detection or detectability file, checked (digest and Fletcher-32), loaded into memory."""
    import xarray as xr

    with checked(path) as ds:
        for var in ds.variables.values():
            var[:]  # reading verifies every chunk's Fletcher-32
    with xr.open_dataset(path) as ds:
        return ds.load()
