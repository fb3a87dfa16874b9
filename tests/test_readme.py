"""The README's findings are the shipped studies' numbers: generated from their summaries, checked here."""

import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "docs"))
import findings  # noqa: E402


def test_the_readmes_findings_are_what_the_shipped_summaries_give():
    text = findings.README.read_text()
    assert findings.rewrite(text) == text, "README.md's findings differ: run python docs/findings.py"


def test_an_edited_readme_number_is_caught():
    text = findings.README.read_text()
    start, end = findings.markers("default")
    block = text.split(start)[1].split(end)[0]
    edited = block.replace("24.50", "24.60", 1)
    assert edited != block, "the default study's block quotes its D1 20 % location"
    assert findings.rewrite(text.replace(block, edited)) != text.replace(block, edited)


@pytest.mark.parametrize("study", list(findings.STUDIES))
def test_the_shipped_summary_is_this_codes(study):
    """Where the study has been run here (CI runs the README's first command before the tests),
    its summary's rows are the shipped ones: the README's numbers come from this code."""
    fresh = REPO / "results" / study / "summary.csv"
    if not fresh.exists():
        pytest.skip(f"{fresh.relative_to(REPO)} is not there: run snakemake -j2 first")
    shipped = findings.SHIPPED / study / "summary.csv"
    assert findings.read_summary(fresh) == findings.read_summary(shipped), (
        f"results/{study}/summary.csv differs from docs/summaries/{study}/summary.csv: "
        f"python docs/findings.py --copy {study}, then review the README"
    )
