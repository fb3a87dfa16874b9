"""Figures of what was simulated and fitted: a passage pair, and the order-selection table."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from vbishm.outputs.plots.style import DEFAULT_STYLE, Style, _figure, _save


def passage_overview(
    healthy,
    damaged,
    modes_x: np.ndarray,
    mode_shapes: np.ndarray,
    sensor: float,
    path: str | os.PathLike,
    style: Style = DEFAULT_STYLE,
) -> None:
    """Roughness, one acceleration record (healthy vs damaged, same seed) and mode shapes."""
    fig, axes = _figure(style, 3, 1, height_factor=2.0)
    ax = axes[0, 0]
    ax.plot(healthy.x_road.values, healthy.roughness.values * 1e3, lw=0.7)
    ax.axvspan(0, float(modes_x[-1]), color="0.9", label="bridge")
    ax.set_xlabel("road position (m, 0 = bridge entrance)")
    ax.set_ylabel("roughness (mm)")
    ax.legend(fontsize="small")
    ax = axes[1, 0]
    s = int(np.argmin(np.abs(healthy.sensor_x.values - sensor)))
    ax.plot(healthy.time.values, healthy.acceleration.values[s], lw=0.9, color="k", label="healthy")
    passage, study_seed = int(healthy.attrs.get("seed", 0)), healthy.attrs.get("observations.seed")
    title = f"Test passage {passage} (study seed {study_seed})"
    if damaged is not None:
        severity = float(damaged.attrs.get("severity", 0))
        label = f"{damaged.attrs.get('case')} at {severity:.0%}, same road and seed"
        trace = damaged.acceleration.values[s]
        ax.plot(damaged.time.values, trace, "--", lw=0.8, color="tab:red", label=label)
        n = min(trace.size, healthy.time.size)  # the damage's own effect, hard to see by eye above
        diff = trace[:n] - healthy.acceleration.values[s][:n]
        ax.plot(healthy.time.values[:n], diff, lw=0.7, color="tab:blue", label="damaged minus healthy")
        title += f": healthy (black) and {label} (red, dashed)"
    ax.set_xlabel("time since the front axle reached the bridge (s)")
    ax.set_ylabel(f"acceleration at x = {healthy.sensor_x.values[s]:g} m (m s$^{{-2}}$)")
    ax.legend(fontsize="small")
    ax = axes[2, 0]
    freqs = healthy.natural_frequency.values
    for m in range(mode_shapes.shape[1]):
        shape = mode_shapes[:, m] / np.abs(mode_shapes[:, m]).max()
        ax.plot(modes_x, shape, label=f"mode {m + 1}: {freqs[m]:.3f} Hz")
    for xs in healthy.sensor_x.values:
        ax.axvline(xs, color="0.7", lw=0.5)
    ax.set_xlabel("position on the span (m; grey: sensors)")
    ax.set_ylabel("mode shape (normalised)")
    ax.legend(fontsize="small")
    fig.suptitle(title, fontsize="small")
    _save(fig, path, style, healthy.attrs)


def order_selection(
    table: Sequence[Mapping[str, Any]],
    chosen: Sequence[int],
    sensor: float,
    path,
    style: Style = DEFAULT_STYLE,
):
    """Median AIC and BIC over the (p, q) grid for each d, the chosen order marked; blank cells say why."""
    ds = sorted({int(r["d"]) for r in table})
    ps = sorted({int(r["p"]) for r in table})
    qs = sorted({int(r["q"]) for r in table})
    fig, axes = _figure(style, len(ds), 2, height_factor=0.8 * len(ds))
    for i, d in enumerate(ds):
        for j, crit in enumerate(("aic", "bic")):
            grid = np.full((len(ps), len(qs)), np.nan)
            for r in table:
                if int(r["d"]) == d:
                    grid[ps.index(int(r["p"])), qs.index(int(r["q"]))] = float(r[f"median_{crit}"])
            ax = axes[i, j]
            im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis_r")
            ax.set_xticks(range(len(qs)), qs)
            ax.set_yticks(range(len(ps)), ps)
            ax.set_xlabel("q (MA order)")
            ax.set_ylabel("p (AR order)")
            best = np.unravel_index(np.nanargmin(grid), grid.shape) if np.isfinite(grid).any() else None
            if best is not None:
                ax.plot(best[1], best[0], "r*", ms=12, label="lowest")
            if int(chosen[1]) == d and chosen[0] in ps and chosen[2] in qs:
                ax.plot(
                    qs.index(chosen[2]),
                    ps.index(chosen[0]),
                    "wo",
                    mfc="none",
                    ms=12,
                    mew=2,
                    label="configured",
                )
            ax.set_title(f"median {crit.upper()}, d = {d}", fontsize="medium")
            fig.colorbar(im, ax=ax, label=f"median {crit.upper()} (lower is better)")
            _mark_blank(ax, table, d, ps, qs)
    axes[0, 0].legend(fontsize="x-small", loc="upper right")
    n = max(int(r["n_records"]) for r in table)
    title = f"ARIMA order: median over {n} healthy baseline record(s) at x = {sensor:g} m"
    fig.suptitle(title, fontsize="small")
    _save(fig, path, style)


def _mark_blank(ax, table: Sequence[Mapping[str, Any]], d: int, ps: list[int], qs: list[int]) -> None:
    """Say in each blank cell why it is blank: never fitted, or no record's fit converged."""
    fitted = {(int(r["p"]), int(r["q"])): int(r["n_converged"]) for r in table if int(r["d"]) == d}
    for i, p in enumerate(ps):
        for j, q in enumerate(qs):
            why = "not fitted" if (p, q) not in fitted else ("no fit\nconverged" if not fitted[p, q] else "")
            if why:
                ax.text(j, i, why, ha="center", va="center", fontsize="xx-small", color="0.3")
