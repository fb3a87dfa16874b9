"""A plan's job list: what ``snakemake -n`` prints for a run from empty results, by rule."""

from __future__ import annotations

from collections import Counter
from typing import Any

Plan = Any
"""A study's plan (:class:`vbishm.study.plan.Plan`): read here, never imported (the plan calls
:func:`jobs`, so an import back would be a circle)."""


def jobs(plan: Plan) -> Counter[str]:
    """Rule -> jobs of a run from empty results: what ``snakemake -n`` prints, rules of a
    bundle by their own names."""
    jobs: Counter[str] = Counter(
        {"order_selection": 1, "plot_order_selection": 1, "report_front": 1, "all": 1}
    )
    for stage in ("ingest_record",) if plan.measured else ("simulate_passage",):
        jobs.update(_per_bundle(plan, stage))
    for family in plan.families:
        jobs.update(_per_bundle(plan, family.stage))
    for family in plan.plugin_families:  # a grid's: each cell's, then its map
        jobs[f"detect_{family.name}"] = len(plan.cells) if plan.grid else 1
        if plan.grid:
            jobs[f"detectability_{family.name}"] = 1
    jobs["gather_state"] = len(plan.cells) * len(plan.store_groups())
    for family in plan.plugin_families:
        jobs[f"gather_{family.folder}"] = len(plan.cells) * len(plan.store_groups())
    # one job draws all of a detection (or detectability) file's figures
    jobs["plot_detection"] = 1
    if plan.grid:
        jobs.update({"detect_cell": len(plan.cells), "detectability": 1})
    else:
        jobs["detect"] = 1
    if plan.in_sample:
        jobs.update({"detect_in_sample": 1, "plot_detection_in_sample": 1})
    if not plan.measured:
        jobs["plot_passage_overview"] = 1
    if plan.monitoring:
        jobs.update({"monitor": 1, "plot_monitoring": 1})
    for family in plan.plugin_families:  # a plug-in's figures, and its own control chart
        jobs[f"plot_{family.name}"] = 1
        if plan.monitoring:
            jobs.update({f"monitor_{family.name}": 1, f"plot_monitoring_{family.name}": 1})
    return +jobs


def _per_bundle(plan: Plan, stage: str) -> Counter[str]:
    """A passage stage's jobs by rule name (``fit_features__000_009``: a bundle's rule)."""
    if plan.per_job == 1:
        return Counter({stage: len(plan.cells) * len(plan.passage_keys())})
    groups = {"baseline": [plan.baseline_keys()], "test": [plan.test_keys(st) for st in plan.states]}
    out: Counter[str] = Counter()
    for bundle in plan.bundles():
        # a bundle's job per (cell, state, role) whose passages it makes
        seeds = [{k.seed for k in g} for r in bundle.roles.split("|") for g in groups[r]]
        made = [set(labels) <= s for labels in bundle.jobs() for s in seeds]
        out[stage + bundle.suffix] = len(plan.cells) * sum(made)
    return out
