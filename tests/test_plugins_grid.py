"""A plug-in family in a grid study, as a user runs it: each cell's features from that cell's own
passages, each cell detected, the cells gathered into the family's own detectability map."""

import copy

import numpy as np
import pytest
from helpers.workflow import TINY, env_with_path, make_workdir, snakemake
from scipy import stats

pytestmark = pytest.mark.workflow

PEAK = """
import numpy as np
from vbishm.plugins.contract import Features, feature_family


@feature_family("peak", "1")
def peak(records):
    '''Each sensor's largest |acceleration| and its RMS.'''
    a = records.acceleration
    values = np.c_[np.abs(a).max(axis=1), np.sqrt((a**2).mean(axis=1))]
    return Features(("peak", "rms"), ("m s-2", "m s-2"), values)
"""

NOISE = [0.01, 0.3]


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    cfg = copy.deepcopy(TINY)
    cfg["features"] = {**cfg["features"], "plugins": {"peak": {"family": "peak_family:peak"}}}
    # two keys, the first not the first in sorted order: the cells' labels keep the grid's order
    cfg["grid"] = {"vehicle.speed": [TINY["vehicle"]["speed"]], "simulation.noise_ratio": NOISE}
    wd = make_workdir(tmp_path_factory.mktemp("grid"), cfg)
    (wd / "peak_family.py").write_text(PEAK)
    run = snakemake(wd, "-j2", env=env_with_path(wd))
    (wd / "run.txt").write_text(run.stdout + run.stderr)
    return wd


def cells():
    return [f"speed={TINY['vehicle']['speed']:g},noise_ratio={n:g}" for n in NOISE]


def test_each_cells_features_are_a_direct_call_on_that_cells_passages(study):
    import sys

    sys.path.insert(0, str(study))
    try:
        from peak_family import peak

        from vbishm.files.passage_file import read_passage
        from vbishm.files.plugin_file import read_plugin_features
        from vbishm.plugins.run import records_of

        results = study / "results/tiny"
        values = {}
        for cell in cells():
            files = sorted((results / "plugin_peak" / cell).rglob("[0-9][0-9][0-9].nc"))
            assert len(files) == 4 + 2 * 2, cell
            for f in files:
                passage = read_passage(results / "passages" / f.relative_to(results / "plugin_peak"))
                direct = peak(records_of(passage, ("acceleration",)))
                assert np.array_equal(read_plugin_features(f)["value"], direct.values), f
            values[cell] = read_plugin_features(files[0])["value"]
        assert not np.array_equal(*values.values())  # each cell's own passages
    finally:
        sys.path.remove(str(study))


def test_the_familys_map_holds_each_cells_detection(study):
    """Each cell's AUC in the family's map is the Mann-Whitney AUC (scipy) of that cell's
    damaged against its healthy test distances at the existence sensor."""
    import xarray as xr

    results = study / "results/tiny"
    with xr.open_dataset(results / "plugins/peak/detectability.nc") as grid:
        assert [str(c) for c in grid.cell.values] == cells()
        assert grid.attrs["plugin.name"] == "peak"
        s = int(np.argmin(np.abs(grid.sensor_x.values - TINY["detection"]["existence_sensor"])))
        mapped = grid.auc.values[:, :, s]
    for i, cell in enumerate(cells()):
        with xr.open_dataset(results / f"cells/{cell}/plugins/peak/detection.nc") as ds:
            d2 = ds.mahalanobis_sq.values[:, :, s]
            healthy = [k for k, c in enumerate(ds.case.values) if str(c) == "healthy"][0]
            for k in range(ds.sizes["state"]):
                if k == healthy:
                    continue
                u = stats.mannwhitneyu(d2[k], d2[healthy]).statistic
                assert mapped[i, k] == pytest.approx(u / (d2[k].size * d2[healthy].size)), (cell, k)


def test_the_familys_map_figures_and_report_section(study, tmp_path):
    report = tmp_path / "report.html"
    snakemake(study, "--report", str(report), env=env_with_path(study))
    assert "Plug-in family peak" in report.read_text()
    figures = study / "results/tiny/plugins/peak/figures"
    for name in ("pod", "auc_map", "location_map_arima"):
        assert (figures / f"{name}.png").stat().st_size > 0, name
    assert not (figures / "location_map.png").exists()  # the deflection family's own
    assert "the plug-in family peak's features" in (figures / "auc_map.rst").read_text()
    section = (study / "results/tiny/plugins/peak/report.rst").read_text()
    assert "Plug-in family peak" in section and section.count("data:image/png;base64") == 2 * 3


def test_the_runs_last_lines_name_the_grids_files_as_they_are(study):
    """A grid study has no summary.csv of its own: the run names its maps, each one there."""
    import re

    said = re.search(r"Results in results/tiny/: (.*)", (study / "run.txt").read_text()).group(1)
    named = [n.strip() for n in said.split(",")]
    assert "summary.csv" not in named and "plugins/peak/detectability.nc" in named, named
    for name in named:
        if "*" not in name and "<cell>" not in name:
            assert (study / "results/tiny" / name).is_file(), name
    for cell in cells():
        assert (study / "results/tiny/cells" / cell / "summary.csv").is_file()


def test_the_scrub_calls_a_grid_studys_files_good(study):
    """Every file of a grid study with a plug-in, its maps' and cells' settings checked against
    the plan of its run record (whose cells must be labelled as the run labelled them)."""
    import subprocess
    import sys

    from helpers.workflow import REPO

    out = subprocess.run(
        [sys.executable, "-m", "vbishm.verify", "results/tiny"], cwd=study, capture_output=True, text=True,
        timeout=300, env=env_with_path(REPO / "workflow", study),
    )  # fmt: skip
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
