"""The report's words: each figure's caption and the front page, written from the study's own numbers.

Snakemake's report shows ``workflow/report/workflow.rst`` on its first screen and each figure
with its caption; both only include the reStructuredText files written here, after the
study ran, so that what a reader sees states this study's threshold, passages and results.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from vbishm.detection.mahalanobis import THRESHOLD_NAMES
from vbishm.outputs.verdict import name
from vbishm.states import damage_where, damaged_rows, existence_sensor, healthy_row, sensor_nearest_damage


def _protocol(ds) -> str:
    if ds.attrs["reference"] == "in_sample":
        return "in-sample reference (the paper's protocol: the test passages are their own reference)"
    return "held-out baseline reference (passages not in the test set)"


def _threshold(ds, s: int) -> str:
    method = THRESHOLD_NAMES.get(str(ds.attrs["threshold_method"]), str(ds.attrs["threshold_method"]))
    level, value = float(ds.attrs["threshold_level"]), float(ds.threshold.values[s])
    return f"{method} threshold at level {level:g}, D² = {value:.4g}"


def _label(ds, k: int) -> str:
    return name(str(ds.case.values[k]), float(ds.severity.values[k]))


def _passages(ds) -> str:
    n_ref = int(np.max(ds.n_reference.values))
    return f"{ds.sizes['observation']} test passages per state; {_protocol(ds)}, {n_ref} passages"


def _metres(value: float) -> str:
    return "-" if not np.isfinite(value) else f"{value:.1f} m"


def features_of(ds) -> str:
    """Whose features a detection file's distances are: ``the ARIMA coefficients``, or a plug-in
    family's (its detection files name it, ``plugin.name``)."""
    name = ds.attrs.get("plugin.name")
    return "the ARIMA coefficients" if name is None else f"the plug-in family {name}'s features"


def existence(ds) -> str:
    s, h = existence_sensor(ds), healthy_row(ds)
    rates = "; ".join(
        f"{_label(ds, k)}: {float(ds.detection_rate.values[k, s]):.0%}" for k in damaged_rows(ds)
    )
    level = float(ds.attrs["threshold_level"])
    return (
        f"**Is there damage?** Squared Mahalanobis distance D² of {features_of(ds)} of every "
        f"test passage at the sensor at x = {ds.sensor_x.values[s]:g} m, one point per passage (they are "
        f"independent), one panel per severity; the red line is the {_threshold(ds, s)}. "
        f"{_passages(ds)}. Passages above the line: {rates}. Healthy test passages above it "
        f"(false alarms): {float(ds.detection_rate.values[h, s]):.0%}, against {1 - level:.0%} nominal."
    )


def location(ds) -> str:
    h = healthy_row(ds)
    outliers = [
        f"{x:g} m"
        for x, n in zip(ds.sensor_x.values, ds.arima_outlier_passages.values[h], strict=True)
        if n > 0
    ]
    found = "; ".join(
        f"{_label(ds, k)} at {damage_where(ds, k, ',')}: "
        f"{_metres(float(ds.estimated_location.values[k]))} "
        f"(error {_metres(float(ds.location_error.values[k]))})"
        for k in damaged_rows(ds)
    )
    return (
        "**Where is it? (the paper's rule)** Damage index, the sum of D² over a state's "
        f"{ds.sizes['observation']} test passages, at each of the {ds.sizes['sensor']} sensors; vertical "
        f"lines are the true centres, and the estimate is the sensor with the largest index: {found}. "
        + (
            f"Red crosses mark sensors where one healthy passage carries over half the healthy index "
            f"(an outlier fit, not a finding): {', '.join(outliers)}."
            if outliers
            else "No sensor's healthy index is carried by a single passage."
        )
    )


def _first_place(ds, k: int) -> str:
    """State ``k``'s first zone centre (``25 m``), or its bearing where it has no zone."""
    centres = str(ds.damage_centres.values[k])
    return f"{float(centres.split(',')[0]):g} m" if centres else damage_where(ds, k)


def severity(ds) -> str:
    x, e = ds.sensor_x.values, existence_sensor(ds)
    first = {}  # each case's first state: its centres, and rho over all its severities
    for k in damaged_rows(ds):
        first.setdefault(str(ds.case.values[k]), k)
    parts = []
    for case, k in first.items():
        s = sensor_nearest_damage(ds, k)  # the sensor the figure draws
        rho = float(ds.severity_spearman.values[k, s])
        rho_e = float(ds.severity_spearman.values[k, e])
        parts.append(
            f"{case} ({_first_place(ds, k)}): nearest sensor {x[s]:g} m, rho {rho:.2f}; "
            f"existence sensor rho {rho_e:.2f}"
        )
    return (
        "**How severe?** Damage index against severity for each case, at the sensor nearest its "
        "damage (solid; of two equally near sensors the lower position) and at the existence sensor "
        f"(dotted), with the healthy test set at severity 0. Spearman's rho of index against severity "
        f"(+1: rises monotonically): {'; '.join(parts)}. {_passages(ds)}."
    )


def location_methods(ds) -> str:
    rows = []
    for k in damaged_rows(ds):
        cells = [
            f"{name} {_metres(float(ds[var].values[k]))}"
            for var, name in (
                ("location_arima_sum_m", "ARIMA sum"),
                ("location_arima_robust_m", "ARIMA robust"),
                ("location_deflection_m", "deflection"),
            )
            if var in ds
        ]
        rows.append(f"{_label(ds, k)} (true {damage_where(ds, k, ',')}): {', '.join(cells)}")
    return (
        "**Where is it, by every method.** The paper's rule (largest summed D²), the robust ARIMA rule "
        "(each sensor's median D² over its healthy median) and the quasi-static deflection template "
        f"(Maxwell-Betti), pooled over {ds.sizes['observation']} passages (large markers) and per "
        f"passage (dots): {'; '.join(rows)}."
    )


def deflection_change(ds) -> str:
    # a location is given where the state's mean change establishes damage
    located = [_label(ds, k) for k in damaged_rows(ds) if np.isfinite(ds.location_deflection_m.values[k])]
    return (
        "**The deflection family.** Mean change of the quasi-static deflection from the healthy "
        "baseline per sensor (left) against where the axles' centre of load is on the deck (the "
        "records' own axis is the front axle's position); the dotted line is the true centre, near "
        "which the change peaks, a metre or two off it with the axles' spacing and the low-pass; "
        "and the model fitted to it "
        "(right): each zone found, its template scaled by its extent, for the state with the most "
        "zones found. Damage is established where the state's mean change exceeds its own "
        "threshold (the study's level of 2,000 synthetic null draws for a mean of that many "
        f"passages) for: {', '.join(located) or 'no state'}."
    )


def zones(ds) -> str:
    from vbishm.detection.dataset.summary import not_located

    rows = []
    for k in damaged_rows(ds):
        n = int(ds.zones_deflection.values[k])
        found = (
            ", ".join(f"{c:.2f} m" for c in ds.zone_centre_deflection_m.values[k, :n])
            if n
            else f"not located ({not_located(ds, k)})"
        )
        rows.append(f"{_label(ds, k)} (true {damage_where(ds, k, ',')}): {found}")
    return (
        "**How many zones, and how sure.** The deflection family's zones per state (up to "
        f"{int(ds.attrs.get('deflection.zones.max', 3))}, a further zone only where noise alone would add "
        f"one with probability below {float(ds.attrs.get('deflection.zones.false_zone_rate', 0.05)):g}), "
        f"each centre with its {float(ds.attrs.get('deflection.zones.confidence', 0.95)):.0%} bootstrap "
        f"interval, against the true zones (grey): {'; '.join(rows)}."
    )


def grid_caption(name: str, what: str) -> Callable[[Any], str]:
    """A grid figure's caption: ``name``, ``what`` it shows, over which cells and passages."""

    def caption(ds) -> str:
        s = existence_sensor(ds)
        return (
            f"**{name}.** {what}, over {ds.sizes['cell']} grid cells ({', '.join(map(str, ds.cell.values))}) "
            f"and every damage case and severity, at the sensor at x = {ds.sensor_x.values[s]:g} m; "
            f"{int(ds.attrs['observations.test'])} test passages per state, threshold level "
            f"{float(ds.attrs['threshold_level']):g} ({ds.attrs['threshold_method']})."
            + (f" Of {features_of(ds)}, by the same rules." if "plugin.name" in ds.attrs else "")
        )

    return caption


def true_centres(ds) -> dict[str, str]:
    """Each damaged state's true zone centres (m), by the state's name as the verdict writes it."""
    return {
        _label(ds, k): str(ds.damage_centres.values[k]).replace(",", ", ")
        for k in damaged_rows(ds)
        if str(ds.damage_centres.values[k])
    }


def describe(ds, n_baseline: int) -> str:
    """A few lines on what was studied, from the detection file's attributes."""
    a = ds.attrs
    vehicle = str(a.get("physics.vehicle.model", "vehicle")).replace("_", "-").capitalize()
    speed, span = float(a.get("physics.vehicle.speed", np.nan)), float(a.get("physics.bridge.span", np.nan))
    order = tuple(int(v) for v in a["features.arima.order"])
    sensors = ", ".join(f"{x:g}" for x in ds.sensor_x.values)
    cases = {str(ds.case.values[k]): damage_where(ds, k, ",") for k in damaged_rows(ds)}
    severities = sorted({float(ds.severity.values[k]) for k in damaged_rows(ds)})
    states = ", ".join(f"{c} at {x}" for c, x in cases.items())
    states += " at severities " + ", ".join(f"{v:.0%}" for v in severities)
    return (
        f"{vehicle} at {speed:g} m/s, {span:g} m span, sensors at {sensors} m; {states}; "
        f"{n_baseline} baseline and {ds.sizes['observation']} test passages per state; ARIMA{order}, "
        f"{_protocol(ds).split(' (')[0]}; table at x = {float(a['existence_sensor']):g} m, "
        f"{_threshold(ds, existence_sensor(ds))}."
    )


def describe_measured(ds, counts: Mapping[str, Any], monitoring: Sequence[Mapping[str, str]] | None) -> str:
    """What a measured study holds (records by role, exclusions) and, with unknown records, the
    monitoring verdict of each family and sensor."""
    a = ds.attrs
    sensors = ", ".join(f"{x:g}" for x in ds.sensor_x.values)
    order = tuple(int(v) for v in a["features.arima.order"])
    damaged = ", ".join(str(ds.state_label.values[k]) for k in damaged_rows(ds)) or "no damaged state"
    text = (
        f"Measured records of {counts['manifest']}: {counts['baseline']} healthy baseline, {counts['test']} "
        f"test ({damaged}), {counts['unknown']} unknown (monitored); {counts['excluded']} excluded by "
        f"measured.select. Sensors at {sensors} m; ARIMA{order}, held-out baseline; table at x = "
        f"{float(a['existence_sensor']):g} m, {_threshold(ds, existence_sensor(ds))}."
    )
    if monitoring:
        from vbishm.detection.dataset.monitoring import chart_name

        def charts(prefix: str) -> list[str]:
            return [
                chart_name(r["family"], r["sensor_x"]) for r in monitoring if r["verdict"].startswith(prefix)
            ]

        alarms, beyond = charts("ALARM"), charts("no alarm yet")
        text += " Monitoring: " + (f"ALARM ({', '.join(alarms)})" if alarms else "no alarm")
        text += f"; exceedances beyond noise, no alarm yet ({', '.join(beyond)})." if beyond else "."
    return text


def describe_grid(ds, n_baseline: int) -> str:
    """What a grid (detectability) study varied, from its detectability file."""
    cells = ", ".join(str(c) for c in ds.cell.values)
    return (
        f"A detectability map over {ds.sizes['cell']} grid cells ({cells}) and {ds.sizes['state']} states; "
        f"{n_baseline} healthy baseline and {int(ds.attrs['observations.test'])} test passages per state "
        f"and cell; ARIMA{tuple(int(v) for v in ds.attrs['features.arima.order'])} features; "
        f"{_protocol(ds)}; threshold level {float(ds.attrs['threshold_level']):g} "
        f"({ds.attrs['threshold_method']}) at x = {float(ds.attrs['existence_sensor']):g} m."
    )
