"""What every figure shares: the style section, the figure and its saving with the study's metadata."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from vbishm.files.store import atomic_path
from vbishm.states import HEALTHY, damage_where, damaged_rows


@dataclass(frozen=True)
class Style:
    """The contract's ``plots`` section: styling only."""

    dpi: int = 200
    width: float = 6.5
    height: float = 4.0
    style: str = "default"

    @classmethod
    def from_config(cls, section: Mapping[str, Any] | None) -> Style:
        return cls(**dict(section or {}))


DEFAULT_STYLE = Style()
"""The ``plots`` section's defaults."""


def _figure(style: Style, nrows=1, ncols=1, height_factor=1.0, **kw):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.style.use(style.style)
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(style.width, style.height * height_factor), squeeze=False, **kw
    )
    return fig, axes


def png_metadata(attrs: Mapping[str, Any] | None) -> dict[str, str]:
    """What made a figure, as PNG text chunks: the code's identity and every upstream setting."""
    import json

    attrs = dict(attrs or {})
    settings = {
        k: v
        for k, v in attrs.items()
        if k.split(".")[0] in ("physics", "features", "observations", "detection")
    }
    return {
        "Software": f"vbishm {attrs.get('vbishm.version', '?')} (git {attrs.get('vbishm.git_commit', '?')})",
        "Source": str(attrs.get("vbishm.path", "")),
        "Comment": json.dumps(settings, default=lambda v: v.tolist() if hasattr(v, "tolist") else str(v)),
    }


def _save(
    fig,
    path: str | os.PathLike,
    style: Style,
    attrs: Mapping[str, Any] | None = None,
    layout: bool = True,
    crop: bool = False,
) -> None:
    """Save as PNG with what made it; ``crop``: cropped to what is drawn, so that a legend
    beside the axes is kept whole."""
    import matplotlib.pyplot as plt

    if layout:
        fig.tight_layout()
    tight = {"bbox_inches": "tight", "pad_inches": 0.05} if crop else {}
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=style.dpi, format="png", metadata=png_metadata(attrs), **tight)
    plt.close(fig)


def _protocol(ds) -> str:
    return (
        "in-sample reference (paper's protocol)"
        if ds.attrs["reference"] == "in_sample"
        else "held-out baseline"
    )


PALETTE = (
    "#1f77b4", "#d62728", "#2a8a2a", "#9467bd", "#8c564b", "#d4590b", "#0f7f8c", "#c2187f", "#6b6b00",
)  # fmt: skip
"""Nine qualitative colours, each at least 4:1 in contrast against white (WCAG 2 asks 3:1 of
graphics); black is the healthy state's. tab10's orange, pink, olive and cyan fall below 3:1."""


def _case_colours(cases: Sequence[str]) -> dict[str, Any]:
    return {c: PALETTE[i % len(PALETTE)] for i, c in enumerate(cases)}


def _severities(ds) -> list[float]:
    return sorted({float(ds.severity.values[k]) for k in damaged_rows(ds)})


def _damaged_cases(ds) -> list[str]:
    return [c for c in dict.fromkeys(str(v) for v in ds.case.values) if c != HEALTHY]


def _case_label(ds, k: int) -> str:
    return f"{ds.case.values[k]} ({damage_where(ds, k)})"


def _legend_beside(fig, axes):
    """One legend right of the panels, top-aligned with them, so that it never covers data and
    leaves no empty band (the saved image is cropped to what is drawn)."""
    handles: dict[str, Any] = {}
    for ax in axes.flat:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(lab, h)
    top = max(ax.get_position().y1 for ax in axes.flat)
    right = max(ax.get_position().x1 for ax in axes.flat)
    return fig.legend(
        list(handles.values()), list(handles), loc="upper left", bbox_to_anchor=(right + 0.01, top),
        fontsize="x-small", frameon=False,
    )  # fmt: skip


def whose(title: str, attrs: Mapping[str, Any]) -> str:
    """A figure's title, prefixed with the plug-in family whose detection it draws (its files'
    ``plugin.name``), as it is for a built-in family's."""
    return f"plug-in {attrs['plugin.name']}: {title}" if "plugin.name" in attrs else title


def _finish(fig, axes, title: str | None, path, style: Style, attrs, legend_title: str | None = None) -> None:
    """Title (none: the panels' own; a plug-in family's detection says whose it is), the legend
    beside the panels, and save cropped to both."""
    if title is not None:
        title = whose(title, attrs)
        fig.suptitle(title, fontsize="medium")
    fig.tight_layout()
    legend = _legend_beside(fig, axes)
    if legend_title is not None:
        legend.set_title(legend_title, prop={"size": "x-small"})
    _save(fig, path, style, attrs, layout=False, crop=True)
