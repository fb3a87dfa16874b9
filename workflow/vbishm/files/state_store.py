"""A state's feature store: every passage of one (cell, state, role) and family in one file.

Detection opens a file per state instead of one per passage. The fit stage writes it from the
per-passage feature files (each read and checked once, by the same reader detection used to
apply to them); detection reads it with one open, one content digest and one Fletcher-32
pass. An entry is a passage: its arrays stacked along a ``passage`` dimension, its attributes
as JSON (those every entry shares once, as a global attribute), and the feature file it came
from. The per-passage files stay the cache; a store that fails a check is moved aside and
gathered again from them.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from vbishm.files.deflection_file import check_deflection, deflection_from
from vbishm.files.feature_file import check_features, features_from
from vbishm.files.plugin_file import check_plugin, plugin_from
from vbishm.files.store import OWN_ATTRS, CorruptFileError, checked, set_attrs, variable, writing
from vbishm.states import severity_label

TITLE = "vbishm feature store: every passage of one state and role"
CODE_PREFIX = "vbishm."
"""The code identity's attributes (:func:`vbishm.provenance.code_identity`)."""


class Family(NamedTuple):
    """What a feature family's store holds: its arrays shared by every passage (coordinates)
    and those of each passage (stacked along ``passage``), with their dimensions."""

    shared: tuple[tuple[str, str], ...]
    """(variable, dimension): one per store, equal in every entry."""
    stacked: tuple[tuple[str, str, tuple[str, ...]], ...]
    """(variable, dtype, dimensions after ``passage``)."""
    check: Any
    """The family's range checks, ``check(path, arrays, attrs)`` (as its per-passage reader's)."""
    read: Any
    """What detection reads of an open per-passage file of the family."""


FAMILIES = {
    "features": Family(
        (("sensor_x", "sensor"), ("term", "term")),
        (("coefficient", "f8", ("sensor", "term")), ("converged", "i1", ("sensor",))),
        check_features,
        features_from,
    ),
    "deflection": Family(
        (("sensor_x", "sensor"), ("position", "position")),
        (("deflection", "f8", ("sensor", "position")),),
        check_deflection,
        deflection_from,
    ),
}
"""The two built-in families by the folder their files lie in (``features/``, ``deflection/``)."""
PLUGIN = Family(
    (("sensor_x", "sensor"), ("feature", "feature")),
    (("value", "f8", ("sensor", "feature")), ("valid", "i1", ("sensor",))),
    check_plugin,
    plugin_from,
)
"""Every plug-in family's store (folders ``plugin_<name>/``, :mod:`vbishm.files.plugin_file`)."""
TEXT_COORDINATES = ("term", "feature")
"""Shared variables that hold names, not numbers."""


def schema(family: str) -> Family:
    """The store schema of a family by its folder name (a plug-in's: ``plugin_<name>``)."""
    return PLUGIN if family.startswith("plugin_") else FAMILIES[family]


def _json(value: Any) -> Any:
    # netCDF attributes are str, numpy scalars or numpy arrays; JSON keeps their numbers exactly
    return value if isinstance(value, str) else np.asarray(value).tolist()


def _attr(value: Any) -> Any:
    return np.asarray(value) if isinstance(value, list) else value


def _settings(attrs: Mapping[str, Any]) -> dict[str, Any]:
    """A passage file's attributes without what describes the file itself (its digest, the job
    and code that wrote it, the folder they ran in), here and in its ``upstream``: the store's
    own attributes say what made it, and a study gathered in another folder stores the same."""

    def kept(key: str) -> bool:
        return key not in OWN_ATTRS and not key.startswith(CODE_PREFIX)

    out = {k: _json(v) for k, v in attrs.items() if kept(k)}
    if "upstream" in out:
        upstream = json.loads(out["upstream"])
        out["upstream"] = json.dumps({k: v for k, v in upstream.items() if kept(k)}, sort_keys=True)
    return out


def _split_attrs(entries: Sequence[Mapping[str, Any]]) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """The attributes every entry shares, and each entry's own (as JSON values)."""
    encoded = [_settings(e["attrs"]) for e in entries]
    first = encoded[0]
    common = {k: v for k, v in first.items() if all(k in a and a[k] == v for a in encoded[1:])}
    return common, [{k: v for k, v in a.items() if k not in common} for a in encoded]


def write_store(
    path: str | os.PathLike,
    family: str,
    entries: Sequence[Mapping[str, Any]],
    identity: Mapping[str, str],
    provenance: Mapping[str, Any] | None = None,
) -> None:
    """Store ``entries`` (a per-passage reader's results, with ``path``) as one state's store.

    ``identity``: the store's ``cell``, ``case``, ``severity`` label and ``role``, as its path
    names them; ``provenance``: what made it (the job's metadata). Entries are stored in
    passage order.

    Raises
    ------
    ValueError
        No entries, or entries whose shared arrays (sensors, terms, positions) differ.
    """
    fam = schema(family)
    if not entries:
        raise ValueError(f"{path}: a store needs at least one passage")
    entries = sorted(entries, key=lambda e: int(e["attrs"]["seed"]))
    common, own = _split_attrs(entries)
    with writing(path) as ds:
        ds.createDimension("passage", len(entries))
        for name, dim in fam.shared:
            values = entries[0][name]
            for e in entries[1:]:
                if list(np.asarray(e[name]).ravel()) != list(np.asarray(values).ravel()):
                    raise ValueError(f"{e['path']}: {name} differs from {entries[0]['path']}'s")
            ds.createDimension(dim, len(values))
            if name in TEXT_COORDINATES:
                _strings(ds, name, dim, values)
            else:
                variable(ds, name, "f8", (dim,), np.asarray(values, float), "m")
        for name, dtype, dims in fam.stacked:
            stacked = np.stack([np.asarray(e[name]) for e in entries]).astype(dtype)
            variable(ds, name, dtype, ("passage", *dims), stacked, coordinates="sensor_x")
        variable(ds, "seed", "i4", ("passage",), [int(e["attrs"]["seed"]) for e in entries], None,
                 "passage index")  # fmt: skip
        _strings(ds, "source", "passage", [str(e["path"]) for e in entries])
        _strings(ds, "passage_attrs", "passage", [json.dumps(a, sort_keys=True) for a in own])
        set_attrs(ds, {**(provenance or {}), **{f"store.{k}": str(v) for k, v in identity.items()}})
        ds.setncattr("family", family)
        ds.setncattr("common_attrs", json.dumps(common, sort_keys=True))
        ds.Conventions = "CF-1.8"
        ds.title = TITLE


def _strings(ds, name: str, dim: str, values: Sequence[str]) -> None:
    var = ds.createVariable(name, str, (dim,))
    for i, v in enumerate(values):
        var[i] = str(v)


def is_store(ds) -> bool:
    """Whether an open netCDF file is a state's store."""
    return "title" in ds.ncattrs() and ds.getncattr("title") == TITLE


def store_identity_mismatch(path: str | os.PathLike, attrs: Mapping[str, Any]) -> str:
    """How a store's own identity differs from what its path names in the layout's
    ``<case>/<severity>/<role>.nc``, or ""."""
    p = Path(path)
    named = (p.parts[-3], p.parts[-2], p.stem) if len(p.parts) >= 3 else ()
    own = tuple(str(attrs.get(f"store.{k}", "")) for k in ("case", "severity", "role"))
    if not named or named == own:
        return ""
    return f"not the store its path names: it says {'/'.join(own)}, its path {'/'.join(named)}"


def entries_from(ds, path: str | os.PathLike) -> list[dict[str, Any]]:
    """Every passage of an open, checked store, as its per-passage reader would give it: arrays,
    ``attrs``, and ``path`` (the store) and ``source`` (the passage's feature file)."""
    attrs = {k: ds.getncattr(k) for k in ds.ncattrs()}
    family = schema(str(attrs["family"]))
    if why := store_identity_mismatch(path, attrs):
        raise CorruptFileError(path, why)
    shared = {name: ds[name][:].copy() for name, _ in family.shared}
    for name in TEXT_COORDINATES:
        if name in shared:
            shared[name] = [str(t) for t in shared[name]]
    stacked = {name: ds[name][:].copy() for name, _, _ in family.stacked}
    common = json.loads(str(attrs["common_attrs"]))
    family.check(path, {**shared, **stacked}, common)
    out = []
    for i, (source, own) in enumerate(zip(ds["source"][:], ds["passage_attrs"][:], strict=True)):
        entry_attrs = {k: _attr(v) for k, v in {**common, **json.loads(str(own))}.items()}
        said = (
            str(entry_attrs.get("case")),
            severity_label(entry_attrs.get("severity", np.nan)),
            str(entry_attrs.get("role")),
        )
        if said != tuple(str(attrs[f"store.{k}"]) for k in ("case", "severity", "role")):
            raise CorruptFileError(path, f"entry {source} says {'/'.join(said)}, not the store's state")
        out.append({**shared, **{k: v[i] for k, v in stacked.items()}, "attrs": entry_attrs,
                    "path": str(path), "source": str(source)})  # fmt: skip
    return out


def read_store(path: str | os.PathLike) -> list[dict[str, Any]]:
    """Every passage of a state's store, checked (digest, Fletcher-32, identity, ranges).

    Raises
    ------
    CorruptFileError
    """
    with checked(path) as ds:
        if not is_store(ds):
            raise CorruptFileError(path, "not a feature store")
        return entries_from(ds, path)


def read_entries(path: str | os.PathLike, family: str) -> list[dict[str, Any]]:
    """The passages of a per-passage file of ``family`` (one) or of a state's store (every one),
    each with ``path``, checked as :func:`read_store` and the family's per-passage reader do.

    Raises
    ------
    CorruptFileError
    """
    fam = schema(family)
    with checked(path) as ds:
        if is_store(ds):
            return entries_from(ds, path)
        out = fam.read(ds)
    fam.check(path, out, out["attrs"])
    return [{**out, "path": str(path)}]
