"""A study's grouped features -> the detection dataset: every method's variables, and a grid's cells.

The inputs are read and grouped by :mod:`.inputs`; the dataset's summary rows are
:mod:`.summary`'s.
"""

from __future__ import annotations

import zlib
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..files.detection_file import detection_dataset
from ..states import State
from . import compensation as cmp
from . import deflection as dfl
from . import zones as zn
from .by_class import fleet_of
from .compensation import Compensation
from .evidence import LOCATION_TOLERANCE_M, established
from .inputs import DeflectionMatrices, ParameterMatrices
from .location import (
    locate_states,
    nearest_error,
    outlier_passages,
    passage_robust_locations,
    relative_index,
    robust_index,
)
from .mahalanobis import DetectionResult, DetectionSettings, detect, spearman_rho
from .zones import ZoneSettings

IN_SAMPLE_NOTE = (
    "IN-SAMPLE reference (the seed paper's apparent protocol): the reference distribution "
    "is estimated from the healthy test passages themselves, whose roads the damaged sets "
    "share. Healthy distances are in-sample, their sum is fixed at (n-1)p, and any other "
    "data looks far; this is not an honest false-alarm estimate."
)


METHOD_VARIABLES = {
    # name: (units, long_name); method and unit are in the name
    "location_arima_sum_m": ("m", "sensor of the largest summed D^2 (the paper's rule)"),
    "location_error_arima_sum_m": ("m", "arima_sum location's distance to the damage"),
    "location_arima_robust_m": ("m", "sensor of the largest median D^2 relative to its healthy median"),
    "location_error_arima_robust_m": ("m", "arima_robust location's distance to the damage"),
    "location_passage_arima_robust_m": ("m", "arima_robust location of each single test passage"),
    "location_spread_arima_robust_m": ("m", "std of the single-passage arima_robust locations"),
    "arima_outlier_passages": (None, "test passages carrying more than half of the sensor's summed D^2"),
    "deflection_statistic": ("1", "squared norm the template adds, over the healthy scatter"),
    "deflection_reference_statistic": ("1", "leave-one-out deflection statistic of the baseline passages"),
    "deflection_threshold": (
        "1",
        "existence threshold on deflection_statistic (gamma fit to the baseline's)",
    ),
    "detection_rate_deflection": ("1", "fraction of test passages above the deflection threshold"),
    "auc_deflection": ("1", "ROC AUC of deflection_statistic against the healthy test set"),
    "location_passage_deflection_m": ("m", "deflection template's best centre for each single test passage"),
    "location_deflection_m": ("m", "best centre for the state's mean change (NaN: no significant change)"),
    "location_error_deflection_m": ("m", "deflection location's distance to the damage"),
    "location_spread_deflection_m": ("m", "std of the single-passage deflection locations"),
    "within_2_5m_deflection": ("1", "fraction of single passages located within 2.5 m of the damage"),
    "extent_deflection_m": ("m", "estimated s/(1-s) x damaged length, from the pooled amplitude"),
    "extent_passage_deflection_m": ("m", "estimated extent of each single passage"),
    "true_extent_m": ("m", "s/(1-s) x damaged length of the state"),
    "goodness_deflection": ("1", "R^2 of the pooled template fit"),
    "severity_spearman_deflection": ("1", "Spearman rho of the deflection extent vs severity for the case"),
    "locatable_deflection": (None, "1: every zone of the state lies where the deflection family can locate"),
    "deflection_change": ("m", "mean deflection change of the state's passages from the healthy mean"),
    "established_deflection": (None, "1: more test passages above the threshold than its false alarms give"),
    "zones_deflection": (None, "number of damaged zones found (0: not located)"),
    "zones_true": (None, "number of damaged zones of the state"),
    "zones_missed_deflection": (None, "true zones with no zone found within 2.5 m (one-to-one matching)"),
    "zones_false_deflection": (None, "zones found with no true zone within 2.5 m (one-to-one matching)"),
    "zones_right_deflection": (None, "1: as many zones found as there are, each within 2.5 m of its own"),
    "zone_centre_deflection_m": ("m", "centre of each zone found, ascending"),
    "zone_centre_low_deflection_m": ("m", "lower end of the centre's bootstrap interval"),
    "zone_centre_high_deflection_m": ("m", "upper end of the centre's bootstrap interval"),
    "zone_extent_deflection_m": ("m", "estimated s/(1-s) x damaged length of each zone found"),
    "zone_extent_low_deflection_m": ("m", "lower end of the extent's bootstrap interval"),
    "zone_extent_high_deflection_m": ("m", "upper end of the extent's bootstrap interval"),
    "zone_true_centre_m": ("m", "the true zone matched one to one with each zone found (NaN: none)"),
    "zone_error_deflection_m": ("m", "distance of each zone found to its matched true zone"),
    "temperature": ("degC", "measured deck temperature of each test passage"),
    "baseline_temperature": ("degC", "measured deck temperature of each baseline passage"),
    "test_passages_by_class": ("1", "test passages of each state by the fleet's vehicle class"),
    "test_passages_several_vehicles": ("1", "test passages of each state with other vehicles on the bridge"),
    "detection_rate_by_class": ("1", "ARIMA detection rate at the existence sensor per vehicle class"),
    "detection_rate_by_class_deflection": ("1", "deflection family's detection rate per vehicle class"),
    "within_2_5m_by_class_deflection": ("1", "share of each class's passages located within 2.5 m"),
    "temperature_outside_baseline": (None, "test passages measured outside the baseline's temperature range"),
    "detection_rate_uncompensated": (
        "1",
        "detection rate of the plain ARIMA distance (no compensation)",
    ),
    "auc_uncompensated": ("1", "ROC AUC of the plain ARIMA distance (no compensation)"),
    "threshold_uncompensated": ("1", "threshold of the plain ARIMA distance"),
    "compensation_terms": (None, "regression columns fitted, or latent directions removed, per sensor"),
}

ZONE_VARIABLES = [name for name in METHOD_VARIABLES if name.startswith("zone_")]
"""The (state, zone) variables of the deflection family's zones."""


def _variables(data: Mapping[str, tuple]) -> dict[str, tuple]:
    """name -> (dims, values) into xarray's (dims, values, attrs), with :data:`METHOD_VARIABLES`."""
    out = {}
    for name, (dims, values) in data.items():
        units, long_name = METHOD_VARIABLES[name]
        out[name] = (
            dims,
            np.asarray(values),
            {"long_name": long_name, **({"units": units} if units else {})},
        )
    return out


def arima_location_variables(
    mats: ParameterMatrices, res: DetectionResult, est_sum: np.ndarray, err_sum: np.ndarray
) -> dict[str, tuple]:
    """Both ARIMA location rules side by side, and the outlier fits that mislead the summed one.

    ``est_sum`` and ``err_sum`` are the summed rule's estimate and error, already computed
    for the contract's ``estimated_location``.
    """
    healthy, centres = mats.healthy, [st.centres for st in mats.states]
    est_rob, err_rob = locate_states(mats.sensor_x, robust_index(res.mahalanobis_sq, healthy), centres)
    per = passage_robust_locations(res.mahalanobis_sq, healthy, mats.sensor_x)
    return _variables(
        {
            "location_arima_sum_m": ("state", est_sum),
            "location_error_arima_sum_m": ("state", err_sum),
            "location_arima_robust_m": ("state", est_rob),
            "location_error_arima_robust_m": ("state", err_rob),
            "location_passage_arima_robust_m": (("state", "observation"), per),
            "location_spread_arima_robust_m": ("state", np.nanstd(per, axis=1)),
            "arima_outlier_passages": (("state", "sensor"), outlier_passages(res.mahalanobis_sq)),
        }
    )


def _within(err: np.ndarray, radius: float = 2.5) -> np.ndarray:
    """Fraction of each row's finite errors at most ``radius``; NaN for a row with none."""
    ok = np.isfinite(err)
    with np.errstate(invalid="ignore"):
        return np.where(ok.any(axis=1), np.sum(ok & (err <= radius), axis=1) / ok.sum(axis=1), np.nan)


DEFLECTION_NULL_KEY = 4
"""``SeedSequence(observations.seed, spawn_key=(4,))``: the deflection threshold's synthetic draws."""


DEFLECTION_ZONES_KEY = 5
"""``SeedSequence(observations.seed, spawn_key=(5, crc32(state label)))``: a state's zone tests
and bootstrap (keyed by its name, so that adding a state leaves the others' draws alone)."""


def _established(r: dfl.DeflectionResult, level: float) -> np.ndarray:
    """Per state: the deflection family's exceedances are evidence of damage (see evidence)."""
    return np.array(
        [established(int(k), int(n), 1 - level) for k, n in zip(r.exceedances, r.recorded, strict=True)]
    )


def _fill_zones(out: dict[str, np.ndarray], k: int, found: zn.Zones, ei: float) -> None:
    """State k's row of the (state, zone) arrays: centres and extents (m) with their intervals."""
    if found.fit is None:
        return
    n = found.count
    out["zone_centre_deflection_m"][k, :n] = found.fit.centres
    out["zone_centre_low_deflection_m"][k, :n] = found.centre_interval[:, 0]
    out["zone_centre_high_deflection_m"][k, :n] = found.centre_interval[:, 1]
    out["zone_extent_deflection_m"][k, :n] = found.fit.amplitudes * ei
    out["zone_extent_low_deflection_m"][k, :n] = found.amplitude_interval[:, 0] * ei
    out["zone_extent_high_deflection_m"][k, :n] = found.amplitude_interval[:, 1] * ei


def zone_variables(
    dm: DeflectionMatrices,
    r: dfl.DeflectionResult,
    states: Sequence[State],
    seen: np.ndarray,
    settings: ZoneSettings,
    seed: int,
) -> dict[str, tuple]:
    """Each state's zones (:func:`vbishm.detection.zones.identify`) as (state, zone) variables,
    matched one to one with the state's true zones."""
    width = max(settings.max_zones, 1)
    shape = (len(states), width)
    out = {name: np.full(shape, np.nan) for name in ZONE_VARIABLES}
    count = np.zeros(len(states), int)
    missed = np.zeros(len(states), int)
    false = np.zeros(len(states), int)
    for k, st in enumerate(states):
        rng = np.random.default_rng(
            np.random.SeedSequence(int(seed), spawn_key=(DEFLECTION_ZONES_KEY, zlib.crc32(st.label.encode())))
        )
        problem = zn.Problem.of(
            r.change[k], r.reference, r.templates, r.candidates, dm.baseline, int(r.complete[k])
        )
        found = zn.identify(problem, bool(seen[k]), rng, settings)
        count[k] = found.count
        _fill_zones(out, k, found, dm.flexural_rigidity)
        true = np.asarray(st.centres, float)
        centres = out["zone_centre_deflection_m"][k, : count[k]]
        pairs = zn.match(centres, true)
        for t, f in enumerate(pairs):
            if f >= 0:
                out["zone_true_centre_m"][k, f] = true[t]
                out["zone_error_deflection_m"][k, f] = abs(centres[f] - true[t])
        near = out["zone_error_deflection_m"][k] <= LOCATION_TOLERANCE_M
        missed[k] = true.size - int(np.sum(near))
        false[k] = count[k] - int(np.sum(near))
    zone = ("state", "zone")
    true_counts = np.array([len(st.centres) for st in states])
    return _variables(
        {
            "zones_deflection": ("state", count),
            "zones_true": ("state", true_counts),
            "zones_missed_deflection": ("state", missed),
            "zones_false_deflection": ("state", false),
            "zones_right_deflection": (
                "state",
                ((count == true_counts) & (missed == 0) & (false == 0)).astype(int),
            ),
            **{name: (zone, values) for name, values in out.items()},
        }
    )


def _truth(states: Sequence[State], span: float) -> tuple[list[float], list[int]]:
    """Each state's true extent s/(1-s) L_d (m), and whether all its zones are locatable."""
    extent = [st.severity / (1 - st.severity) * st.damaged_length for st in states]
    ok = [int(bool(st.centres) and bool(np.all(dfl.locatable(np.array(st.centres), span)))) for st in states]
    return extent, ok


def deflection_variables(
    dm: DeflectionMatrices,
    states: Sequence[State],
    healthy: int,
    level: float,
    seed: int,
    zones: ZoneSettings = zn.DEFAULT,
) -> tuple[dict[str, tuple], dict[str, Any]]:
    """The deflection family's existence, location, extent and severity per state (and its coords)."""
    rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(DEFLECTION_NULL_KEY,)))
    r = dfl.assess(
        dm.test, dm.baseline, dm.sensor_x, dm.positions, dm.vehicle, dm.span, level, healthy, rng,
        dm.cutoff_per_m, dm.nuisance,
    )  # fmt: skip
    centres = [st.centres for st in states]
    # a state's location and extent are said only where its passages establish damage (more
    # exceedances than false alarms give) and its mean change is significant
    evidence = _established(r, level)
    seen = evidence & (r.pooled.statistic > r.threshold)
    pooled = np.where(seen, r.pooled.location, np.nan)
    per = r.passages.location
    extent = np.where(seen, r.pooled.amplitude * dm.flexural_rigidity, np.nan)
    # for the severity trend, no significant change is no extent
    trend = np.where(seen, extent, 0.0)
    true_extent, locatable = _truth(states, dm.span)
    obs = ("state", "observation")
    variables = _variables(
        {
            "deflection_statistic": (obs, r.passages.statistic),
            "deflection_reference_statistic": ("baseline_observation", r.reference_statistic),
            "deflection_threshold": ((), r.threshold),
            "detection_rate_deflection": ("state", r.detection_rate),
            "auc_deflection": ("state", r.auc),
            "location_passage_deflection_m": (obs, per),
            "location_deflection_m": ("state", pooled),
            "location_error_deflection_m": ("state", nearest_error(pooled, centres)),
            "location_spread_deflection_m": ("state", np.nanstd(per, axis=1)),
            "within_2_5m_deflection": ("state", _within(nearest_error(per, centres))),
            "extent_deflection_m": ("state", extent),
            "extent_passage_deflection_m": (obs, r.passages.amplitude * dm.flexural_rigidity),
            "true_extent_m": ("state", true_extent),
            "goodness_deflection": ("state", r.pooled.goodness),
            "severity_spearman_deflection": ("state", severity_trend(states, trend[:, None], healthy)[:, 0]),
            "locatable_deflection": ("state", locatable),
            "deflection_change": (("state", "sensor", "position"), r.change),
            "established_deflection": ("state", evidence.astype(int)),
        }
    )
    variables.update(zone_variables(dm, r, states, seen, zones, dm.seed))
    zone = np.arange(1, max(zones.max_zones, 1) + 1)
    return variables, {
        "position": ("position", dm.positions, {"units": "m", "long_name": "front axle position"}),
        "zone": ("zone", zone, {"long_name": "zone found, by position along the span"}),
    }


def severity_trend(states: Sequence[State], index: np.ndarray, healthy: int) -> np.ndarray:
    """Spearman's rho of the damage index against severity, per case and sensor: (state, sensor).

    The healthy state is severity 0 of every case's curve; a case with fewer
    than two severities gets NaN.
    """
    rho = np.full(index.shape, np.nan)
    for case in dict.fromkeys(st.case for st in states if not st.is_healthy):
        rows = [k for k, st in enumerate(states) if st.case == case]
        if len(rows) < 2:
            continue
        curve = [healthy, *rows]
        sev = [states[k].severity for k in curve]
        for s in range(index.shape[1]):
            rho[rows, s] = spearman_rho(sev, index[curve, s])
    return rho


def build_dataset(
    mats: ParameterMatrices,
    settings: DetectionSettings,
    existence_sensor: float,
    attrs: Mapping[str, Any] | None = None,
    deflection: DeflectionMatrices | None = None,
    zones: ZoneSettings = zn.DEFAULT,
    compensation: Compensation = cmp.NONE,
):
    """Run detection and return the contract's detection dataset
    (:func:`vbishm.files.detection_file.detection_dataset`); with a ``compensation``, the
    ARIMA family's distances are compensated and the plain ones' rates kept beside them."""
    healthy = mats.healthy
    distances = cmp.for_matrices(mats, compensation, settings.reference)
    res: DetectionResult = detect(
        mats.test, mats.test_ok, mats.baseline, mats.baseline_ok, settings, healthy, distances
    )
    centres = [st.centres for st in mats.states]
    est, err = locate_states(mats.sensor_x, res.damage_index, centres)
    # beyond the paper: sensors differ in their healthy scatter, so compare each
    # sensor's index with its own healthy-test index rather than across sensors
    est_ratio, err_ratio = locate_states(mats.sensor_x, relative_index(res.damage_index, healthy), centres)
    location = {
        "estimated_location": est,
        "location_error": err,
        "estimated_location_ratio": est_ratio,
        "location_ratio_error": err_ratio,
    }
    protocol = "in_sample" if settings.reference == "in_sample" else "held-out baseline"
    summary_attrs = {
        "reference": settings.reference,
        "reference_protocol": IN_SAMPLE_NOTE if settings.reference == "in_sample" else protocol,
        "covariance": settings.covariance,
        "threshold_method": settings.threshold_method,
        "threshold_level": settings.level,
        "existence_sensor": float(existence_sensor),
        "healthy_state": mats.states[healthy].label,
        "failed_test_fits": int((~mats.test_ok).sum()) - mats.shared_fits("test"),
        "failed_baseline_fits": int((~mats.baseline_ok).sum()) - mats.shared_fits("baseline"),
        "shared_passages_excluded": mats.shared_passages(),
        "notes": "; ".join(res.notes) if res.notes else "none",
        **(attrs or {}),
    }
    ds = detection_dataset(
        mats, res, location, severity_trend(mats.states, res.damage_index, healthy), summary_attrs
    )
    extra = arima_location_variables(mats, res, est, err)
    extra.update(_variables(cmp.weather_variables(mats, res, settings, compensation)))
    ds.attrs["compensation"] = compensation.method
    coords = {}
    if deflection is not None:
        more, coords = deflection_variables(
            deflection, mats.states, healthy, settings.level, deflection.seed, zones
        )
        extra.update(more)
        ds.attrs.update(_deflection_attrs(deflection, zones))
    fleet_coords, fleet = fleet_of(mats, res, existence_sensor, extra)
    extra.update(_variables(fleet))
    return ds.assign_coords(coords | fleet_coords).assign(extra)


def _deflection_attrs(dm: DeflectionMatrices, zones: ZoneSettings) -> dict[str, Any]:
    return {
        "deflection.zones.max": zones.max_zones,
        "deflection.zones.false_zone_rate": zones.false_zone_rate,
        "deflection.zones.confidence": zones.confidence,
        "deflection.zones.separation_m": zones.separation_m,
        "deflection.axle_offsets": np.asarray(dm.vehicle.offsets),
        "deflection.axle_loads": np.asarray(dm.vehicle.loads),
        "deflection.span": dm.span,
        "deflection.flexural_rigidity": dm.flexural_rigidity,
        "deflection.cutoff_per_m": dm.cutoff_per_m,
        "deflection.conditioning": dm.conditioning,
        "deflection.nuisance_components": 0 if dm.nuisance is None else int(dm.nuisance.shape[0]),
    }
