"""The feature file: the ARIMA fit of each sensor's record of one passage, checked on reading."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from vbishm.files.store import checked, flatten, require, set_attrs, variable, writing

if TYPE_CHECKING:
    from vbishm.features.arima import ArimaFit, ArimaSpec

FIT_VARIABLES = (
    # name, units, long_name (one value per sensor, from ArimaFit fields)
    ("const", "m s-2", "process mean (statsmodels const)"),
    ("sigma2", "m2 s-4", "innovation variance"),
    ("loglik", "1", "exact Gaussian log-likelihood"),
    ("aic", "1", "Akaike information criterion"),
    ("bic", "1", "Bayesian information criterion"),
)


def _strings(ds, name: str, dim: str, values, long_name: str) -> None:
    var = ds.createVariable(name, str, (dim,))
    var.long_name = long_name
    for i, v in enumerate(values):
        var[i] = v


def _per_sensor(ds, fits: list[ArimaFit], adf_pvalues: np.ndarray) -> None:
    """The fit statistics of a feature file, one value per sensor."""
    coord = {"coordinates": "sensor_x"}
    for name, units, long_name in FIT_VARIABLES:
        values = np.array([getattr(f, name) for f in fits], dtype=float)
        variable(ds, name, "f8", ("sensor",), values, units, long_name, **coord)
    adf = np.asarray(adf_pvalues, dtype=float)
    variable(
        ds,
        "adf_pvalue",
        "f8",
        ("sensor",),
        adf,
        "1",
        "augmented Dickey-Fuller p-value of the record",
        **coord,
    )
    converged = np.array([f.converged for f in fits], dtype="i1")
    flags = {"flag_values": np.array([0, 1], dtype="i1"), "flag_meanings": "failed converged", **coord}
    variable(
        ds, "converged", "i1", ("sensor",), converged, None, "optimiser converged (1) or not (0)", **flags
    )
    nobs = np.array([f.nobs for f in fits])
    variable(ds, "nobs", "i4", ("sensor",), nobs, None, "observations fitted", **coord)
    _strings(ds, "fit_message", "sensor", [f.message for f in fits], "optimiser report")


def write_features(
    path: str | os.PathLike,
    sensor_x: np.ndarray,
    fits: list[ArimaFit],
    adf_pvalues: np.ndarray,
    spec: ArimaSpec,
    attrs: Mapping[str, Any],
) -> None:
    """Store the ARIMA fits of one passage (one per sensor) as the contract's feature file."""
    with writing(path) as ds:
        ds.createDimension("sensor", len(fits))
        ds.createDimension("term", len(spec.terms))
        x = np.asarray(sensor_x)
        variable(ds, "sensor_x", "f8", ("sensor",), x, "m", "sensor position from the left support")
        _strings(ds, "term", "term", spec.terms, "ARIMA coefficient name (statsmodels convention)")
        coefficients = np.array([f.coefficients for f in fits])
        variable(
            ds, "coefficient", "f8", ("sensor", "term"), coefficients, "1", "ARIMA AR and MA coefficient",
            coordinates="sensor_x",
        )  # fmt: skip
        _per_sensor(ds, fits, adf_pvalues)
        set_attrs(ds, flatten(attrs))
        ds.setncattr("features.arima.order", np.asarray(spec.order, dtype="i4"))
        ds.setncattr("features.arima.engine", spec.engine)
        ds.setncattr("features.arima.trend", spec.trend)
        ds.Conventions = "CF-1.8"
        ds.title = "vbishm ARIMA features of one passage"


def read_features(path: str | os.PathLike) -> dict[str, Any]:
    """Arrays and attributes of one feature file (netCDF4, no xarray), checked
    (:func:`check_features`).

    Raises
    ------
    CorruptFileError
    """
    with checked(path) as ds:
        out = features_from(ds)
    check_features(path, out, out["attrs"])
    return out


def features_from(ds) -> dict[str, Any]:
    """What detection reads of an open feature file: sensors, terms, coefficients, flags, attributes."""
    out = {name: ds[name][:].copy() for name in ("sensor_x", "coefficient", "converged")}
    out["term"] = [str(t) for t in ds["term"][:]]
    out["attrs"] = {k: ds.getncattr(k) for k in ds.ncattrs()}
    return out


def check_features(path: str | os.PathLike, arrays: Mapping[str, Any], attrs: Mapping[str, Any]) -> None:
    """The range checks of ARIMA features (one passage's, or a store's stacked along a first axis).

    The coefficients of a stationary AR polynomial of order p (and of an invertible MA one)
    are bounded by the binomial coefficients, so by 2^max(p, q): a larger stored value is
    corruption, not a fit.

    Raises
    ------
    CorruptFileError
    """
    coef, conv, terms = arrays["coefficient"], arrays["converged"], arrays["term"]
    order = max(sum(t.startswith("ar.") for t in terms), sum(t.startswith("ma.") for t in terms))
    bound = 2.0**order * (1 + 1e-9)
    ok = ~np.isfinite(coef) | (np.abs(coef) <= bound)
    # messages are formatted only on failure: detection checks thousands of files
    if not np.all(ok):
        require(path, False, f"coefficient beyond the stationary/invertible bound {bound:g}")
    if not np.all(np.isin(conv, (0, 1))):
        require(path, False, f"converged flags {np.unique(conv)} are not 0/1")
    span = float(attrs.get("bridge.span", np.inf))
    x = arrays["sensor_x"]
    if not np.all((x > 0) & (x < span)):
        require(path, False, f"sensor_x {x} outside the span (0, {span}) m")
