"""A detection dataset's summary: one row per state, in ``summary.csv``, and read back."""

from __future__ import annotations

import csv
import json
import os
from typing import Any

import numpy as np

from vbishm.files.identity import SETTINGS_KEY, dataset_settings, settings_mismatch
from vbishm.files.store import CorruptFileError
from vbishm.files.text import read_table_and_about, table_about, writing_table
from vbishm.states import existence_sensor, healthy_row

STATE_COLUMNS = ("case", "severity", "damaged_length_m", "true_extent_m", "zones_true")
"""What the state is: its case and severity, the girder length that loses stiffness (whole
elements), the true extent s / (1 - s) L_d and the true number of zones."""
DEFLECTION_ANSWER = (
    "detection_rate_deflection",
    "false_alarm_rate_deflection",
    "auc_deflection",
    "established_deflection",
    "location_deflection_m",
    "location_error_deflection_m",
    "extent_deflection_m",
    "zones_deflection",
)
"""The deflection family's answer: is there damage, where, how large (its zones follow)."""
DEFLECTION_MORE = (
    "intervals_leave_out",
    "location_spread_deflection_m",
    "within_2_5m_deflection",
    "severity_spearman_deflection",
    "locatable_deflection",
    "zones_missed_deflection",
    "zones_false_deflection",
    "zones_right_deflection",
    "not_located_deflection",
)
ARIMA_ANSWER = (
    "sensor_x",
    "detection_rate",
    "false_alarm_rate",
    "auc",
    "location_arima_robust_m",
    "location_error_arima_robust_m",
    "location_spread_arima_robust_m",
)
"""The ARIMA family's answer at the existence sensor ``sensor_x``, located by the robust rule
(each sensor's median D^2 over its own healthy median), the one the report's table and the
verdict use."""
ARIMA_MORE = (
    "location_arima_sum_m",
    "location_error_arima_sum_m",
    "arima_outlier_passages",
    "location_arima_ratio_m",
    "location_error_arima_ratio_m",
    "damage_index",
    "severity_spearman_rho",
    "best_auc",
    "best_auc_sensor_x",
    "threshold",
    "n_valid",
    "reference",
)
"""The ARIMA family's other rules and numbers: the paper's rule (``location_arima_sum_m``, the
sensor of the largest summed D^2), the same over each sensor's healthy index (``_ratio``), the
damage index (sum of D^2), its Spearman rho against severity, the best sensor by AUC, the
threshold, the valid passages and the reference protocol."""
SUMMARY_COLUMNS = (*STATE_COLUMNS, *DEFLECTION_ANSWER, *DEFLECTION_MORE, *ARIMA_ANSWER, *ARIMA_MORE)
"""Every study's columns, less the zones' (after ``zones_deflection``), the weather's and the
fleet's (at the end); docs/reference.md has them in one table."""
ZONE_COLUMNS = (
    "centre",
    "centre_low",
    "centre_high",
    "extent",
    "extent_low",
    "extent_high",
    "true_centre",
    "error",
)
"""Each zone's columns in summary.csv, ``zone<k>_<name>_m`` for k = 1 .. detection.zones.max."""
COMPUTED = (
    "case", "severity", "damaged_length_m", "reference", "sensor_x", "n_valid", "threshold",
    "detection_rate", "false_alarm_rate", "auc", "damage_index", "location_arima_ratio_m",
    "location_error_arima_ratio_m", "severity_spearman_rho", "best_auc", "best_auc_sensor_x",
    "false_alarm_rate_deflection", "not_located_deflection", "intervals_leave_out",
)  # fmt: skip
"""The columns :func:`summary_rows` computes from detection.nc (its existence sensor, its rows)."""
PER_STATE = tuple(c for c in SUMMARY_COLUMNS if c not in COMPUTED)
"""The columns read as they are from detection.nc's variables of the same name (NaN for a family
the study did not run)."""


def zone_columns(ds) -> list[str]:
    """The zone columns of a detection dataset's summary (none without the deflection family)."""
    n = ds.sizes.get("zone", 0) if "zone_centre_deflection_m" in ds else 0
    return [f"zone{k}_{name}_m" for k in range(1, n + 1) for name in ZONE_COLUMNS]


WEATHER_COLUMNS = (
    "compensation",
    "reference_regimes",
    "detection_rate_uncompensated",
    "false_alarm_rate_uncompensated",
    "auc_uncompensated",
    "temperature_low_c",
    "temperature_high_c",
    "temperature_outside_baseline",
)
"""A study with weather's columns in summary.csv (none in a study at one temperature): the
compensation and the healthy reference's regimes, the plain distance's rates beside the
compensated ones at the existence sensor,
and the state's measured temperatures against the baseline's range."""


def weather_columns(ds) -> list[str]:
    """The weather columns of a detection dataset's summary (none at one temperature)."""
    return list(WEATHER_COLUMNS) if "temperature" in ds or "auc_uncompensated" in ds else []


TRAFFIC_COLUMNS = ("vehicle_classes", "conditioning_deflection")
"""A fleet study's columns in summary.csv (none with one vehicle): the state's test passages by
class, and how the deflection family took the vehicles into account."""


BY_CLASS = {
    "detection_rate_by_class": "detection_rate",
    "detection_rate_by_class_deflection": "detection_rate_deflection",
    "within_2_5m_by_class_deflection": "within_2_5m_deflection",
}
"""A fleet's rates per class in detection.nc -> their columns' stem in summary.csv,
``<stem>_<class>`` for each class (the healthy row's detection rates are its false alarms)."""


def traffic_columns(ds) -> list[str]:
    """The fleet columns of a detection dataset's summary (none with one vehicle): with a
    ``traffic.flow`` the count of test passages that other vehicles shared, then each family's
    rates per vehicle class."""
    if "test_passages_by_class" not in ds:
        return []
    names = [str(c) for c in ds.vehicle_class.values]
    per_class = [f"{stem}_{c}" for var, stem in BY_CLASS.items() if var in ds for c in names]
    shared = ["several_vehicles"] if "test_passages_several_vehicles" in ds else []
    return [*TRAFFIC_COLUMNS, *shared, *per_class]


def _traffic(ds, k: int) -> dict[str, Any]:
    if not traffic_columns(ds):
        return {}
    counts = ds.test_passages_by_class.values[k]
    names = [str(c) for c in ds.vehicle_class.values]
    out = {
        "vehicle_classes": "; ".join(f"{name} {int(n)}" for name, n in zip(names, counts, strict=True)),
        "conditioning_deflection": ds.attrs.get("deflection.conditioning", ""),
    }
    if "test_passages_several_vehicles" in ds:
        out["several_vehicles"] = int(ds.test_passages_several_vehicles.values[k])
    for var, stem in BY_CLASS.items():
        if var in ds:
            out.update({f"{stem}_{c}": float(v) for c, v in zip(names, ds[var].values[k], strict=True)})
    return out


def _weather(ds, k: int, h: int, s: int) -> dict[str, Any]:
    if not weather_columns(ds):
        return {}
    nan = float("nan")
    plain = "auc_uncompensated" in ds
    t = ds["temperature"].values[k] if "temperature" in ds else np.array([nan])
    return {
        "compensation": ds.attrs.get("compensation", "none"),
        "reference_regimes": int(ds.reference_regimes.values[s]) if "reference_regimes" in ds else 1,
        "detection_rate_uncompensated": float(ds.detection_rate_uncompensated.values[k, s]) if plain else nan,
        "false_alarm_rate_uncompensated": float(ds.detection_rate_uncompensated.values[h, s])
        if plain
        else nan,
        "auc_uncompensated": float(ds.auc_uncompensated.values[k, s]) if plain else nan,
        "temperature_low_c": float(np.nanmin(t)) if np.isfinite(t).any() else nan,
        "temperature_high_c": float(np.nanmax(t)) if np.isfinite(t).any() else nan,
        "temperature_outside_baseline": (
            int(ds.temperature_outside_baseline.values[k]) if "temperature_outside_baseline" in ds else 0
        ),
    }


def _zone_source(name: str) -> str:
    return "zone_true_centre_m" if name == "true_centre" else f"zone_{name}_deflection_m"


def not_located(ds, k: int) -> str:
    """Why the deflection family gives state k no zone ("" where it gives one)."""
    if "zones_deflection" not in ds or int(ds.zones_deflection.values[k]) > 0:
        return ""
    if not int(ds.established_deflection.values[k]):
        return "no damage established"
    if "locatable_deflection" in ds and not int(ds.locatable_deflection.values[k]):
        return "too near a support"
    return "no template with a positive extent fits the change"


ONE_ROAD_LEFT_OUT = "the study's one road and the model's error (the interval resamples passages)"
OTHER_LEFT_OUT = "the model's error and what every passage shares (the interval resamples passages)"
MODEL_TERM = (
    "; its extent holds detection.zones.model_error = {u:g} of itself for them, calibrated on the "
    "default study's physics (config/README.md)"
)


def intervals_leave_out(ds) -> str:
    """What the zones' 95 % intervals cannot see, said beside each of them: they resample the
    state's passages, so what every passage shares is not in their scatter; a simulated study
    with one road (``roughness.per_passage: false``) shares its road, whose effect on the damaged
    deck's dynamics is the same in every passage, and every study the model's own error. The
    extents' intervals hold ``detection.zones.model_error`` for them, a term calibrated by
    simulation (docs/findings.md measures how often the intervals cover the truth end to end)."""
    one_road = ds.attrs.get("physics.roughness.per_passage")
    said = ONE_ROAD_LEFT_OUT if one_road is not None and not int(one_road) else OTHER_LEFT_OUT
    u = float(ds.attrs.get("detection.zones.model_error", 0.0))
    return said + (MODEL_TERM.format(u=u) if u > 0 else "")


def summary_rows(ds) -> list[dict[str, Any]]:
    """One row per state at the existence sensor (plus its best sensor by AUC)."""
    s = existence_sensor(ds)
    rows = []
    h = healthy_row(ds)
    healthy_rate = float(ds.detection_rate.values[h, s])
    for k in range(ds.sizes["state"]):
        auc = ds.auc.values[k]
        best = int(np.nanargmax(auc)) if k != h and np.any(np.isfinite(auc)) else s
        rows.append(
            {
                "case": str(ds.case.values[k]),
                "severity": float(ds.severity.values[k]),
                "damaged_length_m": float(ds.damaged_length.values[k]),
                "reference": ds.attrs["reference"],
                "sensor_x": float(ds.sensor_x.values[s]),
                "n_valid": int(ds.n_valid.values[k, s]),
                "threshold": float(ds.threshold.values[s]),
                "detection_rate": float(ds.detection_rate.values[k, s]),
                "false_alarm_rate": healthy_rate,
                "auc": float(auc[s]),
                "damage_index": float(ds.damage_index.values[k, s]),
                "location_arima_ratio_m": float(ds.estimated_location_ratio.values[k]),
                "location_error_arima_ratio_m": float(ds.location_ratio_error.values[k]),
                "severity_spearman_rho": float(ds.severity_spearman.values[k, s]),
                "best_auc": float(auc[best]),
                "best_auc_sensor_x": float(ds.sensor_x.values[best]),
                **_method_columns(ds, k, h),
                **_weather(ds, k, h, s),
                **_traffic(ds, k),
            }
        )
    return rows


def _method_columns(ds, k: int, h: int) -> dict[str, Any]:
    """Every location method's columns for state k (NaN for a family the study did not run)."""
    out: dict[str, Any] = {}
    for name in PER_STATE:
        if name not in ds:
            out[name] = float("nan")
        elif name == "arima_outlier_passages":
            out[name] = int(ds[name].values[k].sum())
        else:
            out[name] = float(ds[name].values[k])
    rate = ds["detection_rate_deflection"].values[h] if "detection_rate_deflection" in ds else float("nan")
    out["false_alarm_rate_deflection"] = float(rate)
    out["not_located_deflection"] = not_located(ds, k)
    located = float(out.get("zones_deflection", 0)) > 0  # NaN: the family did not run
    out["intervals_leave_out"] = intervals_leave_out(ds) if located else ""
    for column in zone_columns(ds):
        zone, name = column.removeprefix("zone").removesuffix("_m").split("_", 1)
        out[column] = float(ds[_zone_source(name)].values[k, int(zone) - 1])
    return out


def _text(value) -> str:
    return str(value.tolist() if hasattr(value, "tolist") else value)


def summary_about(ds) -> dict[str, Any]:
    """What summary.csv's sidecar (summary.json) says of the table: its protocol and threshold,
    failed fits and notes, the settings (and their digest, which its readers check), who made it."""
    about: dict[str, Any] = {
        "reference": ds.attrs["reference_protocol"],
        "threshold": f"{ds.attrs['threshold_method']} at level {ds.attrs['threshold_level']}",
        "failed_fits_excluded": {
            "test": int(ds.attrs["failed_test_fits"]),
            "baseline": int(ds.attrs["failed_baseline_fits"]),
        },
        "notes": ds.attrs.get("notes", "none"),
        "shared_passages_excluded": ds.attrs.get("shared_passages_excluded", "none"),
    }
    excluded = ds.attrs.get("excluded_records", [])
    about["excluded_records"] = list(json.loads(excluded) if isinstance(excluded, str) else excluded)
    for group in ("physics", "features", "observations", "detection"):
        about[group] = {
            k.removeprefix(group + "."): _plain(v) for k, v in ds.attrs.items() if k.startswith(group + ".")
        }
    about[SETTINGS_KEY] = dataset_settings(ds)
    about["made_by"] = (
        f"vbishm {ds.attrs.get('vbishm.version', '?')} (git {ds.attrs.get('vbishm.git_commit', '?')})"
    )
    about["columns"] = "docs/reference.md#summarycsv"
    return about


def _plain(value) -> Any:
    value = value.tolist() if hasattr(value, "tolist") else value
    return value if isinstance(value, str | int | float | list | bool) or value is None else str(value)


def summary_columns(ds) -> list[str]:
    """summary.csv's header: the state, each family's answer first (the deflection family's with
    its zones), then the rest of each family, the weather's and the fleet's columns."""
    return [
        *STATE_COLUMNS,
        *DEFLECTION_ANSWER,
        *zone_columns(ds),
        *DEFLECTION_MORE,
        *ARIMA_ANSWER,
        *ARIMA_MORE,
        *weather_columns(ds),
        *traffic_columns(ds),
    ]


def write_summary(ds, path: str | os.PathLike) -> None:
    """The per-state summary: a plain CSV (no comment line: any reader reads it as it is) and its
    sidecar summary.json (:func:`summary_about`)."""
    rows = summary_rows(ds)
    with writing_table(path, summary_about(ds)) as fh:
        writer = csv.DictWriter(fh, fieldnames=summary_columns(ds))
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})


def read_summary(
    path: str | os.PathLike, sealed: bool = True, settings: str | None = None
) -> list[dict[str, str]]:
    """The rows of a summary CSV written by :func:`write_summary` (or by the monitoring), checked
    against its sidecar's digest (``sealed``: a copy kept under docs/ has no sidecar) and, with
    ``settings``, that its detection was made with the settings of that digest (the study's)."""
    rows, about = read_table_and_about(path, sealed=sealed)
    if settings is not None:
        found = (about if sealed else table_about(path)).get(SETTINGS_KEY)
        if why := settings_mismatch(found, settings):
            raise CorruptFileError(path, why)
    return rows
