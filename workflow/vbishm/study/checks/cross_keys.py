"""A study config's checks: what needs more than one key, before any job starts, naming the key.

The JSON schema (``workflow/schemas/config.schema.yaml``) holds every default and
checks names, types and simple ranges; :func:`validate` checks the rest (sensors
inside the span, zones on elements, enough baseline passages, records long
enough for the ARIMA order, a study of a sane size...). The sections become the
library's objects where they are used: :mod:`vbishm.simulation.from_config` (the passage set-up
and the damage states), :mod:`vbishm.study.grid` (a grid's cells), and each
section's ``from_config`` (:class:`~vbishm.features.arima.ArimaSpec`,
:class:`~vbishm.detection.mahalanobis.DetectionSettings`, ...).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from vbishm.detection.deflection.fit import zones_limit
from vbishm.detection.deflection.zone_settings import ZoneSettings
from vbishm.detection.girder import Girder
from vbishm.detection.mahalanobis import DetectionSettings
from vbishm.errors import ParameterError
from vbishm.features.arima import ArimaSpec
from vbishm.features.deflection import DeflectionSpec
from vbishm.features.families import enabled
from vbishm.plugins.contract import CHANNELS
from vbishm.simulation.bridge.girder import Bridge
from vbishm.simulation.bridge.modes import modal_analysis
from vbishm.simulation.from_config import case_geometry, passage_setup
from vbishm.simulation.passage import PassageSetup
from vbishm.study.checks.config_file import check_values
from vbishm.study.checks.physics import (
    check_cell,
    check_damage,
    check_driveby_resolution,
    check_names,
    check_resolution,
)
from vbishm.study.checks.plugins import check_plugins
from vbishm.study.checks.weather import check_weather
from vbishm.study.grid import apply_overrides, grid_cells
from vbishm.study.size import (
    AGGREGATE_JOBS,
    MAX_JOBS,
    MAX_PASSAGES,
    StudySize,
    passage_cpu_s,
    passage_file_mb,
    passage_stages,
    passages_per_job,
    store_jobs,
    study_cpu_s,
    study_disk_mb,
    typical_samples,
)

MAX_SEED = 2**63 - 1
"""netCDF stores the study seed as a 64-bit integer attribute."""


# -- validation ----------------------------------------------------------------------------------


def _check_observations(cfg: Mapping[str, Any], spec: ArimaSpec, settings: DetectionSettings) -> None:
    n_coef = len(spec.terms)
    obs = cfg["observations"]
    if not 0 <= int(obs["seed"]) <= MAX_SEED:
        raise ParameterError("observations.seed", obs["seed"], f"an integer in [0, {MAX_SEED}]")
    if obs["baseline"] <= n_coef:
        raise ParameterError(
            "observations.baseline",
            obs["baseline"],
            f"more than the {n_coef} ARIMA coefficients, or the covariance is singular",
        )
    det = cfg["detection"]
    refs = {settings.reference} | ({"in_sample"} if det.get("also_in_sample") else set())
    for ref in refs:
        key, n = (
            ("observations.baseline", obs["baseline"])
            if ref == "baseline"
            else ("observations.test", obs["test"])
        )
        if n <= n_coef:
            raise ParameterError(key, n, f"more than the {n_coef} ARIMA coefficients for the {ref} reference")
        if settings.threshold_method == "empirical" and n - 1 <= n_coef:
            raise ParameterError(
                key,
                n,
                f"at least {n_coef + 2} for detection.threshold.method: empirical (leave-one-out of {n} "
                f"leaves {n - 1} passages for {n_coef} coefficients)",
            )
    records = cfg["features"]["order_selection"]["records"]
    if records > obs["baseline"]:
        raise ParameterError(
            "features.order_selection.records", records, f"at most observations.baseline = {obs['baseline']}"
        )


ACCELERATION_NOISE_LIMIT = 0.002
"""The largest accelerometer noise ratio at which double-integrated accelerations still give the
deflection family its damage (the default study, 1 m x 40 % at midspan: detected in 9, 8, 2 and
0 of 10 passages at noise ratios 0.0005, 0.002, 0.004 and 0.006; ``benchmarks/location.py``
keeps the 0.002 and 0.006 rows). A simulated study above it is refused."""


def _check_acceleration(cfg: Mapping[str, Any], spec: DeflectionSpec) -> None:
    """Double-integrated accelerations carry the deflection only where the accelerometers are
    nearly noise-free (:data:`ACCELERATION_NOISE_LIMIT`)."""
    if spec.source == "acceleration":
        noise = max(
            passage_setup(apply_overrides(cfg, o)).simulation.noise_ratio for o in grid_cells(cfg).values()
        )
        if noise > ACCELERATION_NOISE_LIMIT:
            raise ParameterError(
                "features.deflection.source",
                spec.source,
                f"displacement: from accelerations at simulation.noise_ratio {noise:g} the deflection "
                f"family detects nothing (measured: 1 m x 40 % at midspan, default study, detected in 0 of "
                f"10 passages from noise_ratio 0.006; 8 of 10 at 0.002). Use acceleration only with "
                f"noise_ratio <= {ACCELERATION_NOISE_LIMIT:g} (config/README.md)",
            )


def _check_zones(cfg: Mapping[str, Any], setup: PassageSetup, spec: DeflectionSpec) -> None:
    """``detection.zones``: zones apart by more than the position grid, and no more than fit."""
    zones = ZoneSettings.from_config(cfg["detection"])
    separation = zones.separation_m
    if separation < 2 * spec.position_step:
        raise ParameterError(
            "detection.zones.separation",
            separation,
            f">= {2 * spec.position_step:g} m (two position steps: closer zones are one template)",
        )
    limit = zones_limit(Girder.of(setup.bridge), separation)
    if not 0 <= zones.max_zones <= limit:
        raise ParameterError(
            "detection.zones.max",
            zones.max_zones,
            f"0 to {limit}: zones {separation:g} m apart (detection.zones.separation) on the part of the "
            f"{setup.bridge.span:g} m span where a zone can be located",
        )


def _check_deflection(cfg: Mapping[str, Any], setup: PassageSetup, warnings: list[str]) -> None:
    """The deflection family needs sensors to fit a shape across, and a passage slow enough to
    separate the quasi-static deflection from the bridge's vibration."""

    spec = DeflectionSpec.from_config(cfg["features"]["deflection"])
    if not spec.enabled:
        return
    if len(setup.sensors) < 3:
        raise ParameterError(
            "sensors", list(setup.sensors), "at least 3 positions for features.deflection (or enabled: false)"
        )
    f1 = float(modal_analysis(Bridge(**{**dict(cfg["bridge"]), "n_modes": 1})).frequencies[0])
    if spec.cutoff > 0.75 * f1:
        raise ParameterError(
            "features.deflection.cutoff",
            spec.cutoff,
            f"at most 0.75 f1 = {0.75 * f1:.3g} Hz (below the bridge's vibration)",
        )
    seconds = (setup.bridge.span + setup.vehicle_lengths[0]) / setup.operation.max_speed
    if spec.cutoff * seconds < 2:
        raise ParameterError(
            "features.deflection.cutoff",
            spec.cutoff,
            f">= {2 / seconds:.3g} Hz: a passage of {seconds:.3g} s needs two cycles of the cutoff "
            f"(or a lower {'vehicle.speed' if setup.traffic is None else 'traffic.speed.range'})",
        )
    _check_acceleration(cfg, spec)
    _check_zones(cfg, setup, spec)
    _check_nuisance(cfg)
    for case in cfg["damage"]["cases"]:
        centres, _ = case_geometry(cfg, case)
        near = [c for c in centres if not Girder.of(setup.bridge).locatable(c)]
        if near:
            warnings.append(
                f"damage.cases.{case}: a zone at {near} m is too near a support for the deflection "
                "family to locate (the moment influence line vanishes there); it is reported as not locatable"
            )


def _check_nuisance(cfg: Mapping[str, Any]) -> None:
    """Removing k healthy directions leaves n - 1 - k for the scatter the threshold is drawn from."""
    from vbishm.detection.deflection.subspace import HealthyDirections

    nuisance = HealthyDirections.from_config(cfg["detection"]["deflection_nuisance"])
    n = int(cfg["observations"]["baseline"])
    if nuisance.components != "auto" and not nuisance.components < n - 1:
        raise ParameterError(
            "detection.deflection_nuisance.components",
            nuisance.components,
            f"fewer than observations.baseline - 1 = {n - 1} (auto keeps at most half the baseline)",
        )


def _check_plots(cfg: Mapping[str, Any]) -> None:
    style = cfg.get("plots", {}).get("style", "default")
    if style != "default":
        import matplotlib.style

        if style not in matplotlib.style.available:
            raise ParameterError(
                "plots.style", style, f"'default' or one of {sorted(matplotlib.style.available)}"
            )


def _check_engine(spec: ArimaSpec) -> None:
    if spec.engine == "kalman":
        from vbishm.features.kernel import status

        problem = status()
        if problem:
            raise ParameterError(
                "features.arima.engine", spec.engine, f"an engine that can run here: {problem}"
            )


def recorded_channels(simulation: Mapping[str, Any]) -> tuple[str, ...]:
    """The channels a simulated study's passage files hold (:data:`~vbishm.plugins.contract.CHANNELS`):
    the bridge's accelerations and displacements, the vehicle's where ``vehicle_channels``
    instruments it, the gauges' strains where ``strain_gauge_depth`` places them, the deflection
    under its front wheel where ``wheel_deflection`` asks.

    Parameters
    ----------
    simulation : Mapping
        The config's ``simulation`` section.
    """
    extra = {
        "vehicle_acceleration": bool(simulation.get("vehicle_channels")),
        "strain": simulation.get("strain_gauge_depth") is not None,
        "wheel_deflection": bool(simulation.get("wheel_deflection")),
    }
    return tuple(c for c in CHANNELS if extra.get(c, True))


def validate(cfg: Mapping[str, Any]) -> tuple[StudySize, list[str]]:
    """Build every object a study needs, so a bad config fails before any job runs.

    Returns
    -------
    size : StudySize
        What the study will cost.
    warnings : list of str
        What the user should know but need not fix (damage zones rounded to elements).

    Raises
    ------
    ParameterError
        Naming the key and the allowed values.
    """
    from vbishm.measured.study import is_measured

    check_values(cfg)
    if is_measured(cfg):
        from vbishm.measured.study import validate as validate_measured

        return validate_measured(cfg)
    if not cfg["damage"]["cases"]:
        raise ParameterError(
            "damage.cases",
            {},
            "at least one case (a measured study may declare none: its manifest names its states)",
        )
    recorded = recorded_channels(cfg["simulation"])
    check_plugins(cfg, recorded)
    spec = ArimaSpec.from_config(cfg["features"]["arima"])
    settings = DetectionSettings.from_config(cfg["detection"])
    check_names(cfg)
    cells = grid_cells(cfg)
    checked = [check_cell(apply_overrides(cfg, o), label, spec) for label, o in cells.items()]
    setup = passage_setup(cfg)
    warnings: list[str] = []
    check_damage(cfg, setup, warnings)
    check_resolution(setup, warnings)
    check_driveby_resolution(setup, warnings)
    _check_deflection(cfg, setup, warnings)
    _check_observations(cfg, spec, settings)
    check_weather(cfg, setup, len(spec.terms))
    if float(cfg["detection"]["existence_sensor"]) not in setup.sensors:
        raise ParameterError(
            "detection.existence_sensor",
            cfg["detection"]["existence_sensor"],
            f"one of sensors {list(setup.sensors)}",
        )
    _check_plots(cfg)
    _check_engine(spec)
    return study_size(cfg, len(cells), checked, setup), warnings


def study_size(cfg: Mapping[str, Any], n_cells: int, checked: list, setup: PassageSetup) -> StudySize:
    """A simulated study's passages, jobs, memory, disk and time (``checked``: each cell's
    :func:`~vbishm.study.checks.physics.check_cell`), refused beyond :data:`~vbishm.study.size.MAX_JOBS` or
    :data:`~vbishm.study.size.MAX_PASSAGES`."""
    obs = cfg["observations"]
    n_states = 1 + len(cfg["damage"]["cases"]) * len(cfg["damage"]["severities"])
    passages = n_cells * (obs["baseline"] + n_states * obs["test"])
    families = enabled(cfg)
    stages, passage_s = passage_stages(families), passage_cpu_s(setup, families)
    # one job per passage and stage, or per bundle of passages_per_job passages
    most = max(obs["baseline"], obs["test"])
    per_job = passages_per_job(cfg.get("passages_per_job", "auto"), passage_s, stages, most)
    bundles = n_cells * (-(-obs["baseline"] // per_job) + n_states * -(-obs["test"] // per_job))
    # a cell's detection and summary each, and the aggregates
    jobs = stages * bundles + store_jobs(n_cells, n_states) + 2 * n_cells + AGGREGATE_JOBS
    if jobs > MAX_JOBS or passages > MAX_PASSAGES:
        raise ParameterError(
            "observations.baseline / observations.test / grid",
            f"{passages} passages, {jobs} jobs",
            f"a study of at most {MAX_PASSAGES} passages and {MAX_JOBS} jobs (split it into several studies)",
        )
    samples = min(c[1] for c in checked)
    passage_mb = passage_file_mb(typical_samples(setup), len(setup.sensors), setup.road_length())
    keep = bool(cfg.get("keep_records", True))
    cpu = study_cpu_s(passages, jobs, n_cells, passage_s)
    groups = store_jobs(n_cells, n_states)
    disk = study_disk_mb(passages, passages * passage_mb, keep, groups, families)
    memory = max(c[2] for c in checked)
    return StudySize(n_cells, n_states, passages, jobs, samples, memory, disk, cpu, keep)
