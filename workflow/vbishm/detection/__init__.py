"""Detection: how far damaged passages' features lie from the healthy reference, and what follows.

- :mod:`.mahalanobis`: reference statistics, distances, thresholds, rates and AUC;
- :mod:`.compensation`: the weather taken out of the ARIMA family's distances;
- :mod:`.location`: the ARIMA family's location rules;
- :mod:`.deflection`, :mod:`.zones`, :mod:`.subspace`: the deflection family's existence,
  location and extent, its zones with their intervals, and its healthy directions;
- :mod:`.bound`: how well the records can place a zone at all (the Cramér-Rao bound);
- :mod:`.evidence`: when a state's passages establish damage;
- :mod:`.inputs`: a study's feature files read, checked and grouped by state;
- :mod:`.study`, :mod:`.variables`, :mod:`.deflection_variables`, :mod:`.by_class`: the
  detection dataset;
- :mod:`.summary`, :mod:`.detectability`, :mod:`.monitoring`: summary.csv, a grid's map,
  and the control chart of unknown records.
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
