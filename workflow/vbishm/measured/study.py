"""A measured study's config, checked as a whole before any job runs.

The declaration, the manifest, every record, and what the workflow's features
and detection need of them.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from vbishm.errors import ParameterError
from vbishm.measured import checks, declaration, manifest
from vbishm.measured.manifest import RecordPlan
from vbishm.states import HEALTHY, State

INGEST_MEMORY_MB = 400.0
"""A record of 10 sensors x 100,000 samples is 16 MB as doubles: an ingest job stays well below."""


def is_measured(cfg: Mapping[str, Any]) -> bool:
    return cfg.get("source", "simulated") == "measured"


def prepare(cfg: dict[str, Any]) -> None:
    """Before the schema fills defaults: a measured study's sensors are its acceleration
    channels' positions (``sensors`` may repeat them, not contradict them)."""
    if not is_measured(cfg):
        return
    section = cfg.get("measured") or {}
    if "manifest" not in section:
        raise ParameterError("measured.manifest", None, "the path of the study's manifest (source: measured)")
    x = list(declaration.spec(section).sensor_x)
    if "sensors" in cfg and sorted(float(v) for v in cfg["sensors"]) != x:
        raise ParameterError(
            "sensors", cfg["sensors"], f"the acceleration channels' positions {x}, or left out"
        )
    cfg["sensors"] = x
    # a measured study's cases are those it declares: the schema's simulated default cases would
    # give a manifest's D1 a centre nobody stated
    damage = cfg.setdefault("damage", {})
    if isinstance(damage, dict):
        damage.setdefault("cases", {})


def plan(cfg: Mapping[str, Any]) -> RecordPlan:
    """The manifest's records, checked row by row (:func:`vbishm.measured.manifest.plan`);
    read once per process while neither the manifest nor the section changes."""
    import json
    import os

    section = cfg["measured"]
    try:
        st = os.stat(section["manifest"])
        key = (json.dumps(section, sort_keys=True, default=str), st.st_mtime_ns, st.st_size)
    except OSError:  # no manifest: plan() says so
        return manifest.plan(section)
    if key not in _PLANS:
        _PLANS[key] = manifest.plan(section)
    return _PLANS[key]


_PLANS: dict[tuple, RecordPlan] = {}


def state_of(cfg: Mapping[str, Any]):
    """(case, severity) -> State: a case of ``damage.cases`` with its zones, any other without."""
    from vbishm.simulation.from_config import state

    def make(case: str, severity: float) -> State:
        if case in cfg["damage"]["cases"]:
            return state(cfg, case, severity)
        return State(case, float(severity))

    return make


def validate(cfg: Mapping[str, Any]):
    """Check a measured study; returns (StudySize, warnings).

    Raises
    ------
    ParameterError
        Naming the key, or the manifest's row and file (:class:`ManifestError`).
    """
    from vbishm.detection.arima.compensation_settings import Compensation
    from vbishm.detection.mahalanobis import DetectionSettings
    from vbishm.features.arima import ArimaSpec, minimum_samples
    from vbishm.features.deflection import DeflectionSpec
    from vbishm.simulation.from_config import passage_setup

    if cfg.get("grid"):
        raise ParameterError("grid", dict(cfg["grid"]), "empty in a measured study (one bridge was measured)")
    if cfg.get("monitoring", {}).get("onset"):
        raise ParameterError(
            "monitoring.onset",
            cfg["monitoring"]["onset"],
            "absent in a measured study (its unknown records are charted)",
        )
    if cfg.get("passages_per_job", "auto") not in (1, "auto"):
        raise ParameterError(
            "passages_per_job",
            cfg["passages_per_job"],
            "1 or auto (a measured study ingests a record a job; on a cluster: --config passages_per_job=1)",
        )
    spec = ArimaSpec.from_config(cfg["features"]["arima"])
    s = declaration.spec(cfg["measured"])
    p = plan(cfg)
    found = checks.check_all(p, s, minimum_samples(spec.order), span=passage_setup(cfg).bridge.span)
    states = manifest.states(p, state_of(cfg))
    _check_counts(cfg, p, len(spec.terms), DetectionSettings.from_config(cfg["detection"]).reference)
    compensation = Compensation.from_config(cfg["detection"]["compensation"])
    measured = any(r.temperature is not None for r in p.records)
    compensation.check(len(p.of(HEALTHY, "0", "baseline")), len(spec.terms), temperatures=measured)
    deflection = DeflectionSpec.from_config(cfg["features"]["deflection"])
    _check_sensors(cfg, s, p, deflection)
    _check_driveby(s, p)
    from vbishm.study.checks.plugins import check_plugins

    recorded = (
        ("acceleration",)
        + ("displacement",) * s.has_displacement
        + ("strain",) * s.has_strain
        + ("vehicle_acceleration",) * bool(s.vehicle_channels)
        + ("wheel_deflection",) * (s.wheel_channel is not None)
    )
    check_plugins(cfg, recorded)
    _check_cases(cfg, states)
    span = passage_setup(cfg).bridge.span
    for st in states:
        if st.centres and any(not 0 < c < span for c in st.centres):
            raise ParameterError(
                f"damage.cases.{st.case}", list(st.centres), f"inside the span (0, {span:g}) m"
            )
    size = _size(cfg, len(p.records), found, len(s.sensor_x), len(states))
    warnings = (
        [f"{len(p.excluded)} record(s) excluded by measured.select (listed in summary.csv):"]
        if p.excluded
        else []
    )
    warnings += [f"  {t}" for t in p.excluded_text()]
    return size, warnings


def _check_cases(cfg: Mapping[str, Any], states) -> None:
    """Every case ``damage.cases`` declares has records in the manifest (a declared case with none
    would be missing from every table without a word)."""
    named = {st.case for st in states}
    for case, value in cfg["damage"]["cases"].items():
        if case not in named:
            found = ", ".join(sorted(named)) or "none"
            raise ParameterError(
                f"damage.cases.{case}",
                value,
                f"a case some record of the manifest names (its states' cases: {found}), or removed",
            )


def _size(cfg: Mapping[str, Any], n: int, found: Mapping[Any, Any], n_sensors: int, n_states: int):
    """A measured study's size: its records ingested, a job a record and stage, its stores."""
    from vbishm.features.families import enabled
    from vbishm.study.size import (
        AGGREGATE_JOBS,
        StudySize,
        passage_stages,
        records_mb,
        store_jobs,
        study_disk_mb,
    )

    samples = min(c.samples for c in found.values())
    keep = bool(cfg.get("keep_records", True))
    records = sum(records_mb(c.samples, n_sensors) for c in found.values())
    families = enabled(cfg)
    disk = study_disk_mb(n, records, keep, store_jobs(1, n_states), families)
    jobs = passage_stages(families) * n + store_jobs(1, n_states) + AGGREGATE_JOBS
    return StudySize(1, n_states, n, jobs, samples, INGEST_MEMORY_MB, disk, keeps_records=keep)


def _check_counts(cfg: Mapping[str, Any], p: RecordPlan, n_coef: int, reference: str) -> None:
    """Enough healthy baseline records for a covariance, and held-out healthy test records."""
    baseline, healthy_test = p.of(HEALTHY, "0", "baseline"), p.of(HEALTHY, "0", "test")
    if len(baseline) <= n_coef:
        raise ParameterError(
            p.manifest,
            f"{len(baseline)} healthy baseline records",
            f"more than the {n_coef} ARIMA coefficients",
        )
    if len(healthy_test) < 2:
        raise ParameterError(
            p.manifest,
            f"{len(healthy_test)} healthy test records",
            "at least 2: held-out healthy records estimate the false-alarm rate every other "
            "state is judged against (mark some healthy records role test)",
        )
    in_sample = reference == "in_sample" or cfg["detection"].get("also_in_sample")
    if in_sample and len(healthy_test) <= n_coef:
        raise ParameterError(
            p.manifest,
            f"{len(healthy_test)} healthy test records",
            f"more than {n_coef} for the in-sample reference",
        )
    records = cfg["features"]["order_selection"]["records"]
    if records > len(baseline):
        raise ParameterError(
            "features.order_selection.records",
            records,
            f"at most the {len(baseline)} healthy baseline records",
        )


def _check_driveby(s, p: RecordPlan) -> None:
    """A drive-by record needs its vehicle's speed: the crossing's time maps to the deck with it."""
    if s.vehicle_channels or s.wheel_channel is not None:
        _require_speeds(
            p,
            "a drive-by record (measured.channels has vehicle_acceleration or wheel_deflection "
            "channels) needs its vehicle's speed, which maps the crossing to the deck",
        )


def _require_speeds(p: RecordPlan, why: str) -> None:
    """Every record has its speed in the manifest, or the first without is refused, by row and file."""
    for r in p.records:
        if r.speed is None:
            raise manifest.ManifestError(
                f"{p.manifest} row {r.row} ({r.file})", f"no speed in column speed: {why}"
            )


def _check_sensors(cfg: Mapping[str, Any], s, p: RecordPlan, deflection) -> None:
    """The existence sensor is a channel's; the deflection family has what it needs."""
    if float(cfg["detection"]["existence_sensor"]) not in s.sensor_x:
        raise ParameterError(
            "detection.existence_sensor",
            cfg["detection"]["existence_sensor"],
            f"one of sensors {list(s.sensor_x)}",
        )
    if not deflection.enabled:
        return
    if deflection.source == "displacement" and not s.has_displacement:
        raise ParameterError(
            "features.deflection.source",
            "displacement",
            "acceleration, or displacement channels in measured.channels (or enabled: false)",
        )
    if deflection.speed_error:
        raise ParameterError(
            "features.deflection.speed_error",
            deflection.speed_error,
            "0 in a measured study (speeds are measured)",
        )
    if len(s.sensor_x) < 3:
        raise ParameterError(
            "measured.channels", list(s.sensor_x), "at least 3 positions for features.deflection"
        )
    _require_speeds(
        p, "the deflection family maps time to position with it (or features.deflection.enabled: false)"
    )
