"""What a study's plan makes besides its passages: its figures, per-cell and in-sample outputs.

A part of :class:`vbishm.study.plan.Plan`, kept apart so that each module stays one reading.
"""

from __future__ import annotations

from vbishm.outputs import figures
from vbishm.states import HEALTHY, severity_label
from vbishm.study.layout import PASSAGE, Key, passage_label


class PlanOutputs:
    """The outputs of :class:`vbishm.study.plan.Plan` (a base class of it: it reads the plan's
    ``config``, ``cells`` and passage methods)."""

    @property
    def detection_figures(self) -> list[str]:
        """The figures of the study's detection (or detectability) file."""
        if self.grid:
            return [f.name for f in figures.of_source("detectability")]
        return [
            f.name
            for f in figures.of_source("detection")
            if (f.family is None or self.computes(f.family)) and (self.damaged or not f.needs_damage)
        ]

    @property
    def figures(self) -> list[str]:
        """Every figure of the study; the passage overview shows a simulation (none measured)."""
        names = [*self.detection_figures, *([] if self.measured else ["passage_overview"]), "order_selection"]
        return [self.path(f"figures/{name}.png") for name in names]

    @property
    def captions(self) -> list[str]:
        """Every detection figure's caption (``figures/<name>.rst``, written with the figure):
        targets of the default run, so that one moved aside (by the scrub) is made again."""
        folders = ["figures", *(["figures/in_sample"] if self.in_sample_outputs else [])]
        return [self.path(f"{folder}/{name}.rst") for folder in folders for name in self.detection_figures]

    @property
    def front_figures(self) -> list[str]:
        """The figures on the report's first screen, in the table's order (the deflection
        family's first: the method that works)."""
        return figures.front(self.detection_figures)

    @property
    def monitoring(self) -> list[str]:
        """The monitoring outputs (the control chart of the monitored records), if any."""
        if not self.monitored_keys():
            return []
        return [self.path(f) for f in ("monitoring.nc", "monitoring.csv", "figures/monitoring.png")]

    @property
    def plugin_figures(self) -> list[str]:
        """The figures of a plug-in family's detection file: the built-in ones every family's
        distances give (existence, location, severity), none of a built-in family's own."""
        return [f for f in self.detection_figures if figures.BY_NAME[f].family is None]

    @property
    def plugin_outputs(self) -> list[str]:
        """Each plug-in family's detection file and summary (a grid's: its detectability map,
        and each cell's pair), its figures (``plugins/<name>/``), and its control chart where
        the study monitors records."""
        names = ["detectability.nc"] if self.grid else ["detection.nc", "summary.csv"]
        names += [*(f"figures/{n}.png" for n in self.plugin_figures), "report.rst"]
        if self.monitored_keys():
            names += ["monitoring.nc", "monitoring.csv", "figures/monitoring.png"]
        cells = [f"cells/{c}/" for c in self.cells] if self.grid else []
        return [
            *(self.path(f"plugins/{f.name}/{n}") for f in self.plugin_families for n in names),
            *(
                self.path(f"{c}plugins/{f.name}/{n}")
                for f in self.plugin_families
                for c in cells
                for n in ("detection.nc", "summary.csv")
            ),
        ]

    def plugin_aggregate(self, name: str) -> str:
        """What a plug-in family's figures and report section are drawn from: its detection
        file, or in a grid study its detectability map."""
        return self.path(f"plugins/{name}/{'detectability.nc' if self.grid else 'detection.nc'}")

    @property
    def cell_outputs(self) -> list[str]:
        """A grid study's per-cell detection files and summaries (none without a grid)."""
        if not self.grid:
            return []
        return [
            self.path(f"cells/{c}/{name}") for c in self.cells for name in ("detection.nc", "summary.csv")
        ]

    @property
    def in_sample(self) -> bool:
        """The paper's in-sample protocol beside the held-out one (plain studies only)."""
        return bool(self.config["detection"]["also_in_sample"]) and not self.grid

    @property
    def in_sample_outputs(self) -> list[str]:
        if not self.in_sample:
            return []
        figures = [f"figures/in_sample/{name}.png" for name in self.detection_figures]
        return [self.path(f) for f in ("in_sample/detection.nc", "in_sample/summary.csv", *figures)]

    def overview_passages(self) -> dict[str, str | list[str]]:
        """The passage overview's inputs: test passage 0, healthy and of the first case at its
        highest severity (none where the study has no damage case)."""
        cell, first = self.overview_cell, passage_label(0)
        healthy = Key(HEALTHY, "0", "test", first)
        cases, severities = self.config["damage"]["cases"], self.config["damage"]["severities"]
        if not (cases and severities):
            return {"healthy": self.files(PASSAGE, [healthy], cell)[0], "damaged": []}
        damaged = Key(next(iter(cases)), severity_label(severities[-1]), "test", first)
        return dict(zip(("healthy", "damaged"), self.files(PASSAGE, [healthy, damaged], cell), strict=True))
