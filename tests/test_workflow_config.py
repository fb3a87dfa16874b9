"""Configs refused before any job, the checkout's library, and code edits that rerun exactly their jobs."""

import json
import re

import pytest
import yaml
from helpers.workflow import (
    PER_PASSAGE,
    REPO,
    TINY,
    assert_same_arrays,
    changed,
    make_workdir,
    netcdf_arrays,
    planned_jobs,
    planned_jobs_of,
    snakemake,
    write_config,
)

pytestmark = pytest.mark.workflow


BAD = [
    (lambda c: c["bridge"].update(spna=50.0), "spna"),
    (lambda c: c["bridge"].update(span="long"), "span"),
    (lambda c: c["damage"].update(severities=[1.2]), "1.2"),
    (lambda c: c.update(sensors=[12.5, 60.0]), "sensors"),
    (lambda c: c["observations"].update(baseline=2), "observations.baseline"),
    (lambda c: c["vehicle"].update(model="tricycle"), "tricycle"),
    (lambda c: c["damage"].update(cases={"healthy": 10.0}), "healthy"),
    (lambda c: c["damage"].update(cases={"D1": 49.9}), "damage.cases.D1"),
    (lambda c: c["simulation"].update(sampling_rate=1000.0), "sampling_rate"),
]


@pytest.mark.parametrize(
    "change, key",
    BAD
    + [
        # issue 13: configs that used to be accepted, then gave nonsense or a late crash
        (lambda c: c.pop("study"), "study"),
        (lambda c: c.update(study=".."), "study"),
        (lambda c: c["damage"].update(severities=[0.4, 0.40000000001]), "damage.severities"),
        (lambda c: c["damage"].update(cases={"D1": [22.0, 25.0]}, length=5.0), "damage.cases.D1"),
        (lambda c: c["detection"].update(threshold={"level": float("nan")}), "detection.threshold.level"),
        (lambda c: c["vehicle"].update(speed=200.0), "vehicle.speed"),
        (lambda c: c.update(grid={"simulation.noise_ratoi": [0.1]}), "noise_ratoi"),
        (lambda c: c["damage"].update(cases={1: 25.0}), "damage.cases"),
        (lambda c: c["observations"].update(test=1_000_000), "observations"),
        (lambda c: c.update(sensors=[12.5, 25.0]), "sensors"),
        # issue 19: zones beyond what fits, and deflection from accelerations too noisy to work
        (lambda c: c["detection"].update(zones={"max": -1}), "detection.zones.max"),
        (lambda c: c["detection"].update(zones={"max": 99}), "detection.zones.max"),
        (
            lambda c: c["features"].update(deflection={"source": "acceleration"}),
            "features.deflection.source",
        ),
        # issue 20: the weather's nonsense
        (lambda c: c.update(environment={"temperature": {"mean": 75.0}}), "mean"),
        (
            lambda c: c.update(environment={"stiffness": {"coefficient": -0.05}}),
            "environment.stiffness.coefficient",
        ),
        (
            lambda c: c.update(environment={"campaign": {"duration_days": 1e-5}}),
            "environment.campaign.duration_days",
        ),
        (lambda c: c["detection"].update(compensation={"method": "regression"}), "detection.compensation"),
        (
            lambda c: c["detection"].update(compensation={"method": "latent", "components": 3}),
            "detection.compensation.components",
        ),
        (
            lambda c: c.update(environment={"campaign": {"schedule": "timeline", "baseline_days": 1}}),
            "environment.campaign.baseline_days",
        ),
        (
            lambda c: c.update(
                environment={"campaign": {"schedule": "timeline", "baseline_days": 2, "duration_days": 2.5}}
            ),
            "environment.campaign.duration_days",
        ),
        (
            lambda c: c.update(
                environment={"campaign": {"schedule": "timeline", "baseline_days": 2}},
                monitoring={"onset": {"state": "D1/0.4", "day": 1.0}},
            ),
            "monitoring.onset.day",
        ),
        (
            lambda c: c.update(
                environment={"campaign": {"schedule": "timeline", "baseline_days": 2}},
                monitoring={"onset": {"state": "D9/0.4", "day": 2.5}},
            ),
            "monitoring.onset.state",
        ),
        # the healthy reference's regimes: beyond the most, or more than the baseline holds
        (lambda c: c["detection"].update(compensation={"regimes": 4}), "detection.compensation.regimes"),
        (lambda c: c["detection"].update(compensation={"regimes": 0}), "detection.compensation.regimes"),
        (lambda c: c["detection"].update(compensation={"regimes": 2}), "detection.compensation.regimes"),
    ],
)
def test_bad_config_fails_before_any_job_naming_the_key(tmp_path, change, key):
    wd = make_workdir(tmp_path / "bad", changed(change))
    out = snakemake(wd, "-j", "1", check=False)
    assert out.returncode != 0
    assert key in out.stdout + out.stderr
    assert not (wd / "results").exists()


def test_duplicate_case_names_are_refused(tmp_path):
    wd = make_workdir(tmp_path / "dup", TINY)
    text = (wd / "config/config.yaml").read_text()
    text = text.replace("D1: 25.0", "D1: 25.0\n    D1: 12.5")
    (wd / "config/config.yaml").write_text(text)
    out = snakemake(wd, "-n", check=False)
    assert out.returncode != 0 and "D1" in out.stdout + out.stderr and "once" in out.stdout + out.stderr


def test_missing_config_file_is_an_error(tmp_path):
    wd = make_workdir(tmp_path / "missing", TINY)
    out = snakemake(wd, "-n", "--configfile", str(tmp_path / "nope.yaml"), check=False)
    assert out.returncode != 0 and "nope.yaml" in out.stdout + out.stderr


# -- issue 13: nothing lost, nothing stale, nothing silently wrong --------------------------


def test_another_config_file_cannot_take_over_a_study(copy_of):
    wd = copy_of()
    other = changed(lambda c: c["bridge"].update(n_elements=40), PER_PASSAGE)
    (wd / "config/other.yaml").write_text(yaml.safe_dump(other))
    before = netcdf_arrays(wd / "results")
    out = snakemake(wd, "-j", "2", "--configfile", "config/other.yaml", check=False)
    assert out.returncode != 0
    text = out.stdout + out.stderr
    assert "results/tiny/ was made by config ['config/config.yaml']" in text and "n_elements" in text
    assert_same_arrays(before, netcdf_arrays(wd / "results"))


def test_jobs_run_the_checkouts_library_and_record_it(studies):
    import netCDF4

    wd = studies["2"]
    for name in (
        "passages/nominal/D1/0.4/test/000.nc",
        "features/nominal/D1/0.4/test/000.nc",
        "detection.nc",
    ):
        with netCDF4.Dataset(wd / "results/tiny" / name) as ds:
            assert ds.getncattr("vbishm.path") == str(wd / "workflow/vbishm"), name
            assert ds.getncattr("vbishm.git_commit") and ds.getncattr("vbishm.version")
    with netCDF4.Dataset(wd / "results/tiny/detection.nc") as ds:
        # every setting upstream of the detection file is in its attributes
        assert ds.getncattr("physics.simulation.noise_ratio") == 0.05
        assert list(ds.getncattr("features.arima.order")) == [1, 0, 1]


def test_the_workflow_runs_as_a_snakemake_module_from_another_folder_to_the_same_bytes(studies, tmp_path):
    """Another repository's Snakefile uses this workflow as a module, by the path of its Snakefile."""
    wd = tmp_path / "another"
    (wd / "config").mkdir(parents=True)
    write_config(wd, TINY)
    snakefile = str(studies["2"] / "Snakefile")
    (wd / "Snakefile").write_text(
        'configfile: "config/config.yaml"\n\n\n'
        f"module vbishm:\n    snakefile:\n        {snakefile!r}\n    config:\n        config\n\n\n"
        "use rule * from vbishm as vbishm_*\n"
    )
    snakemake(wd, "-j2")
    assert_same_arrays(netcdf_arrays(wd / "results"), netcdf_arrays(studies["2"] / "results"))

    def rows(root):  # summary.csv bar its comment lines (they name the run's paths)
        text = (root / "results/tiny/summary.csv").read_text()
        return [line for line in text.splitlines() if not line.startswith("#")]

    assert rows(wd) == rows(studies["2"])


def test_every_module_a_job_imported_is_in_its_scripts_digest(studies):
    """What the digest reads from the import statements against what each job really imported."""
    from vbishm.pipeline import digests

    jobs = [json.loads(line) for line in (studies["1"] / "imports.jsonl").read_text().splitlines()]
    assert {j["script"] for j in jobs} >= {"simulate_passage.py", "fit_features.py", "detect.py"}, jobs
    for job in jobs:
        missing = set(job["modules"]) - set(digests.script_modules(job["script"]))
        assert not missing, f"{job['script']} imported {sorted(missing)}, which its digest does not cover"


def rules_of_scripts() -> dict[str, set[str]]:
    """Rule names by the script they run, read from workflow/rules (``use rule`` inherits it)."""
    script_of, current = {}, None
    for smk in sorted((REPO / "workflow/rules").glob("*.smk")):
        for line in smk.read_text().splitlines():
            if m := re.match(r"\s*(?:rule (\w+):|use rule (\w+) as (\w+))", line):
                current = m.group(1) or m.group(3)
                if m.group(2) in script_of:
                    script_of[current] = script_of[m.group(2)]
            elif m := re.match(r'\s*f"(\w+)\{[\w.]+\}"', line):  # a bundle's rule: name{suffix}
                current = m.group(1)
            elif m := re.search(r'"\.\./scripts/(\w+\.py)"', line):
                script_of[current] = m.group(1)
    rules: dict[str, set[str]] = {}
    for rule, script in script_of.items():
        rules.setdefault(script, set()).add(rule)
    # the feature families' rules are made in a loop over their table, each its stage's name
    from vbishm.features.families import FAMILIES

    for family in FAMILIES:
        rules.setdefault(f"{family.stage}.py", set()).add(family.stage)
    return rules


# one module of each floor, and modules no job imports (the plan's), which must rerun nothing;
# an edit to the kernel's C source is refused before any job until it is rebuilt (pip install)
EDITED = [
    "workflow/vbishm/simulation/bridge.py",
    "workflow/vbishm/features/arima.py",
    "workflow/vbishm/features/deflection.py",
    "workflow/vbishm/files/detection_file.py",
    "workflow/vbishm/detection/deflection/zones.py",
    "workflow/vbishm/outputs/plots/detection.py",
    "workflow/vbishm/outputs/verdict.py",
    "workflow/vbishm/study/checks/cross_keys.py",
    "workflow/vbishm/pipeline/guards.py",
]


@pytest.fixture(scope="module")
def study_rules(studies):
    """The rules of the tiny study's DAG."""
    out = snakemake(studies["2"], "-n", "--forceall")
    return set(planned_jobs_of(out.stdout + out.stderr))


@pytest.mark.parametrize("module", EDITED)
def test_editing_a_module_reruns_exactly_the_jobs_whose_scripts_import_it(copy_of, study_rules, module):
    """Snakemake's own answer to forcing the rules whose scripts import the module (and what
    follows them) is the job list of the edit's rerun."""
    from vbishm.pipeline import digests

    wd = copy_of()
    name = module.removeprefix("workflow/").removesuffix(".py").replace("/", ".")
    by_script = rules_of_scripts()
    # every job of the study runs a script the parser found (or the reading above is wrong)
    assert study_rules - {"all"} <= {r for rules in by_script.values() for r in rules}, by_script
    forced = sorted(r for s, rules in by_script.items() if name in digests.script_modules(s) for r in rules)
    # only the rules this study has: forcing one it lacks (a measured study's monitor) adds it
    forced = [r for r in forced if r in study_rules]
    forcing = snakemake(wd, "-n", "--forcerun", *forced) if forced else None
    expected = planned_jobs_of(forcing.stdout + forcing.stderr) if forcing else {}
    with open(wd / module, "a") as fh:
        fh.write("\n# an edit\n")
    assert planned_jobs(wd) == expected, (module, forced)
