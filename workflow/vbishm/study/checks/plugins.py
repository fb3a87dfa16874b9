"""Checks of a study's plug-in families before any job: installed, declared, named once, fed.

Each ``features.plugins.<name>`` is loaded as its job will load it
(:func:`vbishm.plugins.discovery.load`), its declaration read, its parameters bound to its
signature, and its channels checked against the study's records; each failure names the key.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import json
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from vbishm.errors import ParameterError
from vbishm.features.families import FAMILIES
from vbishm.plugins import discovery
from vbishm.plugins.run import identity, info_of


def load_family(cfg: Mapping[str, Any], name: str, folder: Path = Path(".")) -> Callable[..., Any]:
    """The family ``features.plugins.<name>`` names, loaded and declared.

    Raises
    ------
    ParameterError
        Naming ``features.plugins.<name>.family``.
    """
    entry = cfg["features"]["plugins"][name]
    allow_any = bool(cfg["features"].get("allow_any_module", False))
    return discovery.load_family(entry["family"], f"features.plugins.{name}.family", folder, allow_any)


def check_plugins(cfg: Mapping[str, Any], channels: tuple[str, ...], folder: Path = Path(".")) -> None:
    """Every plug-in of the config loads, is declared, takes its parameters and finds its
    channels among the study's (``channels``: what its records hold).

    Raises
    ------
    ParameterError
        Naming the key: a name a built-in family has, a family not installed or not
        importable (saying what is installed), parameters it does not take, or a channel the
        records lack.
    """
    plugins = cfg["features"].get("plugins") or {}
    builtin = {f.name for f in FAMILIES} | {f.folder for f in FAMILIES}
    for name, entry in plugins.items():
        if name in builtin:
            raise ParameterError(
                f"features.plugins.{name}", name, f"a name no built-in family has ({sorted(builtin)})"
            )
        if not entry.get("enabled", True):
            continue
        family = load_family(cfg, name, folder)
        info = info_of(family)
        lacking = sorted(set(info.channels) - set(channels))
        if lacking:
            raise ParameterError(
                f"features.plugins.{name}.family",
                entry["family"],
                f"a family the records can feed: {info.name!r} needs {lacking}, "
                f"the study's records hold {list(channels)}",
            )
        check_detector_entry(cfg, name, folder)
        try:
            inspect.signature(family).bind(None, **(entry.get("params") or {}))
        except TypeError as exc:
            raise ParameterError(
                f"features.plugins.{name}.params",
                entry.get("params"),
                f"parameters {info.name!r} takes ({exc})",
            ) from None
        rate = (cfg.get("simulation") or {}).get("sampling_rate") if cfg.get("source") != "measured" else None
        rate = rate or (cfg.get("measured") or {}).get("sampling_rate")
        if info.check is not None and rate:
            try:
                info.check(float(rate), **(entry.get("params") or {}))
            except ValueError as exc:
                raise ParameterError(
                    f"features.plugins.{name}.params", entry.get("params"), str(exc)
                ) from None


def load_detector(cfg: Mapping[str, Any], name: str, folder: Path = Path(".")) -> type | None:
    """The detector class ``features.plugins.<name>.detector`` names; None for the built-in one."""
    entry = cfg["features"]["plugins"][name]
    ref = entry.get("detector", "mahalanobis")
    if ref in discovery.BUILTIN_DETECTORS:
        return None
    allow_any = bool(cfg["features"].get("allow_any_module", False))
    return discovery.load(
        ref, discovery.DETECTORS_GROUP, f"features.plugins.{name}.detector", folder, allow_any
    )


def check_detector_entry(cfg: Mapping[str, Any], name: str, folder: Path = Path(".")) -> None:
    """A named detector is a class with fit, score and threshold that takes its parameters."""
    detector = load_detector(cfg, name, folder)
    if detector is None:
        return
    key, entry = f"features.plugins.{name}.detector", cfg["features"]["plugins"][name]
    if not isinstance(detector, type) or not all(
        callable(getattr(detector, m, None)) for m in ("fit", "score", "threshold")
    ):
        raise ParameterError(
            key, entry["detector"], "a class with fit(baseline), score(x) and threshold(level)"
        )
    try:
        inspect.signature(detector).bind(**(entry.get("detector_params") or {}))
    except TypeError as exc:
        raise ParameterError(
            f"{key}_params", entry.get("detector_params"), f"parameters it takes ({exc})"
        ) from None


def plugin_identity(cfg: Mapping[str, Any], name: str, folder: Path = Path(".")) -> dict[str, str]:
    """What names plug-in ``name``'s code (:func:`vbishm.plugins.run.identity`): a parameter of
    its jobs, so that an edit of its source or a new version reruns its stage and its detection.
    Read once per process (every bundle's rule asks for it)."""
    allow_any = bool(cfg["features"].get("allow_any_module", False))
    return dict(_identity(cfg["features"]["plugins"][name]["family"], allow_any, str(folder.resolve())))


@functools.cache
def _identity(ref: str, allow_any: bool, folder: str) -> tuple[tuple[str, str], ...]:
    family = discovery.load(
        ref, discovery.FAMILIES_GROUP, f"features.plugins ({ref})", Path(folder), allow_any
    )
    return tuple(identity(family).items())


def detector_identity(cfg: Mapping[str, Any], name: str, folder: Path = Path(".")) -> dict[str, str]:
    """What names plug-in ``name``'s detector: its reference and, for a detector of the user's,
    a digest of its module's source (an edit reruns the plug-in's detection)."""
    entry = cfg["features"]["plugins"][name]
    ref = entry.get("detector", "mahalanobis")
    out = {
        "detector.name": ref,
        "detector.params": json.dumps(entry.get("detector_params") or {}, sort_keys=True),
    }
    detector = load_detector(cfg, name, folder)
    if detector is not None:
        module = inspect.getmodule(detector)
        source = inspect.getsource(module) if module is not None else inspect.getsource(detector)
        out["detector.source_sha256"] = hashlib.sha256(source.encode()).hexdigest()[:16]
    return out
