"""Aggregation of feature files and the jobs' logging."""

import logging
import warnings
from types import SimpleNamespace

import numpy as np
import pytest

from vbishm import io, study
from vbishm.detection import DetectionSettings
from vbishm.features import ArimaFit, ArimaSpec
from vbishm.jobs import job_log


def write(path, sensors, shift=0.0, seed=0, converged=True):
    rng = np.random.default_rng(seed)
    fits = [
        ArimaFit(rng.normal(shift, 1, 5), 0.0, 1.0, -100.0, 214.0, 230.0, converged, 500, "ok")
        for _ in sensors
    ]
    io.write_features(path, np.asarray(sensors), fits, np.zeros(len(sensors)), ArimaSpec(), {"seed": seed})
    return str(path)


def test_mismatched_sensors_name_both_files(tmp_path):
    a = write(tmp_path / "a.nc", [12.5, 25.0])
    b = write(tmp_path / "b.nc", [12.5, 30.0])
    with pytest.raises(ValueError, match=r"b\.nc.*sensors.*a\.nc"):
        study.load_matrices([a], [[b]])


def test_dataset_and_summary_from_feature_files(tmp_path):
    import xarray as xr

    sensors = [12.5, 25.0]
    base = [write(tmp_path / f"b{i}.nc", sensors, seed=i) for i in range(12)]
    healthy = [write(tmp_path / f"h{i}.nc", sensors, seed=100 + i) for i in range(6)]
    damaged = [write(tmp_path / f"d{i}.nc", sensors, shift=4.0, seed=200 + i) for i in range(6)]
    damaged.append(write(tmp_path / "d6.nc", sensors, shift=4.0, seed=206, converged=False))
    healthy.append(write(tmp_path / "h6.nc", sensors, seed=106))
    states = [study.State("healthy", 0.0), study.State("D1", 0.4, (25.0,), 1.0)]
    mats = study.load_matrices(base, [healthy, damaged])
    ds = study.build_dataset(mats, states, DetectionSettings(), 25.0)
    study.write_dataset(ds, tmp_path / "detection.nc")
    study.write_summary(ds, tmp_path / "summary.csv")
    with xr.open_dataset(tmp_path / "detection.nc") as out:
        assert out.mahalanobis_sq.dims == ("state", "observation", "sensor")
        assert out.attrs["failed_test_fits"] == 2  # one passage, both sensors
        assert int(out.n_valid.sel(sensor=1)[1]) == 6
        assert float(out.detection_rate[1, 1]) == 1.0
        assert float(out.estimated_location[1]) in (12.5, 25.0)
    text = (tmp_path / "summary.csv").read_text()
    assert "failed fits excluded: 2 test" in text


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
