"""The columns of summary.csv, each family's answer first.

The zones', the weather's and the fleet's columns follow, and which of them
:mod:`vbishm.detection.dataset.summary` computes rather than copies.
"""

from __future__ import annotations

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
    """The zone columns of a detection dataset's summary (none without the deflection family).

    Parameters
    ----------
    ds : object
        A detection dataset (:func:`vbishm.files.detection_file.detection_dataset`).
    """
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
    """The weather columns of a detection dataset's summary (none at one temperature).

    Parameters
    ----------
    ds : object
        A detection dataset (:func:`vbishm.files.detection_file.detection_dataset`).
    """
    return list(WEATHER_COLUMNS) if "temperature" in ds or "auc_uncompensated" in ds else []


LOCATED = {
    "located_established": "located_established",
    "located_centre_m": "located_m",
    "located_centre_low_m": "located_low_m",
    "located_centre_high_m": "located_high_m",
    "located_severity": "located_severity",
    "located_severity_low": "located_severity_low",
    "located_severity_high": "located_severity_high",
    "located_note": "located_note",
}
"""A family locator's variables in detection.nc -> their summary.csv columns
(:mod:`vbishm.plugins.locators`): whether its zone is established, its centre with its interval
(m) and its severity (fraction of EI lost) with its interval, and why an established zone has
no centre ("" where it has one)."""


def located_columns(ds) -> list[str]:
    """A family locator's columns of a detection dataset's summary (none without a locator).

    Parameters
    ----------
    ds : object
        A detection dataset (:func:`vbishm.files.detection_file.detection_dataset`).
    """
    return list(LOCATED.values()) if "located_centre_m" in ds else []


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
    rates per vehicle class.

    Parameters
    ----------
    ds : object
        A detection dataset (:func:`vbishm.files.detection_file.detection_dataset`).
    """
    if "test_passages_by_class" not in ds:
        return []
    names = [str(c) for c in ds.vehicle_class.values]
    per_class = [f"{stem}_{c}" for var, stem in BY_CLASS.items() if var in ds for c in names]
    shared = ["several_vehicles"] if "test_passages_several_vehicles" in ds else []
    return [*TRAFFIC_COLUMNS, *shared, *per_class]


BEARING_FOUND = (
    "bearing_deflection",
    "bearing_or_zone_deflection",
    "bearing_agreement_deflection",
    "bearing_severity_deflection",
    "bearing_explained_deflection",
    "zone_explained_deflection",
)
"""The deflection family's bearing-or-zone columns (where the study asked it: every girder but
one simple span, or ``detection.zones.bearings``)."""


def bearing_columns(ds) -> list[str]:
    """The bearing columns of a detection dataset's summary: ``damage_bearing`` where a case
    damages a bearing (``seized bearing at support 0``), and :data:`BEARING_FOUND` where the
    deflection family asked whether a bearing explains a state (none otherwise).

    Parameters
    ----------
    ds : object
        A detection dataset (:func:`vbishm.files.detection_file.detection_dataset`).
    """
    found = list(BEARING_FOUND) if "bearing_deflection" in ds else []
    return (["damage_bearing"] if "damage_bearing" in ds else []) + found
