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
