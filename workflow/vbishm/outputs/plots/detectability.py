"""Figures of a grid study's detectability map: probability of detection, AUC and location by cell."""

from __future__ import annotations

import os

import numpy as np

from vbishm.outputs.plots.style import (
    DEFAULT_STYLE,
    Style,
    _case_colours,
    _damaged_cases,
    _figure,
    _save,
    whose,
)
from vbishm.states import existence_sensor, healthy_row


def _cell_labels(ds) -> list[str]:
    return [str(c) for c in ds.cell.values]


def pod(ds, path: str | os.PathLike, style: Style = DEFAULT_STYLE) -> None:
    """Probability of detection vs severity per damage case (length), one panel per grid cell."""
    s = existence_sensor(ds)
    cells = _cell_labels(ds)
    ncols = min(3, len(cells))
    nrows = int(np.ceil(len(cells) / ncols))
    fig, axes = _figure(style, nrows, ncols, height_factor=max(1.0, 0.8 * nrows), sharey=True)
    cases = _damaged_cases(ds)
    colours = _case_colours(cases)
    rate = ds.detection_rate.values  # (cell, state, sensor)
    for i, cell in enumerate(cells):
        ax = axes.flat[i]
        fa = float(rate[i, healthy_row(ds), s])
        for case in cases:
            idx = [k for k in range(ds.sizes["state"]) if str(ds.case.values[k]) == case]
            sev = [0.0] + [float(ds.severity.values[k]) * 100 for k in idx]
            length = float(ds.damage_length.values[idx[0]])
            ax.plot(
                sev,
                [fa] + [float(rate[i, k, s]) for k in idx],
                "o-",
                color=colours[case],
                label=f"{case}: {length:g} m",
            )
        ax.axhline(
            1 - float(ds.attrs["threshold_level"]), color="0.5", lw=0.8, ls=":", label="nominal false alarm"
        )
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(cell.replace(",", ", "), fontsize="small")
        ax.set_xlabel("severity (% of EI lost)")
    for ax in axes.flat[len(cells) :]:
        ax.set_visible(False)
    for ax in axes[:, 0]:
        ax.set_ylabel("probability of detection (-)")
    axes.flat[0].legend(fontsize="x-small")
    fig.suptitle(
        whose(f"Detection at x = {ds.sensor_x.values[s]:g} m (severity 0: false alarms)", ds.attrs),
        fontsize="medium",
    )
    _save(fig, path, style, ds.attrs)


def _cell_map(ds, values: np.ndarray, fmt: str, colour_range, cmap: str, label: str, title: str, path, style):
    """A (cell x severity) map per damage case, each cell's value written in it."""
    cases = _damaged_cases(ds)
    fig, axes = _figure(style, 1, max(1, len(cases)), sharey=True)
    cells = _cell_labels(ds)
    vmin, vmax = colour_range
    for ax, case in zip(axes[0], cases, strict=False):
        idx = [k for k in range(ds.sizes["state"]) if str(ds.case.values[k]) == case]
        grid = values[:, idx]
        im = ax.imshow(grid, origin="lower", aspect="auto", vmin=vmin, vmax=vmax, cmap=cmap)
        for (r, c), v in np.ndenumerate(grid):
            red, green, blue, _ = im.cmap(im.norm(v)) if np.isfinite(v) else (0, 0, 0, 1)
            dark = 0.299 * red + 0.587 * green + 0.114 * blue < 0.5  # white text on dark cells
            text = fmt.format(v) if np.isfinite(v) else "-"
            ax.text(c, r, text, ha="center", va="center", fontsize="x-small", color="w" if dark else "k")
        ax.set_xticks(range(len(idx)), [f"{float(ds.severity.values[k]):.0%}" for k in idx])
        ax.set_yticks(range(len(cells)), [c.replace(",", "\n") for c in cells], fontsize="x-small")
        ax.set_title(f"{case}: {float(ds.damage_length.values[idx[0]]):g} m", fontsize="medium")
        ax.set_xlabel("severity")
    fig.colorbar(im, ax=axes[0, -1], label=label)
    fig.suptitle(whose(title, ds.attrs), fontsize="medium")
    _save(fig, path, style, ds.attrs)


def auc_map(ds, path: str | os.PathLike, style: Style = DEFAULT_STYLE) -> None:
    """ROC AUC at the existence sensor over grid cell x severity, one panel per damage case."""
    s = existence_sensor(ds)
    x = ds.sensor_x.values[s]
    title = f"AUC of damaged vs healthy test passages at x = {x:g} m"
    _cell_map(
        ds,
        ds.auc.values[:, :, s],
        "{:.2f}",
        (0.5, 1.0),
        "magma",
        "ROC AUC (0.5 = chance)",
        title,
        path,
        style,
    )


def _location_map(ds, name: str, label: str, path, style: Style) -> None:
    title = f"Location error (m), {label}; '-': no estimate"
    values = ds[name].values if name in ds else np.full(ds.auc.shape[:2], np.nan)
    _cell_map(ds, values, "{:.1f}", (0.0, 10.0), "viridis_r", "location error (m)", title, path, style)


def location_map(ds, path: str | os.PathLike, style: Style = DEFAULT_STYLE) -> None:
    """Location error of the deflection family over grid cell x severity, one panel per damage case."""
    _location_map(ds, "location_error_deflection_m", "quasi-static deflection", path, style)


def location_map_arima(ds, path: str | os.PathLike, style: Style = DEFAULT_STYLE) -> None:
    """Location error of the robust ARIMA rule over grid cell x severity, one panel per damage case."""
    # a plug-in family's map holds its own location by the same rule
    label = "robust rule" if "plugin.name" in ds.attrs else "robust ARIMA"
    _location_map(ds, "location_error_arima_robust_m", label, path, style)
