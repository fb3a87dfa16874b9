"""The detector contract (fit, score, threshold) and the default detector, Mahalanobis.

A detector is a class: ``detector(**params)`` makes one, ``fit(baseline)`` learns the healthy
reference from the baseline's feature vectors only (rows: passages, columns: features),
``score(x)`` gives each row's anomaly score (higher is more anomalous) and
``threshold(level)`` the score a healthy passage stays below with probability ``level``, as
in scikit-learn's and PyOD's outlier detectors [1]_ [2]_. The workflow fits one per sensor.

The default, :class:`Mahalanobis`, is the ARIMA family's detection without its weather
compensation: the squared Mahalanobis distance from the baseline's mean and sample covariance
[3]_, thresholded at Hotelling's phase-II limit for a new observation [4]_.

References
----------
.. [1] F. Pedregosa et al., "Scikit-learn: machine learning in Python", *J. Mach. Learn. Res.*
   12, 2825-2830, 2011.
.. [2] Y. Zhao, Z. Nasrullah and Z. Li, "PyOD: a Python toolbox for scalable outlier
   detection", *J. Mach. Learn. Res.* 20(96), 1-7, 2019.
.. [3] P. C. Mahalanobis, "On the generalised distance in statistics", *Proc. Natl. Inst. Sci.
   India* 2(1), 49-55, 1936.
.. [4] N. D. Tracy, J. C. Young and R. L. Mason, "Multivariate control charts for individual
   observations", *J. Qual. Technol.* 24(2), 88-95, 1992.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from vbishm.detection.mahalanobis import DetectionSettings, covariance, f_threshold, mahalanobis_sq


class Mahalanobis:
    """Squared Mahalanobis distance from the baseline, with Hotelling's phase-II threshold.

    Parameters
    ----------
    covariance : str
        ``sample`` (unbiased) or ``ledoit_wolf`` (shrunk towards a scaled identity).
    """

    def __init__(self, covariance: str = "sample") -> None:
        self.covariance = covariance

    def fit(self, baseline: np.ndarray) -> Mahalanobis:
        """Learn the reference from ``baseline`` (n passages, p features), every value finite.

        Raises
        ------
        ValueError
            Fewer than p + 2 passages, or a singular covariance.
        """
        x = np.asarray(baseline, dtype=float)
        n, p = x.shape
        if n < p + 2:
            raise ValueError(f"{n} baseline passages for {p} features: at least {p + 2} are needed")
        self.mean_, self.cov_, self.n_, self.p_ = x.mean(axis=0), covariance(x, self.covariance), n, p
        np.linalg.cholesky(self.cov_)  # singular (a constant feature): refused here, not as NaN later
        return self

    def score(self, x: np.ndarray) -> np.ndarray:
        """D^2 of each row of ``x`` (m, p); NaN for a row with a NaN."""
        x = np.asarray(x, dtype=float)
        out = np.full(x.shape[0], np.nan)
        ok = np.all(np.isfinite(x), axis=1)
        if ok.any():
            out[ok] = mahalanobis_sq(x[ok], self.mean_, self.cov_)
        return out

    def threshold(self, level: float) -> float:
        """Hotelling's phase-II limit for one new observation at ``level``."""
        return f_threshold(self.n_, self.p_, level)


def as_distances(detector: type, params: Mapping[str, Any]) -> Callable[..., Any]:
    """A detector of the fit / score / threshold form as the built-in detection's per-sensor
    distances (:func:`vbishm.detection.mahalanobis.detect`'s ``distances``): fitted on the
    reference's rows of each sensor, its scores in place of D^2 and its threshold at the
    study's level; a sensor it cannot fit is left without distances, with the reason."""

    def sensor(
        test: np.ndarray, test_ok: np.ndarray, ref: np.ndarray, ok, settings: DetectionSettings, s: int
    ):
        try:
            fitted = detector(**dict(params)).fit(np.asarray(ref, dtype=float))
            shape = test.shape[:-1]
            scores = np.asarray(fitted.score(test.reshape(-1, test.shape[-1])), dtype=float).reshape(shape)
            threshold = float(fitted.threshold(settings.level))
            reference = np.asarray(fitted.score(ref), dtype=float)
        except Exception as exc:  # the sensor is left out, said in the notes
            return f"sensor {s}: {detector.__name__} could not fit or score ({type(exc).__name__}: {exc})"
        return np.where(test_ok, scores, np.nan), threshold, reference, 0

    return sensor
