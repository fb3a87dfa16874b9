"""Aggregation of feature files by state name, and the jobs' logging."""

import logging
import warnings
from types import SimpleNamespace

import numpy as np
import pytest

from vbishm.detection import inputs
from vbishm.detection.dataset import summary
from vbishm.detection.dataset.build import build_dataset
from vbishm.detection.mahalanobis import DetectionSettings
from vbishm.features.arima import ArimaFit, ArimaSpec
from vbishm.files import io
from vbishm.pipeline.job import job_log
from vbishm.states import HEALTHY_STATE, State

D1 = State("D1", 0.4, (25.0,), 1.0, 1.0)


def write(path, sensors, shift=0.0, seed=0, converged=True, state=HEALTHY_STATE, role="test"):
    rng = np.random.default_rng(seed + 1000 * int(shift))
    fits = [
        ArimaFit(rng.normal(shift, 1, 5), 0.0, 1.0, -100.0, 214.0, 230.0, converged, 500, "ok")
        for _ in sensors
    ]
    attrs = {"seed": seed, "case": state.case, "severity": state.severity, "role": role}
    io.write_features(path, np.asarray(sensors), fits, np.zeros(len(sensors)), ArimaSpec(), attrs)
    return str(path)


def test_mismatched_sensors_name_both_files(tmp_path):
    a = write(tmp_path / "a.nc", [12.5, 25.0], role="baseline")
    b = write(tmp_path / "b.nc", [12.5, 30.0])
    with pytest.raises(ValueError, match=r"b\.nc.*sensors.*a\.nc"):
        inputs.load_matrices([a], [b], [HEALTHY_STATE])


def make_study(tmp_path, sensors=(12.5, 25.0)):
    base = [write(tmp_path / f"b{i}.nc", sensors, seed=i, role="baseline") for i in range(12)]
    healthy = [write(tmp_path / f"h{i}.nc", sensors, seed=i) for i in range(7)]
    damaged = [write(tmp_path / f"d{i}.nc", sensors, shift=4.0, seed=i, state=D1) for i in range(6)]
    damaged.append(write(tmp_path / "d6.nc", sensors, shift=4.0, seed=6, converged=False, state=D1))
    return base, healthy, damaged


def test_dataset_and_summary_from_feature_files(tmp_path):
    base, healthy, damaged = make_study(tmp_path)
    mats = inputs.load_matrices(base, healthy + damaged, [HEALTHY_STATE, D1])
    ds = build_dataset(mats, DetectionSettings(), 25.0)
    io.write_dataset(ds, tmp_path / "detection.nc")
    summary.write_summary(ds, tmp_path / "summary.csv")
    out = io.open_dataset(tmp_path / "detection.nc")
    assert out.mahalanobis_sq.dims == ("state", "observation", "sensor")
    assert out.attrs["failed_test_fits"] == 2  # one passage, both sensors
    assert int(out.n_valid.sel(sensor=1)[1]) == 6
    assert float(out.detection_rate[1, 1]) == 1.0
    assert float(out.estimated_location[1]) in (12.5, 25.0)
    assert list(out.state_label.values) == ["healthy/0", "D1/0.4"]
    about = summary.table_about(tmp_path / "summary.csv")  # the sidecar, checked against the table
    assert about["failed_fits_excluded"] == {"test": 2, "baseline": 0}


def test_states_travel_by_name_not_by_order(tmp_path):
    """Shuffled files and states in another order give the same numbers per state name."""
    base, healthy, damaged = make_study(tmp_path)
    a = build_dataset(
        inputs.load_matrices(base, healthy + damaged, [HEALTHY_STATE, D1]), DetectionSettings(), 25.0
    )
    rng = np.random.default_rng(0)
    files = list(rng.permutation(healthy + damaged))
    b = build_dataset(inputs.load_matrices(base[::-1], files, [D1, HEALTHY_STATE]), DetectionSettings(), 25.0)
    assert list(b.case.values) == ["D1", "healthy"]
    for var in ("mahalanobis_sq", "damage_index", "detection_rate", "auc"):
        np.testing.assert_array_equal(a[var].values[::-1], b[var].values)
    np.testing.assert_array_equal(a.threshold.values, b.threshold.values)
    assert repr(summary.summary_rows(a)) == repr(summary.summary_rows(b)[::-1])  # NaN-safe


def test_a_file_of_no_study_state_is_named(tmp_path):
    base, healthy, damaged = make_study(tmp_path)
    with pytest.raises(ValueError, match=r"d0\.nc.*D1/0\.4"):
        inputs.load_matrices(base, healthy + damaged, [HEALTHY_STATE])


def test_job_log_captures_warnings_and_failures(tmp_path):
    log = tmp_path / "job.log"
    smk = SimpleNamespace(log=[str(log)])
    with job_log(smk) as logger:
        warnings.warn("Maximum Likelihood optimization failed to converge", stacklevel=1)
        logger.info("fitted")
    text = log.read_text()
    assert "failed to converge" in text and "fitted" in text
    with pytest.raises(RuntimeError), job_log(SimpleNamespace(log=[str(tmp_path / "bad.log")])):
        raise RuntimeError("boom")
    assert "boom" in (tmp_path / "bad.log").read_text()
    logging.getLogger().handlers.clear()
