"""A detection dataset's summary: one row per state, in ``summary.csv``, and read back."""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..files.identity import SETTINGS_MARK, dataset_settings, settings_mismatch, table_settings
from ..files.store import CorruptFileError, read_table, writing_table
from ..states import existence_sensor, healthy_row

SUMMARY_COLUMNS = (
    "case",
    "severity",
    "damaged_length_m",
    "reference",
    "sensor_x",
    "n_valid",
    "threshold",
    "detection_rate",
    "false_alarm_rate",
    "auc",
    "damage_index",
    "estimated_location_m",
    "location_error_m",
    "estimated_location_ratio_m",
    "location_ratio_error_m",
    "severity_spearman_rho",
    "best_auc",
    "best_auc_sensor_x",
    "location_arima_sum_m",
    "location_error_arima_sum_m",
    "location_arima_robust_m",
    "location_error_arima_robust_m",
    "location_spread_arima_robust_m",
    "arima_outlier_passages",
    "detection_rate_deflection",
    "false_alarm_rate_deflection",
    "auc_deflection",
    "location_deflection_m",
    "location_error_deflection_m",
    "location_spread_deflection_m",
    "within_2_5m_deflection",
    "extent_deflection_m",
    "true_extent_m",
    "severity_spearman_deflection",
    "locatable_deflection",
    "established_deflection",
    "zones_deflection",
    "zones_true",
    "zones_missed_deflection",
    "zones_false_deflection",
    "zones_right_deflection",
    "not_located_deflection",
)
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
PER_STATE = [
    c
    for c in SUMMARY_COLUMNS[SUMMARY_COLUMNS.index("location_arima_sum_m") :]
    if c not in ("false_alarm_rate_deflection", "not_located_deflection")
]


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
                "estimated_location_m": float(ds.estimated_location.values[k]),
                "location_error_m": float(ds.location_error.values[k]),
                "estimated_location_ratio_m": float(ds.estimated_location_ratio.values[k]),
                "location_ratio_error_m": float(ds.location_ratio_error.values[k]),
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
    for column in zone_columns(ds):
        zone, name = column.removeprefix("zone").removesuffix("_m").split("_", 1)
        out[column] = float(ds[_zone_source(name)].values[k, int(zone) - 1])
    return out


def _text(value) -> str:
    return str(value.tolist() if hasattr(value, "tolist") else value)


def write_summary(ds, path: str | os.PathLike) -> None:
    """The per-state summary CSV; a header comment states protocol and failed fits."""
    rows = summary_rows(ds)
    with writing_table(path) as fh:
        # comment lines stay free of the separator, so any CSV reader that skips '#' works
        fh.write(f"# reference: {ds.attrs['reference_protocol']}\n".replace(",", ";"))
        fh.write(
            f"# threshold: {ds.attrs['threshold_method']} at level {ds.attrs['threshold_level']}; "
            f"failed fits excluded: {ds.attrs['failed_test_fits']} test and "
            f"{ds.attrs['failed_baseline_fits']} baseline\n"
        )
        if ds.attrs.get("notes", "none") != "none":
            fh.write(f"# notes: {ds.attrs['notes']}\n".replace(",", ";"))
        if ds.attrs.get("shared_passages_excluded", "none") != "none":
            shared = ds.attrs["shared_passages_excluded"]
            fh.write(
                f"# left out of the ARIMA family (another vehicle on the bridge): {shared}\n".replace(
                    ",", ";"
                )
            )
        excluded = ds.attrs.get("excluded_records", [])
        for text in json.loads(excluded) if isinstance(excluded, str) else excluded:
            fh.write(f"# excluded record: {text}\n".replace(",", ";"))
        for group in ("physics", "features", "observations", "detection"):
            items = [
                f"{k.removeprefix(group + '.')}={_text(v)}"
                for k, v in ds.attrs.items()
                if k.startswith(group + ".")
            ]
            if items:
                fh.write(f"# {group}: " + "; ".join(items).replace(",", " ") + "\n")
        fh.write(f"{SETTINGS_MARK}{dataset_settings(ds)}\n")  # its readers check it is the study's
        fh.write(
            f"# made by vbishm {ds.attrs.get('vbishm.version', '?')} "
            f"(git {ds.attrs.get('vbishm.git_commit', '?')}); damaged_length_m is the girder length "
            "that loses stiffness (whole elements)\n"
        )
        writer = csv.DictWriter(
            fh, fieldnames=[*SUMMARY_COLUMNS, *zone_columns(ds), *weather_columns(ds), *traffic_columns(ds)]
        )
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})


def read_summary(
    path: str | os.PathLike, sealed: bool = True, settings: str | None = None
) -> list[dict[str, str]]:
    """The rows of a summary CSV written by :func:`write_summary` (or by the monitoring), checked
    against its digest line (``sealed``: a copy kept without its comments has none) and, with
    ``settings``, that its detection was made with the settings of that digest (the study's)."""
    rows = read_table(path, sealed=sealed)
    if settings is not None:
        found = table_settings(Path(path).read_text(encoding="utf-8"))
        if why := settings_mismatch(found, settings):
            raise CorruptFileError(path, why)
    return rows
