"""Where a config's plug-ins come from: installed packages' entry points, or ``module:function``.

A family is named in ``features.plugins.<name>.family`` by an entry point of the
``vbishm.families`` group (an installed package registered it), or as ``module:function``;
a detector likewise in ``...detector`` from the ``vbishm.detectors`` group, or as
``module:Class``. A config that names code to import is as trusted as a Snakefile: a
``module:function`` is imported only from an installed package or from a file in the study's
folder, unless ``features.allow_any_module`` says otherwise.
"""

from __future__ import annotations

import importlib
import importlib.util
from importlib import metadata
from pathlib import Path
from typing import Any

from vbishm.errors import ParameterError
from vbishm.plugins.contract import PluginError
from vbishm.plugins.run import info_of

FAMILIES_GROUP = "vbishm.families"
DETECTORS_GROUP = "vbishm.detectors"
BUILTIN_DETECTORS = ("mahalanobis",)
"""Detectors vbishm itself provides (:mod:`vbishm.plugins.detectors`)."""


def installed(group: str) -> dict[str, metadata.EntryPoint]:
    """The entry points of ``group``, by name."""
    return {ep.name: ep for ep in metadata.entry_points(group=group)}


def _allowed(module: str, key: str, folder: Path, allow_any: bool) -> None:
    """A ``module:function``'s module is an installed package's or lies in the study's folder."""
    try:
        spec = importlib.util.find_spec(module)
    except (ImportError, ValueError) as exc:
        raise ParameterError(key, module, f"an importable module ({type(exc).__name__}: {exc})") from None
    if spec is None:
        raise ParameterError(key, module, "an importable module (none of that name is on the path)")
    if allow_any:
        return
    top = module.split(".")[0]
    origin = Path(spec.origin or "").resolve()
    if top in metadata.packages_distributions() or folder.resolve() in origin.parents:
        return
    raise ParameterError(
        key,
        module,
        f"a module of an installed package or a file under the study's folder {folder} (it lies at "
        f"{origin}); set features.allow_any_module: true to import it anyway",
    )


def load(ref: str, group: str, key: str, folder: Path = Path("."), allow_any: bool = False) -> Any:
    """The object ``ref`` names: an entry point of ``group``, or ``module:attribute``.

    Raises
    ------
    ParameterError
        Naming ``key``: not installed (with what is), not importable, or refused.
    """
    if ":" not in ref:
        points = installed(group)
        twice = [ep.value for ep in metadata.entry_points(group=group) if ep.name == ref]
        if len(twice) > 1:
            raise ParameterError(
                key, ref, f"a name one installed package registers ({group}: {', '.join(twice)})"
            )
        if ref not in points:
            have = ", ".join(sorted(points)) or "none"
            raise ParameterError(
                key, ref, f"an installed {group} entry point (installed: {have}) or module:name"
            )
        try:
            return points[ref].load()
        except Exception as exc:
            raise ParameterError(
                key, ref, f"an entry point that loads ({type(exc).__name__}: {exc})"
            ) from None
    module, _, attribute = ref.partition(":")
    _allowed(module, key, folder, allow_any)
    try:
        return getattr(importlib.import_module(module), attribute)
    except Exception as exc:
        raise ParameterError(key, ref, f"module:name that imports ({type(exc).__name__}: {exc})") from None


def load_family(ref: str, key: str, folder: Path = Path("."), allow_any: bool = False) -> Any:
    """The feature family ``ref`` names (:func:`load`), checked to be declared.

    Raises
    ------
    ParameterError
        Naming ``key``, as :func:`load`, or a function not declared a family.
    """
    family = load(ref, FAMILIES_GROUP, key, folder, allow_any)
    try:
        info_of(family, ref)
    except PluginError as exc:
        raise ParameterError(key, ref, f"a declared feature family ({exc})") from None
    return family
