"""Aggregation of a study's feature files into the detection dataset and its summary."""

from __future__ import annotations

import csv
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .detection import DetectionResult, DetectionSettings, detect, spearman_rho
from .io import atomic_path, read_features

IN_SAMPLE_NOTE = (
    "IN-SAMPLE reference (the seed paper's apparent protocol): the reference distribution "
    "is estimated from the healthy test passages themselves, whose roads the damaged sets "
    "share. Healthy distances are in-sample, their sum is fixed at (n-1)p, and any other "
    "data looks far; this is not an honest false-alarm estimate."
)


@dataclass(frozen=True)
class State:
    """One tested state: a damage case (or ``healthy``) at one severity."""

    case: str
    severity: float
    centres: tuple[float, ...] = ()
    length: float = 0.0


@dataclass(frozen=True, eq=False)
class ParameterMatrices:
    """Coefficients of a study, ready for :func:`vbishm.detection.detect`."""

    test: np.ndarray  # (state, observation, sensor, term)
    test_ok: np.ndarray
    baseline: np.ndarray  # (baseline observation, sensor, term)
    baseline_ok: np.ndarray
    sensor_x: np.ndarray
    terms: list[str]
    test_seeds: list[int]
    baseline_seeds: list[int]


def load_matrices(baseline_files: Sequence[str], test_files: Sequence[Sequence[str]]) -> ParameterMatrices:
    """Read the feature files: ``test_files[state][observation]``, every state the same seeds.

    Raises
    ------
    ValueError
        If a file's sensors or terms differ from the first file's (naming both).
    """
    first = None
    ref_x = ref_terms = None

    def load(path):
        nonlocal first, ref_x, ref_terms
        f = read_features(path)
        if first is None:
            first, ref_x, ref_terms = path, f["sensor_x"], f["term"]
        elif f["sensor_x"].shape != ref_x.shape or not np.allclose(f["sensor_x"], ref_x):
            raise ValueError(
                f"{path}: sensors {list(f['sensor_x'])} differ from {list(ref_x)} in {first}; "
                "every passage of a study must be recorded at the same sensors"
            )
        elif f["term"] != ref_terms:
            raise ValueError(f"{path}: terms {f['term']} differ from {ref_terms} in {first}")
        return f

    base = [load(p) for p in baseline_files]
    test = [[load(p) for p in files] for files in test_files]
    n_obs = {len(files) for files in test}
    if len(n_obs) != 1:
        raise ValueError("every state needs the same number of test passages")

    def stack(feats, key):
        return np.array([f[key] for f in feats])

    def seeds(feats):
        return [int(f["attrs"].get("seed", i)) for i, f in enumerate(feats)]

    return ParameterMatrices(
        test=np.array([stack(s, "coefficient") for s in test]),
        test_ok=np.array([stack(s, "converged") for s in test]).astype(bool),
        baseline=stack(base, "coefficient"),
        baseline_ok=stack(base, "converged").astype(bool),
        sensor_x=np.asarray(ref_x, dtype=float),
        terms=list(ref_terms),
        test_seeds=seeds(test[0]),
        baseline_seeds=seeds(base),
    )


def location_error(sensor_x: np.ndarray, index: np.ndarray, centres: Sequence[float]) -> tuple[float, float]:
    """(estimated location, distance to the nearest true centre), m; NaN without a centre."""
    if not centres or not np.any(np.isfinite(index)):
        return float("nan"), float("nan")
    est = float(sensor_x[int(np.nanargmax(index))])
    return est, float(min(abs(est - c) for c in centres))


def build_dataset(
    mats: ParameterMatrices,
    states: Sequence[State],
    settings: DetectionSettings,
    existence_sensor: float,
    attrs: Mapping[str, Any] | None = None,
):
    """Run detection and return it as the contract's xarray dataset."""
    import xarray as xr

    res: DetectionResult = detect(mats.test, mats.test_ok, mats.baseline, mats.baseline_ok, settings)
    n_state = len(states)
    est = np.full(n_state, np.nan)
    err = np.full(n_state, np.nan)
    est_ratio = np.full(n_state, np.nan)
    err_ratio = np.full(n_state, np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        # beyond the paper: sensors differ in their healthy scatter, so compare each
        # sensor's index with its own healthy-test index rather than across sensors
        ratio = res.damage_index / res.damage_index[0]
    for k, st in enumerate(states):
        est[k], err[k] = location_error(mats.sensor_x, res.damage_index[k], st.centres)
        est_ratio[k], err_ratio[k] = location_error(mats.sensor_x, ratio[k], st.centres)
    rho = np.full((n_state, mats.sensor_x.size), np.nan)
    for case in dict.fromkeys(st.case for st in states):
        idx = [k for k, st in enumerate(states) if st.case == case]
        if case == states[0].case or len(idx) < 2:
            continue
        # the healthy state is severity 0 of every case's severity curve
        rows = [0, *idx]
        sev = [states[k].severity for k in rows]
        for s in range(mats.sensor_x.size):
            rho[idx, s] = spearman_rho(sev, res.damage_index[rows, s])
    protocol = "in_sample" if settings.reference == "in_sample" else "held-out baseline"
    ds = xr.Dataset(
        {
            "mahalanobis_sq": (
                ("state", "observation", "sensor"),
                res.mahalanobis_sq,
                {
                    "units": "1",
                    "long_name": f"squared Mahalanobis distance from the reference ({protocol})",
                },
            ),
            "damage_index": (
                ("state", "sensor"),
                res.damage_index,
                {
                    "units": "1",
                    "long_name": "damage index: sum of squared distances over observations",
                },
            ),
            "threshold": (
                ("sensor",),
                res.threshold,
                {"units": "1", "long_name": "decision threshold on D^2"},
            ),
            "detection_rate": (
                ("state", "sensor"),
                res.detection_rate,
                {"units": "1", "long_name": "fraction of test passages above the threshold"},
            ),
            "auc": (
                ("state", "sensor"),
                res.auc,
                {
                    "units": "1",
                    "long_name": "ROC AUC of the state's D^2 against the healthy test set",
                },
            ),
            "n_valid": (
                ("state", "sensor"),
                res.n_valid,
                {"long_name": "converged test fits used"},
            ),
            "n_reference": (
                ("sensor",),
                res.n_reference,
                {"long_name": "converged reference fits used"},
            ),
            "reference_mahalanobis_sq": (
                ("reference_observation", "sensor"),
                res.reference_sq,
                {
                    "units": "1",
                    "long_name": "leave-one-out D^2 of the baseline passages"
                    if settings.reference == "baseline"
                    else "in-sample D^2 of the reference passages",
                },
            ),
            "estimated_location": (
                ("state",),
                est,
                {"units": "m", "long_name": "sensor with the largest damage index"},
            ),
            "location_error": (
                ("state",),
                err,
                {
                    "units": "m",
                    "long_name": "distance from the estimated location to the nearest damage centre",
                },
            ),
            "estimated_location_ratio": (
                ("state",),
                est_ratio,
                {
                    "units": "m",
                    "long_name": "sensor with the largest damage index relative to the healthy test set",
                },
            ),
            "location_ratio_error": (
                ("state",),
                err_ratio,
                {
                    "units": "m",
                    "long_name": "distance from the ratio-based location to the nearest damage centre",
                },
            ),
            "severity_spearman": (
                ("state", "sensor"),
                rho,
                {
                    "units": "1",
                    "long_name": "Spearman rho of damage index vs severity for the state's case",
                },
            ),
            "coefficient_test": (
                ("state", "observation", "sensor", "term"),
                mats.test,
                {"units": "1"},
            ),
            "coefficient_baseline": (
                ("baseline_observation", "sensor", "term"),
                mats.baseline,
                {"units": "1"},
            ),
        },
        coords={
            "case": ("state", [st.case for st in states]),
            "severity": (
                "state",
                [st.severity for st in states],
                {"units": "1", "long_name": "fraction of EI lost"},
            ),
            "damage_centres": ("state", [",".join(f"{c:g}" for c in st.centres) for st in states]),
            "damage_length": ("state", [float(st.length) for st in states], {"units": "m"}),
            "seed": ("observation", mats.test_seeds),
            "baseline_seed": ("baseline_observation", mats.baseline_seeds),
            "sensor_x": ("sensor", mats.sensor_x, {"units": "m", "long_name": "sensor position"}),
            "term": ("term", mats.terms),
        },
    )
    ds.attrs.update(
        {
            "title": "vbishm damage detection",
            "reference": settings.reference,
            "reference_protocol": IN_SAMPLE_NOTE if settings.reference == "in_sample" else protocol,
            "covariance": settings.covariance,
            "threshold_method": settings.threshold_method,
            "threshold_level": settings.level,
            "existence_sensor": float(existence_sensor),
            "failed_test_fits": int((~mats.test_ok).sum()),
            "failed_baseline_fits": int((~mats.baseline_ok).sum()),
            "notes": "; ".join(res.notes) if res.notes else "none",
            "Conventions": "CF-1.8",
            **(attrs or {}),
        }
    )
    return ds


def write_dataset(ds, path: str | os.PathLike) -> None:
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4")


SUMMARY_COLUMNS = (
    "case",
    "severity",
    "reference",
    "sensor_x",
    "n_valid",
    "threshold",
    "detection_rate",
    "false_alarm_rate",
    "auc",
    "damage_index",
    "estimated_location_m",
    "location_error_m",
    "estimated_location_ratio_m",
    "location_ratio_error_m",
    "severity_spearman_rho",
    "best_auc",
    "best_auc_sensor_x",
)


def summary_rows(ds) -> list[dict[str, Any]]:
    """One row per state at the existence sensor (plus its best sensor by AUC)."""
    s = int(np.argmin(np.abs(ds.sensor_x.values - ds.attrs["existence_sensor"])))
    rows = []
    healthy_rate = float(ds.detection_rate.values[0, s])
    for k in range(ds.sizes["state"]):
        auc = ds.auc.values[k]
        best = int(np.nanargmax(auc)) if k and np.any(np.isfinite(auc)) else s
        rows.append(
            {
                "case": str(ds.case.values[k]),
                "severity": float(ds.severity.values[k]),
                "reference": ds.attrs["reference"],
                "sensor_x": float(ds.sensor_x.values[s]),
                "n_valid": int(ds.n_valid.values[k, s]),
                "threshold": float(ds.threshold.values[s]),
                "detection_rate": float(ds.detection_rate.values[k, s]),
                "false_alarm_rate": healthy_rate,
                "auc": float(auc[s]),
                "damage_index": float(ds.damage_index.values[k, s]),
                "estimated_location_m": float(ds.estimated_location.values[k]),
                "location_error_m": float(ds.location_error.values[k]),
                "estimated_location_ratio_m": float(ds.estimated_location_ratio.values[k]),
                "location_ratio_error_m": float(ds.location_ratio_error.values[k]),
                "severity_spearman_rho": float(ds.severity_spearman.values[k, s]),
                "best_auc": float(auc[best]),
                "best_auc_sensor_x": float(ds.sensor_x.values[best]),
            }
        )
    return rows


def write_summary(ds, path: str | os.PathLike) -> None:
    """The per-state summary CSV; a header comment states protocol and failed fits."""
    rows = summary_rows(ds)
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as fh:
            # comment lines stay free of the separator, so any CSV reader that skips '#' works
            fh.write(f"# reference: {ds.attrs['reference_protocol']}\n".replace(",", ";"))
            fh.write(
                f"# threshold: {ds.attrs['threshold_method']} at level {ds.attrs['threshold_level']}; "
                f"failed fits excluded: {ds.attrs['failed_test_fits']} test and "
                f"{ds.attrs['failed_baseline_fits']} baseline\n"
            )
            if ds.attrs.get("notes", "none") != "none":
                fh.write(f"# notes: {ds.attrs['notes']}\n".replace(",", ";"))
            writer = csv.DictWriter(fh, fieldnames=SUMMARY_COLUMNS)
            writer.writeheader()
            for row in rows:
                writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})


def gather_cells(
    paths: Sequence[str], labels: Sequence[str], overrides: Sequence[Mapping[str, Any]], attrs=None
):
    """Stack per-cell detection files along ``cell`` (grid values as coordinates).

    Keeps what a detectability map needs: AUC and detection rate per state and
    sensor, the threshold, and the states' case, severity and damage length.
    """
    import xarray as xr

    parts = []
    for path in paths:
        with xr.open_dataset(path) as ds:
            parts.append(ds[["auc", "detection_rate", "threshold", "damage_index", "n_valid"]].load())
            first_attrs = dict(ds.attrs)
    out = xr.concat(parts, dim="cell", coords="minimal", compat="override")
    out = out.assign_coords(cell=("cell", list(labels)))
    for key in overrides[0] if overrides else {}:
        out = out.assign_coords({key.split(".")[-1]: ("cell", [float(o[key]) for o in overrides])})
    out.attrs.update(
        {
            "title": "vbishm detectability map",
            "grid_keys": ",".join(overrides[0]) if overrides else "",
            "existence_sensor": first_attrs["existence_sensor"],
            "reference": first_attrs["reference"],
            "threshold_method": first_attrs["threshold_method"],
            "threshold_level": first_attrs["threshold_level"],
            **(attrs or {}),
        }
    )
    return out
