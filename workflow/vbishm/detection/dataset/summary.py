"""A detection dataset's summary: one row per state, in ``summary.csv``, and read back."""

from __future__ import annotations

import csv
import json
import os
from typing import Any

import numpy as np

from vbishm.detection.dataset.columns import (
    ARIMA_ANSWER,
    ARIMA_MORE,
    BY_CLASS,
    DEFLECTION_ANSWER,
    DEFLECTION_MORE,
    LOCATED,
    PER_STATE,
    STATE_COLUMNS,
    bearing_columns,
    located_columns,
    traffic_columns,
    weather_columns,
    zone_columns,
)
from vbishm.files.identity import SETTINGS_KEY, dataset_settings, settings_mismatch
from vbishm.files.store import CorruptFileError
from vbishm.files.text import read_table_and_about, table_about, writing_table
from vbishm.states import existence_sensor, healthy_row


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
    """Why the deflection family gives state k no zone ("" where it gives one).

    Parameters
    ----------
    ds : object
        A detection dataset (:func:`vbishm.files.detection_file.detection_dataset`).
    k : int
        State index.
    """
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
    simulation (docs/findings.md measures how often the intervals cover the truth end to end).

    Parameters
    ----------
    ds : object
        A detection dataset (:func:`vbishm.files.detection_file.detection_dataset`).
    """
    one_road = ds.attrs.get("physics.roughness.per_passage")
    said = ONE_ROAD_LEFT_OUT if one_road is not None and not int(one_road) else OTHER_LEFT_OUT
    u = float(ds.attrs.get("detection.zones.model_error", 0.0))
    return said + (MODEL_TERM.format(u=u) if u > 0 else "")


def summary_rows(ds) -> list[dict[str, Any]]:
    """One row per state at the existence sensor (plus its best sensor by AUC).

    Parameters
    ----------
    ds : object
        A detection dataset (:func:`vbishm.files.detection_file.detection_dataset`).
    """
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
                **({c: _cell(ds[v].values[k]) for v, c in LOCATED.items()} if located_columns(ds) else {}),
                **{c: _cell(ds[c].values[k]) for c in bearing_columns(ds)},
            }
        )
    return rows


def _cell(value) -> Any:
    """A bearing's or a locator's column value: its words, a count or flag (0/1), or its number."""
    if isinstance(value, str):
        return str(value)
    return int(value) if isinstance(value, bool | int | np.bool_ | np.integer) else float(value)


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
    failed fits and notes, the settings (and their digest, which its readers check), who made it.

    Parameters
    ----------
    ds : object
        A detection dataset (:func:`vbishm.files.detection_file.detection_dataset`).
    """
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
    its zones), then the rest of each family, the weather's and the fleet's columns.

    Parameters
    ----------
    ds : object
        A detection dataset (:func:`vbishm.files.detection_file.detection_dataset`).
    """
    return [
        *STATE_COLUMNS,
        *bearing_columns(ds),
        *located_columns(ds),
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
    sidecar summary.json (:func:`summary_about`).

    Parameters
    ----------
    ds : object
        A detection dataset (:func:`vbishm.files.detection_file.detection_dataset`).
    path : str | os.PathLike
        Where summary.csv is written (its sidecar summary.json beside it).
    """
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
    ``settings``, that its detection was made with the settings of that digest (the study's).

    Parameters
    ----------
    path : str | os.PathLike
        A summary CSV.
    sealed : bool
        Check it against its sidecar's digest (a copy under docs/ has none).
    settings : str or None
        The study's detection settings digest to check against (``None``: not checked).
    """
    rows, about = read_table_and_about(path, sealed=sealed)
    if settings is not None:
        found = (about if sealed else table_about(path)).get(SETTINGS_KEY)
        if why := settings_mismatch(found, settings):
            raise CorruptFileError(path, why)
    return rows
