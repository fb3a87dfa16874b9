"""A family called on one passage, its answer checked against the contract, and its identity.

:func:`compute` is what the plug-in stage's job does for each passage: the records the family
declared, the call, and every check of what came back, so that a broken plug-in is named with
the passage and what is wrong, and nothing but its own stage fails.
"""

from __future__ import annotations

import hashlib
import inspect
from collections.abc import Callable, Mapping
from importlib import metadata
from types import MappingProxyType
from typing import Any

import numpy as np

from vbishm.plugins.contract import CHANNELS, FamilyInfo, Features, PluginError, Records


def info_of(family: Callable[..., Features], name: str = "") -> FamilyInfo:
    """A family's declaration (:func:`~vbishm.plugins.contract.feature_family`)."""
    info = getattr(family, "vbishm_family", None)
    if not isinstance(info, FamilyInfo):
        raise PluginError(
            f"{name or family!r} is not a declared feature family: decorate it with "
            "vbishm.plugins.contract.feature_family(name, version, channels)"
        )
    bad = set(info.channels) - set(CHANNELS)
    if bad or not info.channels:
        raise PluginError(f"family {info.name!r} declares channels {sorted(bad) or '()'}: use {CHANNELS}")
    if info.per not in ("sensor", "passage"):
        raise PluginError(f"family {info.name!r}: per must be 'sensor' or 'passage', not {info.per!r}")
    return info


def records_of(passage: Mapping[str, Any], channels: tuple[str, ...]) -> Records:
    """The :class:`Records` a family gets from a passage file's contents (``read_passage``)."""
    attrs = passage["attrs"]
    return Records(
        time=np.asarray(passage["time"]),
        sensor_x=np.asarray(passage["sensor_x"]),
        acceleration=np.asarray(passage["acceleration"]) if "acceleration" in channels else None,
        displacement=np.asarray(passage["displacement"]) if "displacement" in channels else None,
        speed=float(attrs.get("passage_speed", np.nan)),
        span=float(attrs.get("bridge.span", np.nan)),
        attrs=MappingProxyType(dict(attrs)),
        vehicle_acceleration=(
            np.asarray(passage["vehicle_acceleration"]) if "vehicle_acceleration" in channels else None
        ),
        vehicle_channels=tuple(passage.get("vehicle_channels", ())),
        strain=np.asarray(passage["strain"]) if "strain" in channels else None,
        wheel_deflection=np.asarray(passage["wheel_deflection"]) if "wheel_deflection" in channels else None,
    )


def compute(
    family: Callable[..., Features], records: Records, params: Mapping[str, Any], where: str
) -> Features:
    """``family(records, **params)``, its answer checked: names, units and shapes as declared,
    finite or NaN values, not every value NaN. Raises :class:`PluginError` naming the family,
    the passage (``where``) and what is wrong."""
    info = info_of(family)
    try:
        out = family(records, **dict(params))
    except Exception as exc:
        raise PluginError(f"family {info.name!r} raised on {where}: {type(exc).__name__}: {exc}") from exc
    return check_features(out, info, len(records.sensor_x), where)


def under_global_seed(seed: int, call: Callable[[], Features]) -> Features:
    """``call()`` with numpy's and Python's global random state seeded ``seed``: a family that
    draws from them gives other features under another seed."""
    import random

    np.random.seed(seed)  # noqa: NPY002 (the state a plug-in must not follow)
    random.seed(seed)
    return call()


def check_seeded(
    family: Callable[..., Features], records: Records, params: Mapping[str, Any], where: str
) -> Features:
    """:func:`compute` twice, under two seeds of numpy's and Python's global random state: a
    family whose features follow it draws unseeded random numbers (raises :class:`PluginError`
    naming it and the passage). The plug-in stage checks a job's first passage so."""
    a, b = (under_global_seed(seed, lambda: compute(family, records, params, where)) for seed in (1, 2))
    if a.names != b.names or not np.array_equal(a.values, b.values, equal_nan=True):
        name = info_of(family).name
        raise PluginError(
            f"family {name!r} on {where}: draws unseeded random numbers (its features follow numpy's or "
            "Python's global random state; draw from records.rng())"
        )
    return a


def check_features(out: Any, info: FamilyInfo, n_sensor: int, where: str) -> Features:
    """What a family returned, against the contract (see :func:`compute`)."""
    said = f"family {info.name!r} on {where}"
    if not isinstance(out, Features):
        raise PluginError(f"{said} returned {type(out).__name__}, not vbishm.plugins.contract.Features")
    values = np.asarray(out.values, dtype=float)
    rows = n_sensor if info.per == "sensor" else 1
    if values.ndim != 2 or values.shape != (rows, len(out.names)):
        raise PluginError(f"{said}: values of shape {values.shape}, expected ({rows}, {len(out.names)})")
    if len(out.units) != len(out.names) or not out.names or len(set(out.names)) != len(out.names):
        raise PluginError(f"{said}: {len(out.names)} distinct names and as many units are needed")
    if np.isinf(values).any():
        raise PluginError(f"{said}: infinite values (NaN marks a feature the record cannot give)")
    notes = {str(k): float(v) for k, v in dict(out.notes).items()}
    return Features(tuple(map(str, out.names)), tuple(map(str, out.units)), values, notes)


def identity(family: Callable[..., Features]) -> dict[str, str]:
    """What names a family's code: its name and version, its distribution's version, and a
    digest of its module's source (an edit reruns its stage, and only its stage)."""
    info = info_of(family)
    module = inspect.getmodule(family)
    source = inspect.getsource(module) if module is not None else inspect.getsource(family)
    top = (module.__name__ if module else "").split(".")[0]
    try:
        dist = metadata.packages_distributions().get(top, [""])[0]
        dist_version = metadata.version(dist) if dist else ""
    except metadata.PackageNotFoundError:
        dist, dist_version = "", ""
    return {
        "plugin.name": info.name,
        "plugin.version": info.version,
        "plugin.module": module.__name__ if module else "",
        "plugin.function": family.__name__,
        "plugin.distribution": f"{dist} {dist_version}".strip(),
        "plugin.source_sha256": hashlib.sha256(source.encode()).hexdigest()[:16],
    }
