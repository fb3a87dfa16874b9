"""Checks of a study's physics sections and damage cases, before any job.

Case names and severities, zones on elements, sensors the mesh tells apart, modes the
records hold, and passages that differ from each other; each failure names its key.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from typing import Any

import numpy as np

from vbishm.errors import ParameterError
from vbishm.features.arima import ArimaSpec, minimum_samples
from vbishm.simulation.bridge.girder import DamageZone, damaged_length, element_rigidities
from vbishm.simulation.bridge.modes import modal_analysis
from vbishm.simulation.bridge.supports import BearingChange, changed_supports
from vbishm.simulation.from_config import case_bearing, case_geometry, passage_setup
from vbishm.simulation.passage import PassageSetup
from vbishm.simulation.traffic import LANES
from vbishm.states import HEALTHY, severity_label
from vbishm.study.size import MAX_JOB_MEMORY_MB, record_samples, simulation_memory_mb

MAX_SEVERITY = 0.9
"""Largest fraction of EI a zone may lose."""
SEVERITY_REASON = (
    "beyond it a zone is a hinge, not a stiffness loss: the beam model keeps plane sections and "
    "linear elasticity, the modes it superposes cannot bend within one element, and a 99.9999 % "
    "loss gave f1 = 0.0045 Hz and metres of deflection"
)


def check_names(cfg: Mapping[str, Any]) -> None:
    cases = cfg["damage"]["cases"]
    if not cases:
        raise ParameterError(
            "damage.cases", cases, "at least one damage case (a healthy-only study has no test)"
        )
    lowered: dict[str, str] = {}
    for name in cases:
        if not isinstance(name, str):
            raise ParameterError(
                "damage.cases", name, "a name that starts with a letter (quote it, e.g. 'D1'), not a number"
            )
        if name.lower() == HEALTHY:  # 'Healthy' beside 'healthy' would read as the healthy state
            raise ParameterError(
                "damage.cases", name, f"a case name other than {HEALTHY!r} in any case (reserved)"
            )
        if name.lower() in lowered:  # one folder on case-insensitive file systems
            raise ParameterError(
                "damage.cases", name, f"a name that differs from {lowered[name.lower()]!r} in more than case"
            )
        lowered[name.lower()] = name
    severities = [float(s) for s in cfg["damage"]["severities"]]
    if not severities:
        raise ParameterError("damage.severities", severities, "at least one severity in (0, 1)")
    labels: dict[str, float] = {}
    for s in severities:
        if not 0 < s <= MAX_SEVERITY:
            raise ParameterError("damage.severities", s, f"in (0, {MAX_SEVERITY:g}] ({SEVERITY_REASON})")
        label = severity_label(s)
        if label in labels:
            raise ParameterError(
                "damage.severities",
                [labels[label], s],
                f"distinct values: both would be stored under '{label}'",
            )
        labels[label] = s


def check_damage(cfg: Mapping[str, Any], setup: PassageSetup, warnings: list[str]) -> None:
    cases = cfg["damage"]["cases"]
    for case in cases:
        _check_bearing(cfg, case, setup)
        centres, length = case_geometry(cfg, case)
        zs = [DamageZone(c, length, 0.5) for c in centres]
        try:
            hits = [element_rigidities(setup.bridge, [z]) < setup.bridge.flexural_rigidity for z in zs]
        except ParameterError as exc:
            raise ParameterError(f"damage.cases.{case}", cases[case], exc.allowed) from None
        for i, j in itertools.combinations(range(len(zs)), 2):
            if (hits[i] & hits[j]).any():
                raise ParameterError(
                    f"damage.cases.{case}",
                    cases[case],
                    f"zones that do not overlap (the zones at {centres[i]:g} and {centres[j]:g} m "
                    "share elements)",
                )
        damaged, requested = damaged_length(setup.bridge, zs), length * len(zs)
        if abs(damaged - requested) > 1e-6 * requested:
            warnings.append(
                f"damage.cases.{case}: {requested:g} m requested but {damaged:g} m of girder is damaged "
                f"(every element whose centre lies in the zone; elements are "
                f"{setup.bridge.element_length:g} m). Align the zone edges with element boundaries, "
                "e.g. with bridge.n_elements."
            )


def _check_bearing(cfg: Mapping[str, Any], case: str, setup: PassageSetup) -> None:
    """A bearing case names a support of the bridge that its change can happen to."""
    at = case_bearing(cfg, case)
    if at is None:
        return
    try:
        changed_supports(setup.bridge.supports, setup.bridge.spans, 1.0, [BearingChange(at[0], at[1], 0.5)])
    except ParameterError as exc:
        raise ParameterError(f"damage.cases.{case}", cfg["damage"]["cases"][case], exc.allowed) from None


def check_resolution(setup: PassageSetup, warnings: list[str]) -> None:
    """Sensors the mesh can tell apart, and modes the records can hold."""
    x = sorted(setup.sensors)
    gaps = [(a, b) for a, b in zip(x, x[1:], strict=False) if b - a < setup.bridge.element_length]
    if gaps:
        raise ParameterError(
            "sensors",
            list(gaps[0]),
            f"positions at least one element ({setup.bridge.element_length:g} m) apart: closer sensors "
            "lie on one element and record one field twice",
        )
    nyquist = setup.simulation.sampling_rate / 2
    f = modal_analysis(setup.bridge).frequencies
    above = [(k + 1, float(fk)) for k, fk in enumerate(f) if fk > nyquist]
    if above:
        listed = ", ".join(f"mode {k} at {fk:.3g} Hz" for k, fk in above)
        warnings.append(
            f"bridge.n_modes: {listed} above the records' Nyquist frequency ({nyquist:g} Hz at "
            "simulation.sampling_rate): the anti-alias filter removes them, so they cost time and "
            "add nothing to the records"
        )


def check_driveby_resolution(setup: PassageSetup, warnings: list[str]) -> None:
    """With the vehicle instrumented: one crossing resolves v / L, so a bridge frequency closer
    than that to one of the vehicle's own (on a rigid road) is one line with it in a passage's
    spectrum; said before any job, with the numbers.

    Parameters
    ----------
    setup : PassageSetup
        The study's passage set-up.
    warnings : list of str
        Where the warning is added.
    """
    if not setup.simulation.vehicle_channels:
        return
    import scipy.linalg

    system = setup.vehicle.system()
    eig = scipy.linalg.eigh(system.stiffness, system.mass, eigvals_only=True)
    vehicle = np.sqrt(np.clip(eig, 0.0, None)) / (2 * np.pi)
    bridge = float(modal_analysis(setup.bridge).frequencies[0])
    resolution = setup.operation.max_speed / setup.bridge.span
    near = [float(f) for f in vehicle if abs(f - bridge) < resolution]
    if near:
        warnings.append(
            f"simulation.vehicle_channels: one crossing at {setup.operation.max_speed:g} m/s resolves "
            f"{resolution:.3g} Hz (v / L), and the vehicle's own frequency {near[0]:.3g} Hz lies "
            f"{abs(near[0] - bridge):.3g} Hz from the bridge's first ({bridge:.3g} Hz): the vehicle's "
            "records show them as one line (its contact-point response removes the vehicle's own)"
        )


def check_variability(cfg: Mapping[str, Any], setup: PassageSetup, cell: str) -> None:
    """Refuse a study whose passages would all be identical (the covariance would be singular)."""
    op, rough = setup.operation, setup.roughness
    road_varies = rough.per_passage and not rough.smooth and cfg["vehicle"].get("model") != "moving_force"
    if setup.traffic is not None:
        return  # a fleet's passages differ in vehicle, weight and speed
    if (
        setup.simulation.noise_ratio == 0
        and op.speed_variation == 0
        and op.mass_variation == 0
        and not road_varies
    ):
        raise ParameterError(
            "simulation.noise_ratio",
            0,
            f"> 0, or vehicle.speed_variation / vehicle.mass_variation > 0, or a new road per passage "
            f"(roughness.per_passage with a vehicle that feels it): otherwise every passage of {cell} is "
            "identical and the healthy scatter is zero",
        )


def check_cell(cfg: Mapping[str, Any], cell: str, spec: ArimaSpec) -> tuple[PassageSetup, int, float]:
    try:
        return check_cell_setup(cfg, cell, spec)
    except ParameterError as exc:
        if cell != "nominal":
            raise ParameterError(f"{exc.name} (grid cell {cell})", exc.value, exc.allowed) from None
        raise


VEHICLE_DEFAULTS = {"model": "half_car", "speed": 10.0, "speed_variation": 0.0, "mass_variation": 0.0}
"""The vehicle section as the schema fills it when a config leaves it out."""


def check_traffic(cfg: Mapping[str, Any]) -> None:
    """A study with a fleet takes its vehicles and speeds from ``traffic``: a key set in the
    ``vehicle`` section too would be silently unused, so it is refused; so is excluding
    shared passages where no other vehicle crosses."""
    flow = (cfg.get("traffic") or {}).get("flow", {})
    if cfg["detection"].get("several_vehicles") == "exclude" and not any(flow.get(k) for k in LANES):
        raise ParameterError(
            "detection.several_vehicles",
            "exclude",
            "keep, unless traffic.flow puts other vehicles on the bridge (there are none to exclude)",
        )
    if cfg.get("traffic") is None:
        return
    for key, value in cfg["vehicle"].items():
        if key not in VEHICLE_DEFAULTS or value != VEHICLE_DEFAULTS[key]:
            raise ParameterError(
                f"vehicle.{key}",
                value,
                "left out in a study with a traffic section (each class has its vehicle under "
                "traffic.classes.<name>.vehicle, and traffic.speed gives the speeds)",
            )


def check_vehicle_channels(setup: PassageSetup) -> None:
    """Drive-by channels name DOFs the vehicle model has, on one vehicle (a fleet's classes are
    other models, none of them the instrumented one).

    Parameters
    ----------
    setup : PassageSetup
        The study's passage set-up.
    """
    channels = setup.simulation.vehicle_channels
    if setup.simulation.wheel_deflection and setup.traffic is not None:
        raise ParameterError("simulation.wheel_deflection", True, "false in a study with a fleet (traffic)")
    if not channels:
        return
    if setup.traffic is not None:
        raise ParameterError(
            "simulation.vehicle_channels", list(channels), "left out in a study with a fleet (traffic)"
        )
    names = setup.vehicle.system().dof_names
    for i, c in enumerate(channels):
        if c not in names:
            model = type(setup.vehicle).__name__
            has = f"one of its DOFs: {', '.join(names)}" if names else "none: it has no DOFs to instrument"
            raise ParameterError(
                f"simulation.vehicle_channels[{i}]", c, f"a DOF of the vehicle ({model}): {has}"
            )


def check_cell_setup(cfg: Mapping[str, Any], cell: str, spec: ArimaSpec) -> tuple[PassageSetup, int, float]:
    check_traffic(cfg)
    setup = passage_setup(cfg)
    check_vehicle_channels(setup)
    samples = record_samples(setup)
    need = minimum_samples(spec.order)
    speed_key = "vehicle.speed" if setup.traffic is None else "traffic.speed.range"
    if samples < need:
        raise ParameterError(
            speed_key,
            setup.operation.speed,
            f"slow enough for records of >= {need} samples for ARIMA{spec.order}: at "
            f"{setup.operation.max_speed:g} m/s and {setup.simulation.sampling_rate:g} Hz a passage "
            f"gives {samples}",
        )
    memory = simulation_memory_mb(setup)
    if memory > MAX_JOB_MEMORY_MB:
        raise ParameterError(
            f"bridge.n_elements / {speed_key} / simulation.time_step",
            f"{setup.bridge.n_elements} elements, {setup.operation.speed:g} m/s, "
            f"{setup.simulation.time_step:g} s",
            f"a passage that fits in {MAX_JOB_MEMORY_MB} MB (this one needs about {memory:.0f} MB)",
        )
    check_variability(cfg, setup, cell)
    return setup, samples, memory
