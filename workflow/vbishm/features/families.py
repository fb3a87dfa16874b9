"""The feature families, one row each: what the workflow loops over instead of naming a family.

The plan, the job count, the size estimate, the stores, the scrub and the rules read it.

A family turns each passage file into a per-passage feature file under its own folder, one
job stage per passage (or per bundle), and each state's files into one store per family
(:mod:`vbishm.files.state_store`). Adding a family is a row here, its job script, its file
schema in :mod:`vbishm.files` and its config section; nothing that loops over
:data:`FAMILIES` changes (``docs/architecture.md``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from vbishm.files.deflection_file import read_deflection
from vbishm.files.feature_file import read_features
from vbishm.files.plugin_file import read_plugin_features


@dataclass(frozen=True)
class FeatureFamily:
    """One feature family as the workflow plans it."""

    name: str
    """Its config section (``features.<name>``) and its name in messages."""
    folder: str
    """``results/<study>/<folder>/``: its per-passage files and its states' stores."""
    stage: str
    """Its per-passage rule, and its job script ``workflow/scripts/<stage>.py``."""
    input_prefix: str
    """Detection's and monitoring's named inputs of its stores: ``<prefix>baseline``, ..."""
    read: Callable[..., Any]
    """Its per-passage file's checked reader (the scrub reads every file with it)."""
    cpu_s_per_sensor: float = 0.0
    """CPU time (s) a passage's job spends per sensor, job start-up left out."""
    cpu_s_per_passage: float = 0.0
    """CPU time (s) a passage's job spends besides the per-sensor share."""
    file_bytes: int = 0
    """A per-passage file's stored size (bytes) on the default study."""
    switchable: bool = True
    """Whether ``features.<name>.enabled`` can turn it off (the ARIMA family always runs: the
    paper's method, and the existence sensor's)."""
    needs_physics: bool = False
    """Whether its job takes the cell's physics as a parameter (the deflection family's
    template needs the vehicle's axles and the span)."""
    script: str = ""
    """Its job script's name, when not its stage's (every plug-in's stage runs
    ``plugin_features``)."""
    plugin: bool = False
    """A user's family (``features.plugins.<name>``, :mod:`vbishm.plugins`): detected by its own
    job, so that a broken plug-in leaves the built-in families' detection complete."""

    def enabled(self, cfg: Mapping[str, Any]) -> bool:
        """Whether a (schema-checked) study config computes this family."""
        if self.plugin:
            return bool(self.settings(cfg).get("enabled", True))
        return not self.switchable or bool(cfg["features"].get(self.name, {}).get("enabled", False))

    def settings(self, cfg: Mapping[str, Any]) -> dict[str, Any]:
        """Its config section: ``features.<name>``, or a plug-in's ``features.plugins.<name>``."""
        section = cfg["features"].get("plugins", {}) if self.plugin else cfg["features"]
        return dict(section.get(self.name, {}))

    @property
    def job_script(self) -> str:
        """The job script its stage runs (``workflow/scripts/<job_script>.py``)."""
        return self.script or self.stage

    def cpu_s(self, n_sensors: int) -> float:
        """One passage's CPU time of this family's stage with ``n_sensors`` sensors, s."""
        return self.cpu_s_per_passage + self.cpu_s_per_sensor * n_sensors


ARIMA = FeatureFamily(
    name="arima",
    folder="features",
    stage="fit_features",
    input_prefix="",
    read=read_features,
    cpu_s_per_sensor=0.02,  # one sensor's ARIMA fit and ADF tests with the kalman engine
    file_bytes=42_000,
    switchable=False,
)
"""The paper's ARIMA(p, d, q) coefficients per sensor (:mod:`vbishm.features.arima`)."""
DEFLECTION = FeatureFamily(
    name="deflection",
    folder="deflection",
    stage="deflection_features",
    input_prefix="deflection_",
    read=read_deflection,
    cpu_s_per_passage=0.06,  # the record read, filtered and written
    file_bytes=28_000,
    needs_physics=True,
)
"""The quasi-static deflection per sensor and position (:mod:`vbishm.features.deflection`)."""
FAMILIES: tuple[FeatureFamily, ...] = (ARIMA, DEFLECTION)
"""Every family, in the order the rules, stores and summaries list them."""


PLUGIN_CPU_S = 0.05
"""A plug-in's assumed CPU time per passage, s (the modal example's is a few ms)."""


def plugin_family(name: str) -> FeatureFamily:
    """The row of the plug-in family ``features.plugins.<name>``."""
    return FeatureFamily(
        name=name,
        folder=f"plugin_{name}",
        stage=f"plugin_{name}",
        input_prefix=f"plugin_{name}_",
        read=read_plugin_features,
        cpu_s_per_passage=PLUGIN_CPU_S,
        file_bytes=20_000,
        switchable=False,
        script="plugin_features",
        plugin=True,
    )


def enabled(cfg: Mapping[str, Any]) -> tuple[FeatureFamily, ...]:
    """The families a study config computes: the built-in ones, then its plug-ins."""
    plugins = tuple(plugin_family(name) for name in cfg["features"].get("plugins") or {})
    return tuple(f for f in (*FAMILIES, *plugins) if f.enabled(cfg))


def by_folder(folder: str) -> FeatureFamily:
    """The family whose files lie in ``results/<study>/<folder>/`` (a plug-in's: ``plugin_<name>``)."""
    if folder.startswith("plugin_"):
        return plugin_family(folder.removeprefix("plugin_"))
    return next(f for f in FAMILIES if f.folder == folder)
