"""The monitoring view's figure and its caption, from the same numbers.

A control chart per sensor (and for the deflection family), with the threshold,
every exceedance, the run rule's alarms and the first of each marked.
"""

from __future__ import annotations

import os

import numpy as np

from vbishm.detection.dataset.monitoring import chart_name
from vbishm.outputs.plots.style import Style, _figure, _save


def _families(ds) -> list[tuple[str, int]]:
    """The file's (family, sensor) charts: ARIMA's and the deflection family's, or a plug-in's."""
    names = [str(v)[len("statistic_") :] for v in ds.data_vars if str(v).startswith("statistic_")]
    names.sort(key=lambda f: ("arima", "deflection").index(f) if f in ("arima", "deflection") else 2)
    return [(f, s) for f in names for s in range(ds[f"statistic_{f}"].shape[1])]


def control_chart(ds, path: str | os.PathLike, style: Style) -> None:
    """One panel per (family, sensor): statistic per record (log scale) against its threshold."""
    panels = _families(ds)
    fig, axes = _figure(style, len(panels), 1, height_factor=0.45 * len(panels) + 0.3, sharex=True)
    n = ds.sizes["record"]
    index = np.arange(n)
    for ax, (family, s) in zip(axes[:, 0], panels, strict=True):
        stat = ds[f"statistic_{family}"].values[:, s]
        thr = float(ds[f"threshold_{family}"].values[s])
        exceeds = ds[f"exceeds_{family}"].values[:, s].astype(bool)
        alarm = ds[f"alarm_{family}"].values[:, s].astype(bool)
        floor = np.nanmin(stat[stat > 0]) / 2 if np.any(stat > 0) else 1e-3
        shown = np.where(np.isfinite(stat), np.maximum(stat, floor), np.nan)
        ax.semilogy(index, shown, color="0.3", lw=0.8, marker="o", ms=2.5, label="record")
        ax.axhline(
            thr, color="tab:orange", ls="--", lw=1, label=f"threshold (level {ds.attrs['threshold_level']:g})"
        )
        ax.plot(index[exceeds], shown[exceeds], "o", color="tab:red", ms=4, label="exceeds (noise does too)")
        for i in np.flatnonzero(alarm):
            ax.axvspan(i - 0.5, i + 0.5, color="tab:red", alpha=0.15, lw=0)
        if exceeds.any():
            i = int(np.argmax(exceeds))
            ax.annotate("first exceedance", (i, shown[i]), xytext=(-6, 6), textcoords="offset points",
                        ha="right", fontsize="x-small", color="tab:red")  # fmt: skip
        if alarm.any():
            i = int(np.argmax(alarm))
            ax.axvline(i, color="tab:red", lw=1.5)
            ax.text(i, 0.95, " ALARM", transform=ax.get_xaxis_transform(), va="top", color="tab:red",
                    fontsize="small", fontweight="bold")  # fmt: skip
        if "onset_record" in ds.attrs:
            # a simulated timeline: where the damage begins
            ax.axvline(int(ds.attrs["onset_record"]) - 0.5, color="tab:blue", ls=":", lw=1.5)
        where = "all sensors" if family == "deflection" else f"x = {ds[f'sensor_{family}'].values[s]:g} m"
        ax.set_ylabel(f"{'deflection' if family == 'deflection' else 'D²'}\n{where}", fontsize="small")
    axes[0, 0].legend(fontsize="xx-small", loc="upper left", ncol=2)
    ticks = index[:: max(1, n // 8)]
    axes[-1, 0].set_xticks(
        ticks, [str(ds.order.values[i]) for i in ticks], rotation=30, ha="right", fontsize="x-small"
    )
    timeline = "onset_record" in ds.attrs
    axes[-1, 0].set_xlabel("test passage, in time order" if timeline else "unknown record (manifest order)")
    if timeline:
        axes[0, 0].text(int(ds.attrs["onset_record"]), 0.05, f" {ds.attrs['onset_state']} from day "
                        f"{float(ds.attrs['onset_day']):g}", transform=axes[0, 0].get_xaxis_transform(),
                        color="tab:blue", fontsize="x-small")  # fmt: skip
    axes[0, 0].set_title(
        f"{n} unknown records against the healthy baseline\nalarm (red band): "
        f"{ds.attrs['monitoring.exceedances']} of the last {ds.attrs['monitoring.window']} above; "
        f"noise: P = {ds.attrs['alarm_probability_per_window']:.2g} per window"
        + ("; too few records to alarm" if n < int(ds.attrs["monitoring.exceedances"]) else ""),
        fontsize="x-small",
    )
    _save(fig, path, style, ds.attrs)


def caption(ds) -> str:
    """What the chart says, in numbers: exceedances against noise's share, and the alarms."""
    p = float(ds.attrs["false_exceedance_probability"])
    n = ds.sizes["record"]
    parts = []
    for family, s in _families(ds):
        exceeds = ds[f"exceeds_{family}"].values[:, s].astype(bool)
        alarm = ds[f"alarm_{family}"].values[:, s].astype(bool)
        where = chart_name(family, ds[f"sensor_{family}"].values[s])
        needed = int(ds.attrs["monitoring.exceedances"])
        first = (
            f"first alarm at order {ds.order.values[int(np.argmax(alarm))]}"
            if alarm.any()
            else (f"cannot alarm: the rule needs at least {needed} records" if n < needed else "no alarm")
        )
        parts.append(
            f"{where}: {int(exceeds.sum())} of {n} records exceed ({n * p:.1f} expected from noise); {first}"
        )
    onset = (
        f" The damage ({ds.attrs['onset_state']}) begins at record {int(ds.attrs['onset_record'])} "
        f"(day {float(ds.attrs['onset_day']):g}, dotted line)."
        if "onset_record" in ds.attrs
        else ""
    )
    return (
        f"Control chart of {n} unknown records against the healthy baseline.{onset} A healthy record "
        f"exceeds the threshold with probability {p:.3g}, so isolated red points are noise; an alarm "
        f"(red band) needs "
        f"{ds.attrs['monitoring.exceedances']} of the last {ds.attrs['monitoring.window']} records above it. "
        + "; ".join(parts)
        + "."
    )
