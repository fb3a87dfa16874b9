"""The README's and docs' findings are the shipped studies' numbers: generated from their summaries."""

import re
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "docs"))
import findings  # noqa: E402


def _block(text: str, name: str) -> str:
    start, end = findings.markers(name)
    return text.split(start)[1].split(end)[0]


@pytest.mark.parametrize("page", findings.PAGES, ids=lambda p: p.name)
def test_each_pages_findings_are_what_the_shipped_summaries_give(page):
    text = page.read_text()
    assert findings.rewrite(text) == text, f"{page.name}'s findings differ: run python docs/findings.py"


def test_every_block_is_on_exactly_one_page():
    for name in findings.BLOCKS:
        findings.page_of(name)


@pytest.mark.parametrize("name", list(findings.BLOCKS))
def test_an_edited_readme_number_is_caught(name):
    """Every number of every block is the summary's: changing any one of them is caught."""
    text = findings.page_of(name).read_text()
    block = _block(text, name)
    numbers = list(re.finditer(r"(?<![\w.])\d+\.\d+(?![\w.])", block))
    assert numbers, f"the {name} block quotes no decimal number"
    for m in numbers[:: max(1, len(numbers) // 8)]:
        edited = (
            block[: m.start()]
            + m.group().replace(m.group()[-1], str((int(m.group()[-1]) + 1) % 10))
            + block[m.end() :]
        )
        changed = text.replace(block, edited)
        assert findings.rewrite(changed) != changed, f"{name}: editing {m.group()} was not caught"


def test_a_block_without_its_end_marker_is_refused():
    text = findings.page_of("paper").read_text()
    with pytest.raises(SystemExit, match="no block"):
        findings.rewrite(text.replace(findings.markers("paper")[1], ""))


def test_the_campaign_configs_comments_give_the_readmes_commands():
    """config/campaign.yaml tells how to export it: the same monitor split as the README."""
    comments = findings.STUDIES["campaign-measured"].config.read_text()
    block = _block(findings.page_of("campaign").read_text(), "campaign")
    assert f"--monitor {findings.MONITOR}" in block
    assert f"--monitor {findings.MONITOR}" in comments, "config/campaign.yaml's comments give another export"
    assert "data/campaign" in comments and "examples/campaign" not in comments


def _kept():
    return [(s.name, f) for s in findings.STUDIES.values() for f in s.files]


@pytest.mark.parametrize(("study", "file"), _kept())
def test_every_kept_summary_is_there(study, file):
    assert (findings.SHIPPED / study / file).is_file(), f"docs/summaries/{study}/{file} is missing"


@pytest.mark.parametrize(("study", "file"), _kept())
def test_the_shipped_summary_is_this_codes(study, file):
    """Where the study has been run here (CI runs the README's first command, the default
    study, before the tests), its rows are the shipped ones: the README's numbers come from
    this code."""
    fresh = REPO / "results" / study / file
    if not fresh.exists():
        pytest.skip(f"{fresh.relative_to(REPO)} is not there: run the study first")
    shipped = findings.SHIPPED / study / file
    a, b = findings.read_summary(fresh), findings.read_summary(shipped, sealed=False)
    advice = f"python docs/findings.py --copy {study}, then review the README"
    assert [r.keys() for r in a] == [r.keys() for r in b], f"results/{study}/{file}: other columns; {advice}"
    for row, (x, y) in enumerate(zip(a, b, strict=True)):
        for key in x:
            assert same_value(x[key], y[key]), (
                f"results/{study}/{file} row {row} {key}: {x[key]} here, {y[key]} in docs/summaries; {advice}"
            )


SUMMARY_RTOL = 2e-3
"""Relative difference allowed between a kept summary's number and a fresh run's. A study is
bit-identical run to run on one machine (test_workflow checks -j1 against -j2), but another CPU
or library release moves the last bits of the simulated records (numpy and OpenBLAS pick their
kernels by CPU), and the ARIMA fits carry them much further: where the likelihood of
ARIMA(3,0,2) is nearly flat, the optimiser stops at another point of it. Measured here with
OpenBLAS told it runs on a Nehalem (OPENBLAS_CORETYPE) and numpy's AVX kernels off
(NPY_DISABLE_CPU_FEATURES): the default study's records 1.7e-11 apart; of its 1080 fits'
coefficient vectors (relative to each one's largest) half within 2e-8, one in a hundred beyond
3e-5, the most 2.6e-4, at log-likelihoods within 1e-5; its largest damage index 4.0e-4 (6203.85
against 6206.36). On the project's CI machine that index was 2.9e-4 off (6205.25 against
6203.46 kept then, before the modal analysis took its flexibility form). The allowance is five
times the largest seen; the README prints three digits. Not covered: the paper's study, whose
six-passage fits turn on the records' last digits (README), agrees only where it was run."""


def same_value(a: str, b: str) -> bool:
    try:
        x, y = float(a), float(b)
    except ValueError:
        return a == b
    return (x != x and y != y) or abs(x - y) <= SUMMARY_RTOL * max(abs(x), abs(y))


def test_the_summary_comparison_can_fail():
    near, far = f"{356.6 * (1 + SUMMARY_RTOL / 2):.6g}", f"{356.6 * (1 + 2 * SUMMARY_RTOL):.6g}"
    assert same_value("356.6", near) and same_value("nan", "nan") and same_value("D1", "D1")
    assert not same_value("356.6", far) and not same_value("nan", "0") and not same_value("D1", "D2")


def test_the_readmes_claim_on_near_support_intervals_holds():
    """The README says every near-support zone interval of the multiple-zone study contains the
    true centre: kept in step with the shipped summary."""
    rows = findings.STUDIES["multiple"].rows()
    checked = 0
    for r in rows:
        if r["case"] not in ("IN", "OUT"):
            continue
        for k in range(1, int(float(r["zones_deflection"])) + 1):
            true = float(r[f"zone{k}_true_centre_m"])
            if true == true:  # matched to a true zone
                assert float(r[f"zone{k}_centre_low_m"]) <= true <= float(r[f"zone{k}_centre_high_m"]), r
                checked += 1
    assert checked, "no near-support zone was found in the multiple-zone study"


def test_the_readme_is_short_and_its_links_lead_somewhere():
    """A newcomer reads the README top to bottom (under 300 lines); the reference pages it points
    to, and every page's relative links and images, exist."""
    readme = findings.README.read_text()
    assert len(readme.splitlines()) < 300
    pages = [findings.README, *sorted((REPO / "docs").glob("*.md"))]
    for page in pages:
        for target in re.findall(r"\]\(([^)#:]+)(?:#[^)]*)?\)", page.read_text()):
            assert (page.parent / target).exists(), f"{page.name} links to {target}, which is not there"
    for name in ("method", "findings", "running", "cluster", "measured", "reference", "speed", "validation"):
        assert f"(docs/{name}.md)" in readme, f"the README does not point to docs/{name}.md"


def test_the_traffic_pages_unconditioned_command_is_the_shipped_studys():
    import shlex

    import yaml

    page = findings.page_of("traffic").read_text()
    assert findings.TRAFFIC_COMMAND in page, "docs/findings.md gives another unconditioned command"
    words = shlex.split(findings.TRAFFIC_COMMAND)
    given = {k: yaml.safe_load(v) for k, v in (w.split("=", 1) for w in words[words.index("--config") + 1 :])}
    assert given == yaml.safe_load(findings.STUDIES["traffic-unconditioned"].overrides)


def test_the_two_span_study_gives_its_shipped_summary(tmp_path):
    """config/continuous.yaml (a minute's study) run as a user runs it, against the README's rows:
    the two-span numbers come from this code, not from an older run."""
    import yaml
    from helpers.workflow import make_workdir, snakemake

    cfg = yaml.safe_load((REPO / "config/continuous.yaml").read_text())
    wd = make_workdir(tmp_path / "study", cfg)
    snakemake(wd, "-j2", timeout=1200)
    for file in findings.STUDIES["continuous"].files:  # the strain family's beside the built-ins'
        fresh = findings.read_summary(wd / "results/continuous" / file)
        shipped = findings.read_summary(findings.SHIPPED / "continuous" / file, sealed=False)
        assert [r.keys() for r in fresh] == [r.keys() for r in shipped], file
        for x, y in zip(fresh, shipped, strict=True):
            assert all(same_value(x[k], y[k]) for k in x), (file, x["case"], x["severity"])


@pytest.mark.parametrize("study", ["driveby", "strain"])
def test_the_plugin_studies_give_their_shipped_summaries(tmp_path, study):
    """config/driveby.yaml and config/strain.yaml (under a minute each) run as a user runs them,
    against docs/findings.md's rows: the bridge's families beside the truck's, or the gauges'."""
    import yaml
    from helpers.workflow import make_workdir, snakemake

    wd = make_workdir(tmp_path / "study", yaml.safe_load((REPO / f"config/{study}.yaml").read_text()))
    snakemake(wd, "-j2", timeout=1200)
    for file in findings.STUDIES[study].files:
        fresh = findings.read_summary(wd / f"results/{study}" / file)
        shipped = findings.read_summary(findings.SHIPPED / study / file, sealed=False)
        assert [r.keys() for r in fresh] == [r.keys() for r in shipped], file
        for x, y in zip(fresh, shipped, strict=True):
            differ = {k: (x[k], y[k]) for k in x if not same_value(x[k], y[k])}
            assert not differ, (file, x["case"], x["severity"], "fresh, shipped:", differ)


def test_the_logger_example_gives_its_shipped_summaries(tmp_path):
    """docs/measured.md's logger commands run as a user types them (config/strain.yaml simulated,
    written as a logger's continuous files, split into crossings, the measured study run), against
    the page's rows: what the split found and what the families said of it."""
    import shlex
    import shutil

    import yaml
    from helpers.workflow import SNAKEMAKE, make_workdir, run_bounded

    wd = make_workdir(tmp_path / "study", yaml.safe_load((REPO / "config/strain.yaml").read_text()))
    shutil.copy2(REPO / "config/strain.yaml", wd / "config/strain.yaml")
    for command in findings.logger_commands():
        argv = shlex.split(command)
        argv[0] = {"snakemake": SNAKEMAKE, "python": sys.executable}[argv[0]]
        run = run_bounded(argv, command, timeout=1200, cwd=wd)
        assert run.returncode == 0, f"{command}:\n{run.stderr[-3000:]}"
    for file in findings.STUDIES["strain-logger"].files:
        fresh = findings.read_summary(wd / "results/strain-logger" / file)
        shipped = findings.read_summary(findings.SHIPPED / "strain-logger" / file, sealed=False)
        assert [r.keys() for r in fresh] == [r.keys() for r in shipped], file
        for x, y in zip(fresh, shipped, strict=True):
            assert all(same_value(x[k], y[k]) for k in x), (file, x)
