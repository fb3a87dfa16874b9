"""What the detection and monitoring jobs of a study's plan read: each family's stores and files.

A part of :class:`vbishm.study.plan.Plan`, kept apart so that each module stays one reading.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from vbishm.states import HEALTHY
from vbishm.study.layout import NOMINAL, per_passage, per_state

if TYPE_CHECKING:
    from vbishm.features.families import FeatureFamily


class PlanInputs:
    """The job inputs of :class:`vbishm.study.plan.Plan` (a base class of it: it reads the
    plan's ``families``, stores and monitored records)."""

    def detection_inputs(self, cell: str) -> dict[str, list[str]]:
        """A cell's baseline and test stores of every family; detection groups the test
        passages by the state their attributes name, so no order is implied."""
        baseline, *tests = self.store_groups()
        files = {}
        for f in self.families:
            if f.plugin:
                continue  # each plug-in is detected by a job of its own (plugin_detection_inputs)
            files[f"{f.input_prefix}baseline"] = [self.store(per_state(f.folder), cell, baseline)]
            files[f"{f.input_prefix}test"] = [self.store(per_state(f.folder), cell, g) for g in tests]
        return files

    def plugin_detection_inputs(self, family: FeatureFamily, cell: str = NOMINAL) -> dict[str, list[str]]:
        """A plug-in family's baseline and test stores of a cell (a plain study's one, nominal)."""
        baseline, *tests = self.store_groups()
        return {
            "baseline": [self.store(per_state(family.folder), cell, baseline)],
            "test": [self.store(per_state(family.folder), cell, g) for g in tests],
        }

    def monitoring_inputs(self, plugin: FeatureFamily | None = None) -> dict[str, list[str]]:
        """The healthy baseline's stores and the monitored records' feature files, in order.

        Parameters
        ----------
        plugin : FeatureFamily, optional
            A plug-in family, whose chart is a job of its own (a broken plug-in leaves the
            built-in chart complete): its inputs as ``baseline`` and ``unknown``. None: the
            built-in families'.
        """
        unknown, baseline = self.monitored_keys(), (HEALTHY, "0", "baseline")
        files = {}
        for f in [plugin] if plugin else [f for f in self.families if not f.plugin]:
            prefix = "" if plugin else f.input_prefix
            files[f"{prefix}baseline"] = [self.store(per_state(f.folder), NOMINAL, baseline)]
            files[f"{prefix}unknown"] = self.files(per_passage(f.folder), unknown, NOMINAL)
        return files
