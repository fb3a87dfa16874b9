"""Every figure of a study in one table: its drawing, its caption, its title, where it shows.

The plan (which figures a study makes), the plotting job, the report's caption templates and
the first screen all read this table; a new figure is its drawing function and its row here
(``docs/architecture.md``).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vbishm.outputs import captions
from vbishm.outputs.plots import detectability, detection, monitoring

CAPTION_TEMPLATES = Path(".snakemake") / "vbishm" / "captions"
"""Where the report's caption templates are written, under the working directory."""


@dataclass(frozen=True)
class Figure:
    """One figure of a study, drawn from one file of it."""

    name: str
    """Its file name (``figures/<name>.png``) and its key in the report."""
    source: str
    """The file it is drawn from: ``detection`` (a plain study's detection file),
    ``detectability`` (a grid's map) or ``monitoring`` (the control chart)."""
    draw: Callable[..., Any]
    """``draw(ds, path, style)``: the figure from its source file's dataset."""
    caption: Callable[[Any], str]
    """``caption(ds)``: its caption in the report, from the same dataset."""
    title: str = ""
    """Its title on the report's first screen ('' for a figure not shown there)."""
    front: int | None = None
    """Its place on the first screen (None: not there)."""
    family: str | None = None
    """The feature family it needs (None: every study has what it shows)."""
    needs_damage: bool = True
    """Whether it needs a damaged state (a healthy-only study draws only those that do not)."""

    @property
    def template(self) -> str:
        """The report's caption template: it includes the caption the job writes."""
        return (
            f".. the {self.name} figure's caption, written with it (vbishm.outputs.figures)\n\n"
            f".. include:: {{{{ snakemake.output.{self.name}_caption }}}}\n"
        )


FIGURES: tuple[Figure, ...] = (
    Figure(
        "existence",
        "detection",
        detection.existence,
        captions.existence,
        "ARIMA (the paper's method): is there damage?",
        front=1,
        needs_damage=False,
    ),
    Figure(
        "location", "detection", detection.location, captions.location, "ARIMA: where? (the paper's rule)", 2
    ),
    Figure("severity", "detection", detection.severity, captions.severity, "ARIMA: how severe?", 3),
    Figure(
        "location_methods",
        "detection",
        detection.location_methods,
        captions.location_methods,
        family="deflection",
    ),
    Figure(
        "deflection_change",
        "detection",
        detection.deflection_change,
        captions.deflection_change,
        "Deflection family: the change it sees, and the template fitted to it",
        front=0,
        family="deflection",
    ),
    Figure("zones", "detection", detection.zones, captions.zones, family="deflection"),
    Figure(
        "pod",
        "detectability",
        detectability.pod,
        captions.grid_caption(
            "Probability of detection", "The fraction of a state's passages above the threshold"
        ),
        "Probability of detection",
        0,
    ),
    Figure(
        "auc_map",
        "detectability",
        detectability.auc_map,
        captions.grid_caption("AUC map", "ROC AUC of damaged against healthy test distances (0.5: chance)"),
        "AUC map",
        1,
    ),
    Figure(
        "location_map",
        "detectability",
        detectability.location_map,
        captions.grid_caption(
            "Location error, deflection family", "Error of the deflection template's location (m)"
        ),
        "Location error, deflection family",
        2,
        family="deflection",
    ),
    Figure(
        "location_map_arima",
        "detectability",
        detectability.location_map_arima,
        captions.grid_caption("Location error, robust ARIMA rule", "Error of the robust ARIMA location (m)"),
    ),
    Figure(
        "monitoring",
        "monitoring",
        monitoring.control_chart,
        monitoring.caption,
        "Monitoring: the control chart of the unknown records",
        needs_damage=False,
    ),
)
"""Every figure, in the order the report lists them."""
BY_NAME: dict[str, Figure] = {f.name: f for f in FIGURES}


def of_source(source: str) -> tuple[Figure, ...]:
    """The figures drawn from one kind of file (``detection``, ``detectability``, ``monitoring``)."""
    return tuple(f for f in FIGURES if f.source == source)


def front(names: list[str]) -> list[str]:
    """Of the figures ``names`` a study makes, those on its first screen, in their order."""
    shown = [BY_NAME[n] for n in names if BY_NAME[n].front is not None]
    return [f.name for f in sorted(shown, key=lambda f: f.front)]


def caption_template(name: str, folder: str | os.PathLike = CAPTION_TEMPLATES) -> str:
    """The absolute path of figure ``name``'s caption template for Snakemake's report, written
    from :attr:`Figure.template` under ``folder`` when it is missing or differs (every
    Snakemake process parses the workflow: each writes the same bytes, atomically)."""
    path = Path(folder, f"{name}.rst").resolve()
    text = BY_NAME[name].template
    if not path.is_file() or path.read_text() != text:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{os.getpid()}")
        tmp.write_text(text)
        os.replace(tmp, path)
    return str(path)
