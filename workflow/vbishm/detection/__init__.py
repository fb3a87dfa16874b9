"""Detection: how far damaged passages' features lie from the healthy reference, and what follows.

- :mod:`.mahalanobis`: reference statistics, distances, thresholds, rates and AUC;
- :mod:`.location`: the location rules;
- :mod:`.study`: a study's feature files grouped by state name, and the detection dataset.
"""

from .mahalanobis import (
    COVARIANCES,
    REFERENCES,
    THRESHOLDS,
    DetectionResult,
    DetectionSettings,
    covariance,
    detect,
    f_threshold,
    leave_one_out,
    mahalanobis_sq,
    roc_auc,
    spearman_rho,
    threshold,
)

__all__ = [
    "COVARIANCES",
    "REFERENCES",
    "THRESHOLDS",
    "DetectionResult",
    "DetectionSettings",
    "covariance",
    "detect",
    "f_threshold",
    "leave_one_out",
    "mahalanobis_sq",
    "roc_auc",
    "spearman_rho",
    "threshold",
]
