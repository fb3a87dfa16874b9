"""The monitoring view: each ``unknown`` record's distance from the healthy reference, in order.

A control chart per sensor (and for the deflection family): the record's D^2
against the same threshold detection uses, at level ``detection.threshold.level``.
On a healthy bridge a record exceeds it with probability 1 - level, so over n
records about n (1 - level) exceedances are noise. An *alarm* is raised by a
run rule that noise rarely meets: at least ``exceedances`` of the last
``window`` records above the threshold. Its false-alarm probability per
window, for independent healthy records, is the binomial tail
:func:`alarm_probability`; the chart's summary states it beside each count.

References
----------
.. [1] Western Electric Company, *Statistical Quality Control Handbook*, 1956: run rules.
.. [2] D. C. Montgomery, *Introduction to Statistical Quality Control*, 6th ed., Wiley,
   2009.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from vbishm import streams
from vbishm.detection.dataset.alarms import AlarmRule, alarm_probability, alarms, first
from vbishm.detection.distributions import binom_tail


@dataclass(frozen=True, eq=False)
class Chart:
    """One feature family's control chart: ``statistic`` (record, sensor) against ``threshold``
    (sensor); a family with one statistic per record (deflection) has one "sensor"."""

    statistic: np.ndarray
    threshold: np.ndarray
    level: float
    rule: AlarmRule

    @property
    def exceeds(self) -> np.ndarray:
        return np.nan_to_num(self.statistic, nan=-np.inf) > self.threshold

    @property
    def alarm(self) -> np.ndarray:
        return alarms(self.exceeds, self.rule)

    def summary(self) -> list[dict[str, Any]]:
        """Per sensor: records charted, exceedances, how many noise gives, and the first of each."""
        exceeds, alarm = self.exceeds, self.alarm
        p = 1 - self.level
        rows = []
        for s in range(self.statistic.shape[1]):
            n = int(np.isfinite(self.statistic[:, s]).sum())
            k = int(exceeds[:, s].sum())
            rows.append(
                {
                    "records": n,
                    "exceedances": k,
                    "expected_by_noise": n * p,
                    # P(at least k of n healthy records exceed): small when the exceedances are not noise
                    "noise_p_value": binom_tail(k - 1, n, p) if n else float("nan"),
                    "first_exceedance": int(first(exceeds[:, s : s + 1])[0]),
                    "first_alarm": int(first(alarm[:, s : s + 1])[0]),
                    "alarm_probability_per_window": alarm_probability(p, self.rule),
                }
            )
        return rows


def arima_chart(
    baseline, baseline_ok, unknown, unknown_ok, settings, rule: AlarmRule, distances=None
) -> Chart:
    """D^2 of each unknown record's coefficients (record, sensor, term) from the healthy
    baseline, with detection's own standardisation, covariance and threshold
    (:func:`vbishm.detection.detect`), always against the baseline: monitoring records
    cannot be their own reference. ``distances``: detection's compensated distance
    (:func:`vbishm.detection.arima.compensation.for_matrices`), the plain one by default.

    Parameters
    ----------
    baseline : object
        Baseline coefficients (passage, sensor, term).
    baseline_ok : object
        Which baseline fits converged with finite coefficients (passage, sensor).
    unknown : object
        Unknown records' coefficients (record, sensor, term).
    unknown_ok : object
        Which unknown records' fits converged (record, sensor).
    settings : object
        The study's detection settings (``detection`` section, parsed).
    rule : AlarmRule
        The alarm run rule: ``exceedances`` of ``window`` records (:class:`AlarmRule`).
    distances : object
        Detection's compensated distance (``None``: the plain one).
    """
    from vbishm.detection.mahalanobis import detect

    res = detect(
        unknown[None],
        unknown_ok[None],
        baseline,
        baseline_ok,
        replace(settings, reference="baseline"),
        0,
        distances,
    )
    return Chart(res.mahalanobis_sq[0], res.threshold, settings.level, rule)


def deflection_chart(dm, unknown: np.ndarray, level: float, seed: int, rule: AlarmRule) -> Chart:
    """The deflection family's statistic of each unknown record (record, sensor, position)
    against its existence threshold, drawn as detection draws it (same seed, same baseline).

    Parameters
    ----------
    dm : object
        The deflection family's matrices of a study (:class:`~vbishm.detection.inputs.DeflectionMatrices`).
    unknown : ndarray
        Unknown records' deflections (record, sensor, position), m.
    level : float
        Confidence level of the threshold (1 - false-alarm rate), e.g. 0.95.
    seed : int
        The study seed (the threshold's Monte Carlo stream, as detection draws it).
    rule : AlarmRule
        The alarm run rule: ``exceedances`` of ``window`` records (:class:`AlarmRule`).
    """
    from vbishm.detection.deflection import fit as dfl

    rng = np.random.default_rng(streams.deflection_null(seed))
    r = dfl.assess(
        unknown[None], dm.baseline, dm.sensor_x, dm.positions, dm.vehicle, dm.girder, level, 0, rng,
        dm.cutoff_per_m, dm.nuisance,
    )  # fmt: skip
    return Chart(r.passages.statistic[0][:, None], np.array([r.threshold]), level, rule)


SUMMARY_COLUMNS = (
    "family",
    "sensor_x",
    "records",
    "exceedances",
    "expected_by_noise",
    "noise_p_value",
    "first_exceedance",
    "first_exceedance_order",
    "first_alarm",
    "first_alarm_order",
    "alarm_probability_per_window",
    "verdict",
)


def chart_name(family: str, sensor_x: float) -> str:
    """How a chart is named in the summary's readers (headline, report page, caption).

    Parameters
    ----------
    family : str
        A feature family's name (``arima``, ``deflection`` or a plug-in's).
    sensor_x : float
        The chart's sensor, m from the first support.
    """
    if family == "deflection":
        return "deflection family (all sensors)"
    return f"{'ARIMA' if family == 'arima' else f'plug-in {family}'} D² at x = {float(sensor_x):g} m"


SURPRISE = 1e-3
"""A count of exceedances that noise gives with probability below this is said to be beyond
noise, alarm rule met or not (too few records may not fill a window)."""


def verdict(row: dict[str, Any], rule: AlarmRule | None = None) -> str:
    """An alarm, exceedances beyond what noise gives, exceedances as noise gives, or none; and,
    where fewer records were charted than the ``rule`` needs to raise an alarm at all, that it
    could not have (a chart of 2 records under "3 of 5" says "no alarm" of nothing).

    Parameters
    ----------
    row : dict[str, Any]
        One row of the monitoring summary.
    rule : AlarmRule or None
        The alarm run rule (``None``: the default).
    """
    cannot = rule is not None and row["records"] < rule.exceedances
    if cannot:
        return (
            f"cannot alarm: {row['records']} record(s) charted, the rule needs at least "
            f"{rule.exceedances} (of the last {rule.window})"
            + (f"; {row['exceedances']} exceed the threshold" if row["exceedances"] else "")
        )
    if row["first_alarm"] >= 0:
        return f"ALARM from order {row['first_alarm_order']} (unknown record {row['first_alarm']})"
    if row["exceedances"] and row["noise_p_value"] < SURPRISE:
        return f"no alarm yet, but more exceedances than noise gives (P = {row['noise_p_value']:.2g})"
    if row["exceedances"]:
        return "no alarm: exceedances as many as noise gives"
    return "no alarm"


ONSET_COLUMNS = ("onset_record", "alarms_before_onset", "alarm_delay")
"""A simulated timeline's columns: the damage's first record, the records the run rule flagged
before it (false alarms), and the records from it to the first alarm at or after it (-1 none)."""


def summary_rows(
    charts: dict[str, tuple[Chart, Sequence[float]]], orders: Sequence[str], onset: int | None = None
) -> list[dict]:
    """One row per family and sensor; ``charts`` maps family -> (chart, sensor positions);
    ``onset``: a simulated timeline's first damaged record (its :data:`ONSET_COLUMNS` added).

    Parameters
    ----------
    charts : dict[str, tuple[Chart, Sequence[float]]]
        Family -> (chart, sensor positions in m).
    orders : Sequence[str]
        Each family's model order, as the summary names it.
    onset : int or None
        A simulated timeline's first damaged record (``None``: measured records).
    """
    rows = []
    for family, (chart, sensor_x) in charts.items():
        alarm = chart.alarm
        for s, (x, row) in enumerate(zip(sensor_x, chart.summary(), strict=True)):
            row = {"family": family, "sensor_x": float(x), **row}
            for key in ("first_exceedance", "first_alarm"):
                row[f"{key}_order"] = orders[row[key]] if row[key] >= 0 else ""
            row["verdict"] = verdict(row, chart.rule)
            if onset is not None:
                after = np.flatnonzero(alarm[onset:, s])
                row |= {
                    "onset_record": int(onset),
                    "alarms_before_onset": int(alarm[:onset, s].sum()),
                    "alarm_delay": int(after[0]) if after.size else -1,
                }
            rows.append(row)
    return rows


def dataset(charts: dict[str, tuple[Chart, Sequence[float]]], records: Sequence[dict[str, Any]], attrs=None):
    """The monitoring file: each family's statistic, threshold, exceedances and alarms per record.

    ``records`` are the unknown records' manifest rows (:meth:`Record.as_dict`), in order.

    Parameters
    ----------
    charts : dict[str, tuple[Chart, Sequence[float]]]
        Family -> (chart, sensor positions in m).
    records : Sequence[dict[str, Any]]
        The unknown records' manifest rows (:meth:`Record.as_dict`), in order.
    attrs : object
        Global attributes (provenance, settings).
    """
    import xarray as xr

    coords = {
        "record": (
            "record",
            [f"{i:03d}" for i in range(len(records))],
            {"long_name": "unknown record, in order"},
        ),
        "order": ("record", [str(r["order"]) for r in records], {"long_name": "the manifest's order (time)"}),
        "source_file": ("record", [str(r["path"]) for r in records]),
    }
    variables = {}
    rule = None
    for family, (chart, sensor_x) in charts.items():
        dim = f"sensor_{family}"
        coords[dim] = (dim, np.asarray(sensor_x, dtype=float), {"units": "m", "long_name": "sensor position"})
        dims = ("record", dim)
        what = {
            "arima": "squared Mahalanobis distance of the ARIMA coefficients",
            "deflection": "deflection statistic (template gain over the healthy scatter)",
        }.get(family, f"squared Mahalanobis distance of the plug-in family {family}'s features")
        variables[f"statistic_{family}"] = (dims, chart.statistic, {"units": "1", "long_name": what})
        variables[f"threshold_{family}"] = ((dim,), chart.threshold, {"units": "1", "long_name": "threshold"})
        variables[f"exceeds_{family}"] = (
            dims,
            chart.exceeds.astype("i1"),
            {"long_name": "above the threshold"},
        )
        variables[f"alarm_{family}"] = (dims, chart.alarm.astype("i1"), {"long_name": "run rule raised"})
        rule, level = chart.rule, chart.level
    ds = xr.Dataset(variables, coords=coords)
    if rule is not None:
        ds.attrs.update(
            {
                "threshold_level": level,
                "monitoring.window": rule.window,
                "monitoring.exceedances": rule.exceedances,
                "false_exceedance_probability": 1 - level,
                "alarm_probability_per_window": alarm_probability(1 - level, rule),
            }
        )
    ds.attrs.update(
        {"title": "vbishm monitoring of unknown records", "Conventions": "CF-1.8", **(attrs or {})}
    )
    return ds


def write_summary(rows: Sequence[dict[str, Any]], level: float, rule: AlarmRule, path) -> None:
    """monitoring.csv: one row per family and sensor; its sidecar (monitoring.json) says what is noise.

    Parameters
    ----------
    rows : Sequence[dict[str, Any]]
        The rows of :func:`summary_rows`.
    level : float
        Confidence level of the threshold (1 - false-alarm rate), e.g. 0.95.
    rule : AlarmRule
        The alarm run rule: ``exceedances`` of ``window`` records (:class:`AlarmRule`).
    path : object
        Where monitoring.csv is written (its sidecar beside it).
    """
    import csv

    from vbishm.files.text import writing_table

    p = 1 - level
    about = {
        "noise": f"a healthy record exceeds the threshold with probability {p:.3g} (level {level:g}): "
        "expected_by_noise of the records do; noise_p_value is P(at least this many)",
        "alarm": f"ALARM: at least {rule.exceedances} of the last {rule.window} records exceed; "
        f"for independent healthy records P = {alarm_probability(p, rule):.3g} per window",
        "index": "first_exceedance and first_alarm: index of the unknown record (in order); -1 none",
    }
    with writing_table(path, about) as fh:
        writer = csv.DictWriter(
            fh, fieldnames=[*SUMMARY_COLUMNS, *(k for k in ONSET_COLUMNS if rows and k in rows[0])]
        )
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})


def write_charts(
    charts: dict[str, tuple[Chart, Sequence[float]]],
    records: Sequence[dict[str, Any]],
    onset: dict[str, Any],
    attrs: dict[str, Any],
    level: float,
    rule: AlarmRule,
    paths: tuple[str, str],
) -> list[dict[str, Any]]:
    """Write a monitoring job's charts: the file (:func:`dataset`) and the table
    (:func:`write_summary`); returns the table's rows.

    Parameters
    ----------
    charts : dict
        Family -> (chart, sensor positions m).
    records : sequence of dict
        The monitored records, in order (their ``order`` and ``path``).
    onset : dict
        A simulated timeline's damage onset (``record``, ``state``, ``day``), or {}: marked on
        the chart.
    attrs : dict
        The file's attributes (the detection settings, the job's metadata).
    level : float
        The threshold's level.
    rule : AlarmRule
        The alarm run rule.
    paths : (str, str)
        The monitoring file's and the table's paths.
    """
    from vbishm.files.store import write_dataset

    rows = summary_rows(charts, [r["order"] for r in records], onset.get("record"))
    if onset:
        attrs = {
            **attrs,
            "onset_record": onset["record"],
            "onset_state": onset["state"],
            "onset_day": onset["day"],
        }
    write_dataset(dataset(charts, records, attrs), paths[0])
    write_summary(rows, level, rule, paths[1])
    return rows
