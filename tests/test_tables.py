"""The newcomer test (docs/architecture.md): a family or a figure added as a row of its table
reaches every place that loops over the table, with no other file of the project changed."""

import copy
import dataclasses
from pathlib import Path

import pytest
import yaml
from helpers.workflow import TINY, make_workdir, planned_jobs_of, snakemake

from vbishm.features import families
from vbishm.outputs import figures
from vbishm.study.job_count import jobs
from vbishm.study.plan import Plan

REPO = Path(__file__).resolve().parents[1]
PEAK = families.FeatureFamily(
    name="peak",
    folder="peak",
    stage="peak_features",
    input_prefix="peak_",
    read=families.ARIMA.read,
    cpu_s_per_sensor=0.001,
    file_bytes=10_000,
    switchable=False,
)


def tiny_plan() -> Plan:
    return Plan.from_file(REPO / "tests/data/tiny.yaml")


def test_a_family_row_reaches_the_plan_the_job_count_the_size_and_the_scrub(monkeypatch):
    from vbishm.pipeline.scrub import checker
    from vbishm.study.size import passage_cpu_s, passage_stages

    before = tiny_plan()
    names, stores_before = (
        [f.name for f in before.families],
        before.store_inputs("nominal", "healthy", "0", "baseline"),
    )
    jobs_before, stages_before = jobs(before), passage_stages(before.families)
    monkeypatch.setattr(families, "FAMILIES", (*families.FAMILIES, PEAK))
    plan = tiny_plan()
    assert [f.name for f in plan.families] == [*names, "peak"]
    stores = plan.store_inputs("nominal", "healthy", "0", "baseline")
    assert set(stores) - set(stores_before) == {"peak"}
    assert stores["peak"][0].startswith("results/tiny/peak/nominal/healthy/0/baseline/")
    inputs = plan.detection_inputs("nominal")
    assert inputs["peak_baseline"] == ["results/tiny/peak/nominal/healthy/0/baseline.nc"]
    assert len(inputs["peak_test"]) == len(inputs["test"])
    counted = jobs(plan)
    assert counted["peak_features"] == jobs_before["fit_features"]
    assert passage_stages(plan.families) == stages_before + 1
    from vbishm.simulation.from_config import passage_setup

    setup = passage_setup(plan.config)
    extra = passage_cpu_s(setup, plan.families) - passage_cpu_s(setup, plan.families[:-1])
    assert extra == pytest.approx(PEAK.cpu_s(len(setup.sensors)) + 0.006)
    assert checker(Path("results/tiny/peak/nominal/healthy/0/baseline/000.nc")) is not None


def test_a_family_row_and_its_script_are_all_snakemake_needs_to_plan_its_jobs(tmp_path):
    """In a copy of the project: the row appended to the table and a job script added (2
    files); ``snakemake -n`` plans the family's jobs, one per passage stage job, and every
    state's store of it."""
    wd = make_workdir(tmp_path / "study", {**copy.deepcopy(TINY), "passages_per_job": 1})
    table = wd / "workflow/vbishm/features/families.py"
    table.write_text(
        table.read_text()
        + '\nPEAK = FeatureFamily("peak", "peak", "peak_features", "peak_", read_features,'
        + " switchable=False)\n"
        + "FAMILIES = (*FAMILIES, PEAK)\n"
    )
    (wd / "workflow/scripts/peak_features.py").write_text('"""A toy family\'s stage."""\n')
    out = snakemake(wd, "-n")
    said = out.stdout + out.stderr
    planned = planned_jobs_of(said)
    assert planned["peak_features"] == planned["fit_features"] > 0, planned
    assert "results/tiny/peak/nominal/healthy/0/baseline.nc" in said  # the gather's store of it
    assert "results/tiny/peak/nominal/D1/0.4/test/000.nc" in said


def test_a_family_that_needs_the_physics_gets_it_as_a_parameter():
    """``needs_physics`` is the deflection family's: its stage takes the cell's physics."""
    assert [f.name for f in families.FAMILIES if f.needs_physics] == ["deflection"]
    rules = (REPO / "workflow/rules/features.smk").read_text()
    assert '**({"physics": physics_params} if family.needs_physics else {})' in rules


def _toy(name: str, front: int | None) -> figures.Figure:
    return figures.Figure(
        name, "detection", lambda ds, path, style: None, lambda ds: "A toy.", f"{name} title", front
    )


def test_a_figure_row_is_planned_captioned_and_shown_on_the_first_screen(monkeypatch, tmp_path):
    toy, hidden = _toy("toy", -1), _toy("hidden", None)
    table = (*figures.FIGURES, toy, hidden)
    monkeypatch.setattr(figures, "FIGURES", table)
    monkeypatch.setattr(figures, "BY_NAME", {f.name: f for f in table})
    plan = tiny_plan()
    assert {"toy", "hidden"} <= set(plan.detection_figures)
    assert "results/tiny/figures/toy.png" in plan.figures
    assert "results/tiny/figures/toy.rst" in plan.captions
    assert plan.front_figures[0] == "toy" and "hidden" not in plan.front_figures
    text = Path(figures.caption_template("toy", tmp_path)).read_text()
    assert "snakemake.output.toy_caption" in text


def test_a_figure_of_a_family_a_study_lacks_is_not_planned(tmp_path):
    cfg = yaml.safe_load((REPO / "tests/data/tiny.yaml").read_text())
    cfg["features"] = {**cfg.get("features", {}), "deflection": {"enabled": False}}
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(cfg))
    plan = Plan.from_file(path)
    needing = {f.name for f in figures.FIGURES if f.family == "deflection"}
    assert needing and not needing & set(plan.detection_figures)
    assert plan.front_figures[0] == "existence"


def test_every_figure_row_is_complete():
    for f in figures.FIGURES:
        assert f.source in ("detection", "detectability", "monitoring"), f.name
        assert callable(f.draw) and callable(f.caption), f.name
        assert (f.front is None) == (f.title == "") or f.title, f.name
    fronts = [(f.source, f.front) for f in figures.FIGURES if f.front is not None]
    assert len(fronts) == len(set(fronts)), "two figures at one place of a first screen"
    assert dataclasses.is_dataclass(figures.Figure)
