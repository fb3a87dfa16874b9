"""`python -m vbishm.design`: a study's own bound of each zone's centre and extent, before it runs.

The bound itself is tested against Monte Carlo in tests/test_bound.py; here, that the design
tool takes the study's settings where they belong (the noise ratio, the numbers of passages,
the severities) and refuses what its noise model does not cover, naming the key.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vbishm.errors import ParameterError
from vbishm.study.design import case_bounds, what_if
from vbishm.study.plan import Plan

REPO = Path(__file__).resolve().parents[1]
TINY = REPO / "tests" / "data" / "tiny.yaml"


@pytest.fixture(scope="module")
def tiny() -> dict:
    return Plan.from_file(TINY).config


def changed(cfg: dict, section: str, **values) -> dict:
    return {**cfg, section: {**cfg[section], **values}}


def sds(cfg: dict, cases=((10.0,), (12.0, 38.0))) -> np.ndarray:
    """Every case's centres' and extents' standard deviations, in that order."""
    found = case_bounds(cfg, cases, [0.4])
    return np.concatenate([np.r_[b.zones.centre_sd_m, b.zones.extent_sd_m] for b in found])


def test_the_bound_scales_with_the_noise_and_the_passages_as_a_mean_change_does(tiny):
    base = sds(tiny)
    np.testing.assert_allclose(sds(changed(tiny, "simulation", displacement_noise_ratio=0.04)) / base,
                               0.04 / tiny["simulation"]["displacement_noise_ratio"], rtol=1e-9)  # fmt: skip
    obs = tiny["observations"]
    more = changed(tiny, "observations", baseline=4 * obs["baseline"], test=4 * obs["test"])
    np.testing.assert_allclose(sds(more) / base, 0.5, rtol=1e-9)


def test_a_larger_zone_is_placed_better_and_severities_come_from_the_study(tiny):
    bounds = case_bounds(tiny, [(20.0,)])
    assert [b.severity for b in bounds] == list(tiny["damage"]["severities"])
    ordered = sorted(bounds, key=lambda b: b.severity)
    assert np.all(np.diff([b.zones.centre_sd_m[0] for b in ordered]) < 0)
    assert all(
        0 <= b.zones.within(1.5, 0.25) <= b.zones.within(1.5) <= b.zones.within(2.5) <= 1 for b in bounds
    )


def test_the_command_prints_the_functions_numbers():
    out = subprocess.run(
        [sys.executable, "-m", "vbishm.study.design", str(TINY), "10", "12+38", "--severity", "0.4"],
        capture_output=True, text=True, timeout=120, cwd=REPO,
    )  # fmt: skip
    assert out.returncode == 0, f"python -m vbishm.design failed:\n{out.stderr}"
    rows = [line.split(" | ") for line in out.stdout.splitlines() if line[:1].isdigit() and " | " in line]
    assert [r[0] for r in rows] == ["10", "12+38"], out.stdout
    found = case_bounds(Plan.from_file(TINY).config, [(10.0,), (12.0, 38.0)], [0.4])
    for r, b in zip(rows, found, strict=True):
        z = b.zones
        relative = 100 * z.extent_sd_m / np.asarray(z.extents_m)
        for column, expected in [(r[2], z.centre_sd_m), (r[3], relative)]:  # printed to 3 digits
            np.testing.assert_allclose([float(v) for v in column.split(" / ")], expected, rtol=5e-3)
        chances = [z.within(1.5), z.within(2.5), z.within(1.5, 0.25)]
        np.testing.assert_allclose([float(v) for v in r[4:]], chances, atol=6e-4)


@pytest.mark.parametrize(
    ("section", "values", "key"),
    [
        ("simulation", {"displacement_noise_ratio": 0.0}, "simulation.displacement_noise_ratio"),
        ("features", {"deflection": {"source": "acceleration", "cutoff": 1.0}}, "features.deflection.source"),
    ],
)
def test_what_the_noise_model_does_not_cover_is_refused_naming_the_key(tiny, section, values, key):
    with pytest.raises(ParameterError, match=key.replace(".", r"\.")):
        case_bounds(changed(tiny, section, **values), [(20.0,)])


def test_a_centre_off_the_span_is_refused(tiny):
    with pytest.raises(ParameterError, match="centre"):
        case_bounds(tiny, [(tiny["bridge"]["span"] + 1,)])
    out = subprocess.run(
        [sys.executable, "-m", "vbishm.study.design", str(TINY), "-3"],
        capture_output=True, text=True, timeout=120, cwd=REPO,
    )  # fmt: skip
    assert out.returncode != 0 and "centre" in out.stderr, f"a negative centre was not refused:\n{out.stderr}"


def test_what_if_adds_sensors_and_passages_as_the_config_would_have_them(tiny):
    """--add-sensor and --passages: the same numbers as the study's config edited by hand, a
    sensor near a zone narrows its bound, four times the passages halve it; a sensor off the
    span is refused, naming the key, as in the config."""
    span = tiny["bridge"]["span"]
    near = 0.1 * span
    edited = {**tiny, "sensors": sorted([*tiny["sensors"], near])}
    obs = tiny["observations"]
    edited["observations"] = {**obs, "baseline": 4 * obs["baseline"], "test": 4 * obs["test"]}
    np.testing.assert_allclose(
        sds(what_if(tiny, [near], (4 * obs["baseline"], 4 * obs["test"]))), sds(edited), rtol=1e-12
    )
    assert sds(what_if(tiny, [near]), cases=((near,),))[0] < sds(tiny, cases=((near,),))[0]
    with pytest.raises(ParameterError, match="sensors"):
        what_if(tiny, [span + 1])
    out = subprocess.run(
        [sys.executable, "-m", "vbishm.study.design", str(TINY), f"{near:g}", "--add-sensor", f"{near:g}",
         "--passages", str(4 * obs["baseline"]), str(4 * obs["test"]), "--severity", "0.4"],
        capture_output=True, text=True, timeout=120, cwd=REPO,
    )  # fmt: skip
    assert out.returncode == 0, f"python -m vbishm.design with a what-if failed:\n{out.stderr}"
    row = next(line.split(" | ") for line in out.stdout.splitlines() if line.startswith(f"{near:g} |"))
    expected = case_bounds(edited, [(near,)], [0.4])[0].zones.centre_sd_m[0]
    assert float(row[2]) == pytest.approx(expected, rel=5e-3), out.stdout
