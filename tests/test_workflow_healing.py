"""Files that went bad or are not theirs: named, moved aside and made again by one run; the scrub."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers.workflow import (
    PER_PASSAGE,
    assert_same_arrays,
    changed,
    flip_used_bytes,
    make_workdir,
    netcdf_arrays,
    planned_jobs,
    run_bounded,
    snakemake,
    write_config,
)

pytestmark = pytest.mark.workflow


def test_corrupt_feature_file_is_named_and_regenerated(copy_of, studies):
    wd = copy_of()
    target = wd / "results/tiny/features/nominal/D1/0.4/test/001.nc"
    flip_used_bytes(target)
    write_config(wd, changed(lambda c: c["detection"].update(threshold={"level": 0.95}), PER_PASSAGE))
    out = snakemake(wd, "-j", "2", check=False)
    assert out.returncode != 0
    assert "features/nominal/D1/0.4/test/001.nc" in out.stdout + out.stderr
    assert target.with_name("001.nc.corrupt").exists() and not target.exists()
    snakemake(wd, "-j", "2")
    again = netcdf_arrays(wd / "results/tiny/features")["nominal/D1/0.4/test/001.nc"]
    original = netcdf_arrays(studies["2"] / "results/tiny/features")["nominal/D1/0.4/test/001.nc"]
    assert_same_arrays({"f": again}, {"f": original})


def test_a_damaged_store_is_named_and_gathered_again_from_its_passages_files(copy_of, studies):
    """A state's store with flipped bytes: detection names it and moves it aside, and one plain
    run gathers it again from the feature files, fitting nothing."""
    wd = copy_of()
    store = wd / "results/tiny/features/nominal/D1/0.4/test.nc"
    flip_used_bytes(store)
    said = failing_run(wd)
    assert "features/nominal/D1/0.4/test.nc" in said, said[-3000:]
    assert store.with_name("test.nc.corrupt").exists() and not store.exists()
    planned = planned_jobs(wd)
    assert planned.get("gather_state") == 1, planned
    assert not {"simulate_passage", "fit_features", "deflection_features"} & set(planned), planned
    snakemake(wd, "-j2")
    assert_same_arrays(netcdf_arrays(studies["2"] / "results"), netcdf_arrays(wd / "results"))


def test_a_store_copied_over_another_states_is_named_and_healed(copy_of, studies):
    """Every checksum of the healthy state's store is sound at the damaged state's path; its
    own identity gives it away, and one rerun gathers the right one."""
    wd = copy_of()
    features = wd / "results/tiny/features/nominal"
    shutil.copy(features / "healthy/0/test.nc", features / "D1/0.4/test.nc")
    said = failing_run(wd)
    assert "not the store its path names: it says healthy/0/test, its path D1/0.4/test" in said, said[-3000:]
    snakemake(wd, "-j2")
    assert_same_arrays(netcdf_arrays(studies["2"] / "results"), netcdf_arrays(wd / "results"))


def test_the_stores_hold_exactly_what_the_per_passage_files_hold(studies):
    """Detection's matrices from the states' stores, and read from the per-passage files one by
    one as before the stores: every array and field identical."""
    from vbishm.detection import inputs
    from vbishm.study.plan import Plan

    wd = studies["2"]
    plan = Plan.from_config(yaml.safe_load((wd / "results/tiny/study.yaml").read_text())["config"])
    states = list(plan.states)
    stores = plan.detection_inputs("nominal")
    keys = plan.baseline_keys(), [k for st in states for k in plan.test_keys(st)]
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(wd)
        for pattern, prefix, load in (
            ("features/{cell}/{case}/{severity}/{role}/{seed}.nc", "", inputs.load_matrices),
            ("deflection/{cell}/{case}/{severity}/{role}/{seed}.nc", "deflection_", inputs.load_deflection),
        ):
            files = [plan.files(pattern, k, "nominal") for k in keys]
            one_by_one = load(*files, states)
            gathered = load(stores[f"{prefix}baseline"], stores[f"{prefix}test"], states)
            for field in one_by_one.__dataclass_fields__:
                a, b = getattr(one_by_one, field), getattr(gathered, field)
                if isinstance(a, np.ndarray):
                    assert a.dtype == b.dtype and np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), field
                else:
                    assert a == b, field


@pytest.fixture(scope="module")
def other_seed(tmp_path_factory):
    """The tiny study under its own name with another seed, as another checkout would hold it."""
    wd = make_workdir(tmp_path_factory.mktemp("seed8"), changed(lambda c: c["observations"].update(seed=8)))
    snakemake(wd, "-j", "2", "detection")
    return wd


def test_valid_files_that_are_not_theirs_are_named_and_healed_in_one_rerun(copy_of, studies, other_seed):
    """A baseline feature file copied over another and a deflection file of another study pass
    every checksum; their attributes give them away, both are moved aside by one failing run,
    and the next run regenerates them bit for bit."""
    wd = copy_of()
    features = wd / "results/tiny/features/nominal/healthy/0/baseline"
    shutil.copy(features / "001.nc", features / "000.nc")
    foreign = "results/tiny/deflection/nominal/D1/0.4/test/001.nc"
    shutil.copy(other_seed / foreign, wd / foreign)
    out = snakemake(wd, "-j", "2", check=False)
    said = out.stdout + out.stderr
    assert out.returncode != 0
    assert "baseline/000.nc" in said and "not the file its path names" in said, said[-3000:]
    assert "test/001.nc" in said, said[-3000:]
    assert (features / "000.nc.corrupt").exists() and (wd / (foreign + ".corrupt")).exists()
    snakemake(wd, "-j", "2")
    assert_same_arrays(
        netcdf_arrays(wd / "results/tiny/features"), netcdf_arrays(studies["2"] / "results/tiny/features")
    )
    assert_same_arrays(
        netcdf_arrays(wd / "results/tiny/deflection"), netcdf_arrays(studies["2"] / "results/tiny/deflection")
    )
    assert_same_arrays(
        {"d": netcdf_arrays(wd / "results")["tiny/detection.nc"]},
        {"d": netcdf_arrays(studies["2"] / "results")["tiny/detection.nc"]},
    )


def failing_run(wd: Path) -> str:
    """A plain ``snakemake -j2`` that must fail; what it printed."""
    out = snakemake(wd, "-j2", check=False)
    said = out.stdout + out.stderr
    assert out.returncode != 0, f"the run did not fail: {said[-3000:]}"
    return said


def test_a_healthy_feature_file_over_a_damaged_one_is_named_and_healed(copy_of, studies):
    wd = copy_of()
    features = wd / "results/tiny/features/nominal"
    shutil.copy(features / "healthy/0/test/001.nc", features / "D1/0.4/test/001.nc")
    said = failing_run(wd)
    assert "D1/0.4/test/001.nc" in said, said[-3000:]
    assert "its attributes say healthy/0/test/1, its path D1/0.4/test/1" in said, said[-3000:]
    assert (features / "D1/0.4/test/001.nc.corrupt").exists()
    snakemake(wd, "-j", "2")
    assert_same_arrays(netcdf_arrays(studies["2"] / "results"), netcdf_arrays(wd / "results"))


@pytest.mark.parametrize("name", ["detection.nc", "summary.csv"])
def test_another_studys_detection_file_is_refused_and_made_again(copy_of, studies, other_seed, name):
    """Another study's detection.nc or summary.csv, at this study's path with every checksum
    sound: the figures and the report page refuse it, it is moved aside, and one plain run
    makes the study again, captions included (the report page embeds the figures, whose
    metadata name the folder they were drawn in)."""
    wd = copy_of()
    # a table comes with its sidecar (summary.json), which holds its digest and settings
    for copied in {name, name.replace(".csv", ".json")}:
        shutil.copy(other_seed / "results/tiny" / copied, wd / "results/tiny" / copied)
    found = scrub(wd)  # the scrub says so too, from the study's run record
    listed = f"results/tiny/{name}: not this study's file"
    assert found.returncode == 1 and listed in found.stdout, found.stdout
    said = failing_run(wd)
    assert name in said and "not this study's file" in said, said[-3000:]
    assert (wd / "results/tiny" / f"{name}.corrupt").exists(), f"{name} was not moved aside"
    snakemake(wd, "-j2")
    assert_same_arrays(netcdf_arrays(studies["2"] / "results"), netcdf_arrays(wd / "results"))
    captions = [p.relative_to(wd) for p in (wd / "results/tiny/figures").glob("*.rst")]
    assert len(captions) >= 3
    for rel in captions:
        assert (wd / rel).read_text() == (studies["2"] / rel).read_text(), f"{rel} is not the clean run's"
    assert planned_jobs(wd) == {}


def test_a_passage_copied_over_another_is_resimulated_not_fitted(copy_of, studies):
    wd = copy_of()
    passages = wd / "results/tiny/passages/nominal/healthy/0/baseline"
    shutil.copy(passages / "001.nc", passages / "000.nc")
    out = snakemake(wd, "-j", "2", check=False)
    said = out.stdout + out.stderr
    assert out.returncode != 0 and "baseline/000.nc" in said and "not the file its path names" in said
    assert (passages / "000.nc.corrupt").exists()
    snakemake(wd, "-j", "2")
    assert_same_arrays(
        netcdf_arrays(wd / "results/tiny/passages"), netcdf_arrays(studies["2"] / "results/tiny/passages")
    )
    assert_same_arrays(
        netcdf_arrays(wd / "results/tiny/features"), netcdf_arrays(studies["2"] / "results/tiny/features")
    )


def test_truncated_passage_is_named_and_regenerated(copy_of, studies):
    wd = copy_of()
    target = wd / "results/tiny/passages/nominal/healthy/0/baseline/002.nc"
    target.write_bytes(target.read_bytes()[:5000])
    write_config(wd, changed(lambda c: c["features"]["arima"].update(order=[2, 0, 1]), PER_PASSAGE))
    out = snakemake(wd, "-j", "2", check=False)
    assert out.returncode != 0 and "baseline/002.nc" in out.stdout + out.stderr
    snakemake(wd, "-j", "2")
    again = netcdf_arrays(wd / "results/tiny/passages")["nominal/healthy/0/baseline/002.nc"]
    original = netcdf_arrays(studies["2"] / "results/tiny/passages")["nominal/healthy/0/baseline/002.nc"]
    assert_same_arrays({"p": again}, {"p": original})


def truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def edit_a_number(path: Path) -> None:
    """A valid CSV still: one digit of the first data row changed."""
    lines = path.read_text().splitlines(keepends=True)
    data = [i for i, line in enumerate(lines) if not line.startswith("#")]
    k = next(i for i in data[1:] if any(c.isdigit() for c in lines[i]))
    j = next(i for i, c in enumerate(lines[k]) if c.isdigit())
    lines[k] = lines[k][:j] + str((int(lines[k][j]) + 1) % 10) + lines[k][j + 1 :]
    path.write_text("".join(lines))


def garble(path: Path) -> None:
    path.write_bytes(bytes(range(128, 256)) * 8)


DAMAGES = {
    "truncated detection.nc": ("detection.nc", truncate),
    "an edited summary.csv": ("summary.csv", edit_a_number),
    "a half summary.csv": ("summary.csv", truncate),
    "a garbled order_selection.csv": ("order_selection.csv", garble),
}


@pytest.mark.parametrize("what", list(DAMAGES))
def test_a_damaged_output_is_named_moved_aside_and_made_again(copy_of, studies, what):
    """The job that reads it names it and moves it aside; the next plain run makes it again, and
    the study is what a clean run gives."""
    name, damage = DAMAGES[what]
    wd = copy_of()
    damage(wd / "results/tiny" / name)
    out = snakemake(wd, "-j2", check=False)
    said = out.stdout + out.stderr
    assert name in said and ("corrupt" in said or "moved to" in said), said[-3000:]
    assert (wd / "results/tiny" / f"{name}.corrupt").exists(), f"{name} was not moved aside"
    snakemake(wd, "-j2")
    assert_same_arrays(netcdf_arrays(studies["2"] / "results"), netcdf_arrays(wd / "results"))
    for table in ("summary.csv", "order_selection.csv"):
        fresh, clean = ((root / "results/tiny" / table).read_text() for root in (wd, studies["2"]))
        assert fresh == clean, table
    assert planned_jobs(wd) == {}, "the healed study is not complete"


def scrub(wd: Path, *args: str) -> subprocess.CompletedProcess:
    """``python -m vbishm.verify results/tiny``, as a user types it in the study's folder."""
    cmd = [sys.executable, "-m", "vbishm.pipeline.scrub", "results/tiny", *args]
    return run_bounded(cmd, "the scrub", 300, cwd=wd)


def test_the_scrub_lists_every_file_damaged_in_place_and_one_rerun_heals_them(copy_of, studies):
    """Bit rot that keeps the modification time: 20 files of every kind, invisible to Snakemake,
    each listed by the scrub; after --quarantine one plain run makes the study again."""
    from vbishm.pipeline import scrub as verify

    wd = copy_of()
    res = wd / "results/tiny"
    files = [p for p in verify.study_files(res) if verify.checker(p)]

    def kind(p: Path) -> str:
        parts = p.relative_to(res).parts
        return parts[0] if p.suffix == ".nc" and len(parts) > 1 else p.suffix

    rng = np.random.default_rng(23)
    by_kind: dict[str, list[Path]] = {}
    for p in files:
        by_kind.setdefault(kind(p), []).append(p)
    chosen = {by_kind[k][rng.integers(len(by_kind[k]))] for k in by_kind}  # one of every kind
    rest = [p for p in files if p not in chosen]
    chosen |= {rest[i] for i in rng.choice(len(rest), size=20 - len(chosen), replace=False)}
    assert {kind(p) for p in chosen} == set(by_kind) >= {"passages", "features", "deflection", ".csv", ".png"}
    for i, p in enumerate(sorted(chosen)):
        st = p.stat()
        flip_used_bytes(p, n=40 if p.suffix == ".nc" else 4, seed=i)
        os.utime(p, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert planned_jobs(wd) == {}, "Snakemake saw the damage (the mtimes were meant to be kept)"
    found = scrub(wd)
    assert found.returncode == 1, found.stdout + found.stderr
    listed = {line.split(": ")[0] for line in found.stdout.splitlines() if line.startswith("results/")}
    assert listed == {str(p.relative_to(wd)) for p in chosen}, found.stdout
    assert scrub(wd, "--quarantine").returncode == 1
    snakemake(wd, "-j2")
    assert_same_arrays(netcdf_arrays(studies["2"] / "results"), netcdf_arrays(wd / "results"))
    for p in chosen:
        assert p.exists(), f"{p} was not made again"
    clean = scrub(wd)
    assert clean.returncode == 0 and "all good" in clean.stdout, clean.stdout
    assert planned_jobs(wd) == {}


def test_rounded_damage_zone_is_reported_to_the_user(tmp_path):
    wd = make_workdir(tmp_path / "rounded", changed(lambda c: c["damage"].update(length=3.0)))
    out = snakemake(wd, "-n")
    assert "Warning: damage.cases.D1: 3 m requested but 5 m of girder is damaged" in out.stdout + out.stderr


def test_reordering_the_cases_changes_nothing_but_order(tmp_path):
    """States travel by name: the same study with its cases listed the other way round gives
    the same numbers for every state, in the other order."""
    two = {"D1": 25.0, "D2": 12.5}
    runs = {}
    for name, cases in (("ab", two), ("ba", dict(reversed(list(two.items()))))):
        wd = make_workdir(tmp_path / name, changed(lambda c, cases=cases: c["damage"].update(cases=cases)))
        snakemake(wd, "-j", "2", "detection")  # a contract target: the figures are not compared
        runs[name] = netcdf_arrays(wd / "results")["tiny/detection.nc"]
    a, b = runs["ab"], runs["ba"]
    order = [0, 2, 1]  # healthy, D1, D2 <-> healthy, D2, D1
    for var in ("mahalanobis_sq", "damage_index", "detection_rate", "auc", "location_deflection_m"):
        np.testing.assert_array_equal(a[var][order], b[var], err_msg=var)
    np.testing.assert_array_equal(a["threshold"], b["threshold"])
