"""The study's plan, built without Snakemake, against what Snakemake plans for the same config."""

from pathlib import Path

import pytest
from helpers.workflow import REPO, TINY, env_with_path, make_workdir, planned_jobs_of, snakemake

from vbishm.states import severity_label
from vbishm.study.layout import DEFLECTION, FEATURE, Bundle, bundles, passage_label
from vbishm.study.plan import Plan
from vbishm.study.size import JOB_TARGET_S, passages_per_job

SHIPPED = sorted(p.name for p in (REPO / "config").glob("*.yaml"))


@pytest.mark.workflow
@pytest.mark.parametrize("name", SHIPPED)
def test_the_plan_of_each_shipped_config_is_the_job_list_of_snakemakes_dry_run(
    tmp_path, name, request, monkeypatch
):
    wd = make_workdir(tmp_path, TINY)
    (wd / "config" / name).write_text((REPO / "config" / name).read_text())
    env = None
    if "plugins" in (REPO / "config" / name).read_text():  # the modal study: its plug-in installed
        site = str(request.getfixturevalue("modal_site"))
        monkeypatch.syspath_prepend(site)
        env = env_with_path(site)
    out = snakemake(wd, "-n", "--configfile", f"config/{name}", timeout=900, env=env)
    assert dict(Plan.from_file(REPO / "config" / name).jobs()) == planned_jobs_of(out.stdout + out.stderr)


@pytest.mark.workflow
@pytest.mark.parametrize(("per_job", "baseline", "test"), [(3, 4, 2), (4, 4, 2), (25, 260, 130)])
def test_the_plan_of_bundled_jobs_is_snakemakes(tmp_path, per_job, baseline, test):
    """Bundles of 3 and 4 name each passage file; of 25 in states of more than a hundred, most
    are jobs of the aligned rules (``{hundreds}`` a wildcard), which Snakemake must plan alike."""
    obs = {**TINY["observations"], "baseline": baseline, "test": test}
    wd = make_workdir(tmp_path, {**TINY, "observations": obs, "passages_per_job": per_job})
    out = snakemake(wd, "-n")
    planned = Plan.from_file(wd / "config" / "config.yaml").jobs()
    assert dict(planned) == planned_jobs_of(out.stdout + out.stderr)


def test_a_severity_takes_one_way_from_its_float_to_its_label_and_back():
    plan = Plan.from_file(REPO / "config" / "config.yaml")
    for st in plan.states:
        label = severity_label(st.severity)
        assert plan.state_at(st.case, label) is st
        assert all(k.severity == label for k in plan.test_keys(st))
    with pytest.raises(KeyError):
        plan.state_at("D1", "0.40")  # a label the paths never carry


def test_every_passage_of_a_state_is_planned_once_and_bundles_cover_them():
    plan = Plan.from_file(REPO / "config" / "config.yaml")
    keys = plan.passage_keys()
    assert len(keys) == len(set(keys))
    obs = plan.config["observations"]
    assert len(keys) == obs["baseline"] + obs["test"] * len(plan.states)
    cases = [(20, 10, 4), (7, 3, 5), (1, 1, 2), (20, 10, 1), (260, 130, 25), (1000, 4520, 50)]
    cases += [(205, 101, 10), (150, 150, 7), (300, 300, 100), (101, 99, 1)]
    for n_baseline, n_test, per_job in cases:
        found = bundles(n_baseline, n_test, per_job)
        if per_job == 1:
            assert found == [Bundle("", None, "baseline|test")]
            continue
        for role, n in (("baseline", n_baseline), ("test", n_test)):
            made = [label for b in found if role in b.roles.split("|") for job in b.jobs() for label in job]
            assert sorted(made, key=int) == [passage_label(i) for i in range(n)], (role, found)
            # every job's passages are consecutive, and only the last one of a role is short
            jobs = sorted((job for b in found if role in b.roles.split("|") for job in b.jobs()), key=_first)
            assert all(len(job) == per_job for job in jobs[:-1]), (role, per_job)
            assert all(
                list(map(int, job)) == list(range(_first(job), _first(job) + len(job))) for job in jobs
            )
        # the aligned rules: only where a role has more than a hundred passages, a size dividing it
        aligned = [b for b in found if b.hundreds]
        assert bool(aligned) == (100 % per_job == 0 and max(n_baseline, n_test) > 100), found
        # the patterns a file lookup walks: at most a hundred a role and its last bundle, not one a passage
        assert sum(len(b.labels) for b in found) <= (2 * (100 + per_job) if aligned else n_baseline + n_test)


def _first(job: tuple[str, ...]) -> int:
    return int(job[0])


def test_detection_reads_a_store_per_state_and_the_stores_gather_every_passage_once():
    plan = Plan.from_file(REPO / "config" / "config.yaml")
    files = plan.detection_inputs("nominal")
    assert len(files["baseline"]) == 1 and len(files["test"]) == len(plan.states)
    assert all(Path(f).parts[:3] == ("results", plan.study, "features") for f in files["test"])
    assert len(files["deflection_baseline"]) + len(files["deflection_test"]) == 1 + len(plan.states)
    gathered = {"features": [], "deflection": []}
    for group in plan.store_groups():
        for family, paths in plan.store_inputs("nominal", *group).items():
            gathered[family] += paths
    for family, pattern in (("features", FEATURE), ("deflection", DEFLECTION)):
        keys = plan.baseline_keys() + [k for st in plan.states for k in plan.test_keys(st)]
        every = plan.files(pattern, keys, "nominal")
        assert sorted(gathered[family]) == sorted(every), family


def test_config_readme_states_the_default_studys_bundles_as_planned():
    """``passages_per_job: auto`` on the default study: a job takes a whole state, and the
    job counts config/README.md gives are the plan's, bundled and one passage a job."""
    plan = Plan.from_file(REPO / "config" / "config.yaml")
    obs = plan.config["observations"]
    assert plan.config["passages_per_job"] == "auto" and plan.per_job >= max(obs["baseline"], obs["test"])
    per_passage = Plan.from_config({**plan.config, "passages_per_job": 1})
    assert per_passage.per_job == 1
    said = f"{sum(plan.jobs().values())} jobs instead of {sum(per_passage.jobs().values())}"
    assert said in (REPO / "config" / "README.md").read_text(), said


def test_the_cluster_page_states_the_bundle_auto_gives_a_big_study():
    """docs/cluster.md's bundle size for a big study at the default physics is the one ``auto``
    plans where states have hundreds of passages (a state's passages do not cap it)."""
    default = Plan.from_file(REPO / "config" / "config.yaml").config
    plan = Plan.from_config(
        {**default, "observations": {**default["observations"], "baseline": 1000, "test": 900}}
    )
    assert plan.per_job < 900
    said = f"bundles of {plan.per_job} at the default physics"
    assert said in (REPO / "docs" / "cluster.md").read_text(), said


def test_auto_bundles_divide_a_hundred_and_compute_at_most_the_job_target():
    """``auto``: the largest size dividing 100 whose job computes at most about JOB_TARGET_S,
    unless a state has fewer passages; one passage a job where a passage alone exceeds it."""
    for passage_s in (0.003, 0.02, 0.07, 0.3, 0.75, 2.0, 40.0):
        for most in (4, 20, 30, 4500):
            got = passages_per_job("auto", passage_s, 3, most)
            wanted = max(1, -(-JOB_TARGET_S * 3 // passage_s))
            assert got == most or 100 % got == 0, (passage_s, most, got)
            assert 1 <= got <= min(most, max(1, wanted)), (passage_s, most, got)
            bigger = [d for d in range(got + 1, 101) if 100 % d == 0 and d <= min(wanted, most)]
            assert not bigger or got == most, (passage_s, most, got, bigger)
    assert passages_per_job(7, 0.3, 3, 4500) == 7  # a number is taken as it is
