"""How every vbishm netCDF file is stored: written safely, sealed with a digest, read checked.

Nothing lost, nothing silently wrong:

- every file is written under a temporary name in the same directory, flushed
  to disk (``fsync``) and renamed into place, so an interrupted job never leaves
  a file that looks complete; a temporary file that a killed job left behind is
  swept when its output is written again;
- every variable carries HDF5's Fletcher-32 checksum and a SHA-256 of its decoded values
  (``values_sha256``), and the attributes, the dimensions and the string variables a SHA-256
  (``content_sha256``), so a flipped byte in data, metadata or the chunk index that locates
  the data is detected when the file is read;
- each file says what it is (case, severity, role, passage index), which is
  compared with the path it sits at.

A file that fails a check raises :class:`CorruptFileError`, which names it.
The schemas live beside this module, one per stage (:mod:`.passage_file`,
:mod:`.feature_file`, :mod:`.deflection_file`, :mod:`.detection_file`), so
that an edit to one reruns only the jobs that write or read it.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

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
    "passage_time",
    "passage_temperature_measured",
    "passage_vehicle_class",
    "passage_gross_weight",
    "passage_axle_spacings",
    "passage_axle_loads",
    "passage_vehicles",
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


VALUES_ATTR = "values_sha256"
"""Each numeric variable's attribute: the SHA-256 of its values as a reader gets them (decoded,
unmasked) with their shape. Fletcher-32 covers a chunk's bytes but neither the chunk index that
says where a chunk is (one flipped bit there reads a variable as fill values, with no error
from HDF5) nor a scalar (stored without a chunk); this digest covers both, and the content
digest covers it."""


def values_sha256(values: np.ndarray) -> str:
    """The digest :data:`VALUES_ATTR` holds for a variable whose values are ``values``."""
    import hashlib

    values = np.ascontiguousarray(values)
    h = hashlib.sha256(f"{values.dtype.str}{values.shape}".encode())
    h.update(values.reshape(-1).view(np.uint8) if values.size else b"")  # no copy of the bytes
    return h.hexdigest()


def _stamp(var, data: Any = None) -> None:
    """Give a numeric variable its values digest: from ``data`` as the variable holds it (its
    dtype, its shape), or read back where ``data`` cannot say (none given, or masked, which
    netCDF stores as fill values)."""
    if var.dtype is str:
        return
    if data is None or isinstance(data, np.ma.MaskedArray):
        var.set_auto_mask(False)
        values = np.asarray(var[...])
    else:
        values = np.broadcast_to(np.asarray(data, dtype=var.dtype), var.shape)
    var.setncattr(VALUES_ATTR, values_sha256(values))


def content_digest(ds) -> str:
    """SHA-256 of what Fletcher-32 does not cover: attributes (each numeric variable's values
    digest among them), dimensions and string variables."""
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


def seal(path: Path) -> None:
    """Store the content digest of a closed file, computed from it as written (read back)
    (:func:`seal_open`)."""
    import netCDF4

    with netCDF4.Dataset(path, "a") as ds:
        seal_open(ds)


def seal_open(ds) -> None:
    """Store the content digest in a file open for writing, computed through the netCDF library
    from what it holds, after giving every numeric variable that has none its values digest
    (an xarray-written file's)."""
    for var in ds.variables.values():
        if VALUES_ATTR not in var.ncattrs():
            _stamp(var)
    ds.setncattr(CHECKSUM_ATTR, content_digest(ds))


class CheckedVariable:
    """A variable of a file open through :func:`checked`: its values, read whole on first use,
    are compared with their digest (:data:`VALUES_ATTR`) before any of them is returned; every
    other attribute is the netCDF variable's."""

    def __init__(self, var, path: str | os.PathLike):
        self._var, self._path, self._values = var, path, None

    def _read(self) -> np.ndarray:
        if self._values is None:
            values = self._var[...]
            if self._var.dtype is not str:
                stored = self._var.getncattr(VALUES_ATTR) if VALUES_ATTR in self._var.ncattrs() else None
                name = self._var.name
                if stored is None:
                    raise CorruptFileError(
                        self._path, f"{name} has no {VALUES_ATTR} (written by an older vbishm)"
                    )
                if values_sha256(np.asarray(values)) != stored:
                    raise CorruptFileError(
                        self._path,
                        f"{name}'s values differ from their checksum (a damaged value or chunk index)",
                    )
            self._values = values
        return self._values

    def __getitem__(self, key):
        values = self._read()
        return values[()] if np.ndim(values) == 0 else values[key]

    def __len__(self) -> int:
        return len(self._var)

    def __getattr__(self, name: str):
        return getattr(self._var, name)


class CheckedDataset:
    """A netCDF dataset open through :func:`checked`: its variables are
    :class:`CheckedVariable`; everything else is the dataset's."""

    def __init__(self, ds, path: str | os.PathLike):
        self._ds = ds
        self.variables = {name: CheckedVariable(v, path) for name, v in ds.variables.items()}

    def __getitem__(self, name: str) -> CheckedVariable:
        return self.variables[name]

    def __contains__(self, name: str) -> bool:
        return name in self.variables

    def __getattr__(self, name: str):
        return getattr(self._ds, name)


@contextmanager
def checked(path: str | os.PathLike):
    """Open a vbishm netCDF file for reading; any failure to read it, or a bad digest, is a
    :class:`CorruptFileError` naming the file. Fletcher-32 is verified as data are read, and
    each variable's values against their digest (:class:`CheckedDataset`)."""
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
        yield CheckedDataset(ds, path)
    except CorruptFileError:
        raise
    except Exception as exc:  # a damaged chunk, attribute or variable, however HDF5 reports it
        raise CorruptFileError(path, f"read failed ({type(exc).__name__}: {exc})") from None
    finally:
        ds.close()


@contextmanager
def writing(path: str | os.PathLike):
    """A new netCDF file at ``path``: written aside, sealed with its digest, then renamed in."""
    import netCDF4

    with atomic_path(path) as tmp:
        with netCDF4.Dataset(tmp, "w", format=FORMAT) as ds:
            yield ds
            seal_open(ds)


def require(path, ok: bool, what: str) -> None:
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


def set_attrs(obj, attrs: Mapping[str, Any]) -> None:
    for key, value in attrs.items():
        obj.setncattr(key, value)


def variable(ds, name, dtype, dims, data, units=None, long_name=None, **extra):
    var = ds.createVariable(name, dtype, dims, **(COMPRESSION if len(dims) else {}))
    if units is not None:
        var.units = units
    if long_name is not None:
        var.long_name = long_name
    set_attrs(var, extra)
    var[...] = data
    _stamp(var, data)
    return var


def write_dataset(ds, path: str | os.PathLike) -> None:
    """Write an xarray dataset (detection, detectability) with checksums, safely."""
    encoding = {
        name: {"zlib": True, "complevel": 4, "fletcher32": True}
        for name in [*ds.data_vars, *ds.coords]
        if ds[name].dtype.kind in "fiub" and ds[name].ndim
    }
    attrs = {k: (json.dumps(v) if isinstance(v, list | tuple | dict) else v) for k, v in ds.attrs.items()}
    # a variable carried over from a file read with xarray keeps that file's values digest as an
    # attribute: dropped, so that seal() gives every variable the digest of its values here
    ds = ds.copy()
    for name in [*ds.data_vars, *ds.coords]:
        ds[name].attrs.pop(VALUES_ATTR, None)
    with atomic_path(path) as tmp:
        ds.assign_attrs(attrs).to_netcdf(tmp, engine="netcdf4", encoding=encoding)
        seal(tmp)


def open_dataset(path: str | os.PathLike, settings: str | None = None):
    """A detection or detectability file, checked (digest and Fletcher-32), loaded into memory;
    with ``settings``, also that it was made with the settings of that digest (the study's)."""
    import xarray as xr

    from vbishm.files.identity import dataset_settings, settings_mismatch

    with checked(path) as ds:
        for var in ds.variables.values():
            var[:]  # reading verifies every chunk's Fletcher-32
    with xr.open_dataset(path) as ds:
        ds = ds.load()
    if settings is not None and (why := settings_mismatch(dataset_settings(ds), settings)):
        raise CorruptFileError(path, why)
    return ds


def read_all(*readers: Callable[[], Any]) -> list[Any]:
    """Each reader's result; every :class:`CorruptFileError` they raise is gathered into one that
    names every bad input, so that a job moves all of them aside at once."""
    out, found = [], {}
    for read in readers:
        try:
            out.append(read())
        except CorruptFileError as exc:
            found.update(exc.found)
    if found:
        raise CorruptFileError.of(found)
    return out
