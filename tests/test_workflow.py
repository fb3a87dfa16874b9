"""The Snakemake workflow on a tiny study: reproducible, to the contract, its report."""

import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from helpers.workflow import (
    REPO,
    TINY,
    assert_same_arrays,
    netcdf_arrays,
    planned_jobs,
    run_bounded,
    snakemake,
)

pytestmark = pytest.mark.workflow


def test_a_run_that_hangs_fails_within_its_timeout_with_a_message(tmp_path):
    """What every test's Snakemake gets: a hang (a status query that never answers) ends the test
    with what it waited for, and no process of the group is left running."""
    child = tmp_path / "child.pid"
    hang = (
        "import subprocess, time; p = subprocess.Popen(['sleep', '300']); "
        f"open({str(child)!r}, 'w').write(str(p.pid)); time.sleep(300)"
    )
    start = time.monotonic()
    with pytest.raises(AssertionError, match="a hanging job did not finish within 3 s and was killed"):
        run_bounded([sys.executable, "-c", hang], "a hanging job", 3.0)
    assert time.monotonic() - start < 60
    pid = int(child.read_text())
    for _ in range(50):  # the killed group's child is reaped by init shortly after
        if not Path(f"/proc/{pid}").exists() or "Z" in Path(f"/proc/{pid}/stat").read_text().split()[2]:
            break
        time.sleep(0.1)
    else:
        raise AssertionError(f"the hanging job's child {pid} is still running")


def test_j1_and_j2_give_bit_identical_files(studies):
    a = netcdf_arrays(studies["1"] / "results")
    b = netcdf_arrays(studies["2"] / "results")
    assert a.keys() == b.keys()
    assert any("detection.nc" in k for k in a)
    assert sum("passages" in k for k in a) == 4 + 2 * 2
    # a file per passage, and a store per state and role (healthy baseline and test, D1 test)
    assert sum("/deflection/" in k for k in a) == 4 + 2 * 2 + 3
    assert sum("/features/" in k and Path(k).stem.isdigit() for k in a) == 4 + 2 * 2
    assert_same_arrays(a, b)


def test_outputs_follow_the_contract(studies):
    import xarray as xr

    res = studies["2"] / "results" / "tiny"
    with xr.open_dataset(res / "passages/nominal/D1/0.4/test/000.nc") as ds:
        assert ds.acceleration.dims == ("sensor", "time")
        assert ds.acceleration.attrs["units"] == "m s-2"
        assert list(ds.sensor_x.values) == [12.5, 25.0, 37.5]
        assert ds.attrs["case"] == "D1" and ds.attrs["severity"] == 0.4
        assert ds.attrs["role"] == "test" and ds.attrs["bridge.span"] == 50.0
        assert "natural_frequency" in ds and "roughness" in ds
    with xr.open_dataset(res / "features/nominal/D1/0.4/test/000.nc") as ds:
        assert list(ds.term.values) == ["ar.L1", "ma.L1"]
        for name in ("const", "sigma2", "loglik", "aic", "bic", "converged", "adf_pvalue"):
            assert ds[name].dims == ("sensor",)
    with xr.open_dataset(res / "detection.nc") as ds:
        assert ds.mahalanobis_sq.dims == ("state", "observation", "sensor")
        assert list(ds.case.values) == ["healthy", "D1"]
        for name in ("damage_index", "threshold", "detection_rate", "auc"):
            assert name in ds
    summary = (res / "summary.csv").read_text()
    assert "detection_rate" in summary and "auc" in summary
    # the deflection family's zones: up to detection.zones.max, each with its columns
    assert "zones_deflection" in summary and "zone3_centre_high_m" in summary and "zone4_" not in summary
    for fig in (
        "existence", "location", "severity", "location_methods", "deflection_change", "zones",
        "passage_overview", "order_selection",
    ):  # fmt: skip
        assert (res / "figures" / f"{fig}.png").stat().st_size > 1000
    # warnings and progress land in the jobs' logs
    assert (res / "logs/features/nominal/D1/0.4/test/000.log").read_text().strip()


def test_report_gathers_the_figures_each_under_its_own_caption(studies, tmp_path):
    report = tmp_path / "report.html"
    snakemake(studies["2"], "--report", str(report))
    html = report.read_text()
    # one job draws all of a detection file's figures: each must still show its own caption
    captions = sorted((studies["2"] / "results/tiny/figures").glob("*.rst"))
    assert len(captions) >= 6, captions
    for caption in captions:
        heading = re.match(r"\*\*(.+?)\*\*", caption.read_text()).group(1)
        assert html.count(f"<strong>{heading}</strong>") == 1, (caption.name, heading)


CHROMIUM_FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    # this machine has no network: Chromium's own connections would be refused by the dozen
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


@pytest.fixture(scope="module")
def chromium():
    """Debian's headless Chromium (tests/browser/chromium.sh installs it if absent)."""
    pytest.importorskip("playwright", reason="pip install -e '.[test]'")
    found = subprocess.run(
        ["bash", str(REPO / "tests/browser/chromium.sh")], capture_output=True, text=True, timeout=900
    )
    if found.returncode == 3:
        pytest.skip(found.stderr.strip())
    assert found.returncode == 0, found.stderr
    return found.stdout.strip().splitlines()[-1]


def test_report_opens_on_the_answer_in_a_browser(studies, chromium, tmp_path):
    from playwright.sync_api import sync_playwright

    report = tmp_path / "report.html"
    snakemake(studies["2"], "--report", str(report))
    html = report.read_text()
    # each figure's own caption, with this study's numbers (the threshold of detection.nc)
    import xarray as xr

    with xr.open_dataset(studies["2"] / "results/tiny/detection.nc") as ds:
        s = int(np.argmin(np.abs(ds.sensor_x.values - TINY["detection"]["existence_sensor"])))
        threshold = float(ds.threshold.values[s])
    assert f"{threshold:.4g}" in html and "Passages above the line" in html
    from vbishm.detection.dataset.summary import read_summary

    rows = read_summary(studies["2"] / "results/tiny/summary.csv")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=CHROMIUM_FLAGS)
        try:
            for width, height in ((1280, 900), (1920, 1080)):
                page = browser.new_page(viewport={"width": width, "height": height})
                page.goto(report.as_uri())
                page.get_by_text("Study tiny: the answer").wait_for(timeout=30_000)
                page.wait_for_timeout(500)
                first_screen(page, rows, width, height)
                page.screenshot(path=str(tmp_path / f"first_screen_{width}.png"))
                page.close()
        finally:
            browser.close()


def first_screen(page, rows, width: int, height: int) -> None:
    """The verdict, the table and readable figures on the first screen, the page within the frame."""
    size = f"at {width} x {height}"

    def box(locator):
        b = locator.bounding_box()
        assert b, f"{locator} has no box {size}"
        return b

    def on_screen(locator, what):
        b = box(locator)
        assert b["y"] >= 0 and b["y"] + b["height"] <= height, f"{what} is off the first screen {size}: {b}"
        assert b["x"] >= 0 and b["x"] + b["width"] <= width, f"{what} is off the first screen {size}: {b}"

    # nothing wider than the viewport: no figure, legend or table cut at the right edge
    wide = page.evaluate(
        """() => [...document.querySelectorAll('*')].map(e => [e.tagName, e.getBoundingClientRect()])
            .filter(([t, r]) => r.width > 0 && r.right > document.documentElement.clientWidth + 1)
            .map(([t, r]) => `${t} ${Math.round(r.left)}-${Math.round(r.right)}`)"""
    )
    assert not wide, f"elements wider than the viewport {size}: {wide[:8]}"
    # Snakemake's report centres its landing page: the answer must start at its top, and the
    # graph of jobs come after it, not instead of it
    front = box(page.locator(".vb-front"))
    assert 0 <= front["y"] < 100, f"the page starts {front['y']:.0f} px down {size}"
    on_screen(page.get_by_text("Study tiny: the answer"), "the heading")
    more = page.locator(".vb-more img")
    for i in range(more.count()):
        b = box(more.nth(i))
        assert b["x"] + b["width"] <= width, f"figure {i} below the first runs off the page {size}"
    verdict = page.locator(".vb-verdict li")
    assert verdict.count() == len(rows), "one sentence per state"
    for i, r in enumerate(rows):
        text = verdict.nth(i).inner_text()
        name = "Healthy" if r["case"] == "healthy" else f"{r['case']} {float(r['severity']):.0%}"
        assert text.startswith(name), (text, name)
        assert ("false alarms" in text) if r["case"] == "healthy" else ("detect" in text), text
        on_screen(verdict.nth(i), f"the verdict on {name}")
    table = page.locator("table.vb-summary")
    assert table.count() == 1 and table.is_visible()
    on_screen(table, "the summary table")
    for heading in ("ARIMA", "centre (m)", "AUC"):
        assert table.get_by_text(heading).count() >= 1, f"the table's heading {heading!r}"
    figures = page.locator(".vb-row .vb-figures img")  # beside the table, on the first screen
    assert figures.count() >= 1
    # the method that works first, readable: at least 600 px wide and wholly on the first screen
    first = figures.nth(0)
    assert first.evaluate("i => i.complete && i.naturalWidth > 100"), "the first figure did not decode"
    assert box(first)["width"] >= 600, f"the first figure is {box(first)['width']:.0f} px wide {size}"
    on_screen(first, "the first figure")
    for i in range(figures.count()):
        assert box(figures.nth(i))["width"] >= 600, f"figure {i} is narrower than 600 px {size}"


def test_second_run_does_nothing(studies):
    assert planned_jobs(studies["2"]) == {}


def test_the_default_profile_is_loaded(studies):
    out = snakemake(studies["2"], "-n")
    assert "Using workflow specific profile profiles/default" in out.stdout + out.stderr
