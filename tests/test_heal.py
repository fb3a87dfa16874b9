"""Everything the scrub can move aside is made again by one plain run, and a damaged run record
is named rather than switching a check off."""

import shutil
import subprocess
import sys

import pytest
from helpers.workflow import TINY, assert_same_arrays, make_workdir, netcdf_arrays, snakemake

pytestmark = pytest.mark.workflow


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    wd = make_workdir(tmp_path_factory.mktemp("heal"), TINY)
    snakemake(wd, "-j2")
    return wd


def scrub(wd, *args) -> str:
    cmd = [sys.executable, "-m", "vbishm.pipeline.scrub", "results/tiny", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=wd).stdout


def test_a_quarantined_caption_is_made_again_and_the_report_builds(study, tmp_path):
    wd = tmp_path / "study"
    shutil.copytree(study, wd, symlinks=True)
    caption = wd / "results/tiny/figures/existence.rst"
    clean = caption.read_text()
    caption.write_text(clean.replace("Passages", "Passengers", 1))
    said = scrub(wd, "--quarantine")
    assert "figures/existence.rst" in said and "1 bad" in said, said
    assert not caption.exists()
    out = snakemake(wd, "-j2")
    assert "Nothing to be done" not in out.stdout + out.stderr
    assert caption.read_text() == clean
    snakemake(wd, "--report", str(tmp_path / "report.html"))
    assert "Passages above the line" in (tmp_path / "report.html").read_text()


@pytest.mark.parametrize("damage", ["garbled", "emptied"])
def test_a_damaged_run_record_is_named_and_written_again(study, tmp_path, damage):
    wd = tmp_path / "study"
    shutil.copytree(study, wd, symlinks=True)
    record = wd / "results/tiny/study.yaml"
    clean = record.read_text()
    record.write_text("config: [unclosed\n" if damage == "garbled" else "")
    said = scrub(wd)
    assert "study.yaml" in said and "the aggregates' settings are not checked" in said, said
    snakemake(wd, "-j2")
    assert record.read_text() == clean
    assert "all good" in scrub(wd)


def folder_digest(folder) -> dict[str, str]:
    import hashlib

    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def test_another_studys_store_inside_a_study_touches_nothing_outside_it(study, tmp_path):
    """A store of study "other" (same checkout, another seed) copied over one of this study's:
    its entries name other's feature files. The run that meets it names it and moves it aside in
    this study's folder, and leaves every file of the other study's folder as it was."""
    import yaml

    wd = tmp_path / "study"
    shutil.copytree(study, wd, symlinks=True)
    other = {**TINY, "study": "other", "observations": {**TINY["observations"], "seed": 99}}
    (wd / "config/other.yaml").write_text(yaml.safe_dump(other, sort_keys=False))
    snakemake(wd, "-j2", "--configfile", "config/other.yaml")
    store = "features/nominal/D1/0.4/test.nc"
    shutil.copy(wd / "results/other" / store, wd / "results/tiny" / store)
    before = folder_digest(wd / "results/other")
    out = snakemake(wd, "-j2", check=False)
    said = out.stdout + out.stderr
    assert out.returncode != 0 and "results/tiny/" + store in said, said[-3000:]
    assert folder_digest(wd / "results/other") == before, "the other study's folder changed"
    assert (wd / "results/tiny" / (store + ".corrupt")).exists()
    snakemake(wd, "-j2")
    assert "all good" in scrub(wd)
    assert folder_digest(wd / "results/other") == before


@pytest.fixture(scope="module")
def two(tmp_path_factory):
    """The tiny study and another of another seed ("other"), side by side in one checkout."""
    import yaml

    wd = make_workdir(tmp_path_factory.mktemp("two"), TINY)
    other = {**TINY, "study": "other", "observations": {**TINY["observations"], "seed": 99}}
    (wd / "config/other.yaml").write_text(yaml.safe_dump(other, sort_keys=False))
    snakemake(wd, "-j2")
    snakemake(wd, "-j2", "--configfile", "config/other.yaml")
    return wd


A, B = "nominal/healthy/0/test/000.nc", "nominal/D1/0.4/test/000.nc"
SWAPS = {
    "features across states": ("swap", f"features/{A}", f"features/{B}"),
    "deflection within a state": (
        "swap",
        "deflection/nominal/D1/0.4/test/000.nc",
        "deflection/nominal/D1/0.4/test/001.nc",
    ),
    "a store of another study": ("foreign", "features/nominal/D1/0.4/test.nc", None),
    "a deflection store of another study": ("foreign", "deflection/nominal/healthy/0/baseline.nc", None),
    "a passage of another study": ("foreign", f"passages/{B}", None),
    "a feature file of another study": ("foreign", f"features/{A}", None),
}


@pytest.mark.parametrize("case", SWAPS)
def test_a_valid_file_that_is_not_the_one_its_path_names_is_named_by_the_scrub_and_healed(
    two, tmp_path, case
):
    how, a, b = SWAPS[case]
    wd = tmp_path / "study"
    shutil.copytree(two, wd, symlinks=True)
    tiny = wd / "results/tiny"
    clean = netcdf_arrays(tiny)
    if how == "swap":
        (tiny / a).rename(tiny / "x.tmp")
        (tiny / b).rename(tiny / a)
        (tiny / "x.tmp").rename(tiny / b)
    else:
        shutil.copy(wd / "results/other" / a, tiny / a)
    said = scrub(wd, "--quarantine")
    for name in filter(None, (a, b)):
        assert f"results/tiny/{name}:" in said, said
    assert "not" in said and ("its path" in said or "study seed" in said), said
    snakemake(wd, "-j2")
    assert "all good" in scrub(wd)
    assert_same_arrays(netcdf_arrays(tiny), clean)  # the numbers (attributes name the copy's folder)
