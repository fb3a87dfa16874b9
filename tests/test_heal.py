"""Everything the scrub can move aside is made again by one plain run, and a damaged run record
is named rather than switching a check off."""

import shutil
import subprocess
import sys

import pytest
from helpers.workflow import TINY, make_workdir, snakemake

pytestmark = pytest.mark.workflow


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    wd = make_workdir(tmp_path_factory.mktemp("heal"), TINY)
    snakemake(wd, "-j2")
    return wd


def scrub(wd, *args) -> str:
    cmd = [sys.executable, "-m", "vbishm.verify", "results/tiny", *args]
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
