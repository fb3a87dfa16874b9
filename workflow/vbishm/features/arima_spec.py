"""The ARIMA model of one record: its spec (the ``features.arima`` section) and a fit's named result.

Both engines (:mod:`.arima` with the compiled kernel, and :mod:`.statsmodels_engine`, the
reference) build on these; :func:`vbishm.features.arima.fit` chooses between them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

ENGINES = ("kalman", "statsmodels")


class FeatureError(ValueError):
    """A record cannot be fitted at all (not a convergence failure)."""


@dataclass(frozen=True)
class ArimaSpec:
    """The contract's ``features.arima`` section.

    Parameters
    ----------
    order : (int, int, int)
        (p, d, q).
    trend : str
        ``"c"``: with a constant (the process mean for d = 0).
    engine : str
        ``"kalman"`` or ``"statsmodels"``.
    """

    order: tuple[int, int, int] = (3, 0, 2)
    trend: str = "c"
    engine: str = "kalman"

    @classmethod
    def from_config(cls, section: Mapping[str, Any]) -> ArimaSpec:
        """The ``features.arima`` section of a study config."""
        return cls(**{**section, "order": tuple(section["order"])})

    def __post_init__(self) -> None:
        from vbishm.errors import ParameterError

        order = tuple(int(v) for v in self.order)
        if (
            len(order) != 3
            or min(order) < 0
            or order[1] > 2
            or order[0] + order[2] == 0
            or max(order[0], order[2]) > 10
        ):
            raise ParameterError(
                "features.arima.order", self.order, "[p, d, q] with 0 <= p, q <= 10, p + q >= 1, d in 0..2"
            )
        object.__setattr__(self, "order", order)
        if self.trend != "c":
            raise ParameterError("features.arima.trend", self.trend, "'c' (a constant)")
        if self.engine not in ENGINES:
            raise ParameterError("features.arima.engine", self.engine, f"one of {ENGINES}")

    @property
    def terms(self) -> tuple[str, ...]:
        p, _, q = self.order
        return tuple(f"ar.L{i}" for i in range(1, p + 1)) + tuple(f"ma.L{j}" for j in range(1, q + 1))

    @property
    def n_params(self) -> int:
        """Counted in AIC/BIC as statsmodels does: coefficients, const and sigma2."""
        p, _, q = self.order
        return p + q + 2


@dataclass(frozen=True, eq=False)
class ArimaFit:
    """One fitted record.

    Attributes
    ----------
    coefficients : ndarray (p + q,)
        AR then MA coefficients.
    const : float
        Mean of the (differenced) process, record units.
    sigma2 : float
        Innovation variance, record units squared.
    loglik, aic, bic : float
        Exact Gaussian log-likelihood of the (differenced) record and criteria.
    converged : bool
    nobs : int
    message : str
        What the optimiser reported (and which start won).
    """

    coefficients: np.ndarray
    const: float
    sigma2: float
    loglik: float
    aic: float
    bic: float
    converged: bool
    nobs: int
    message: str = ""
    warnings: tuple[str, ...] = field(default=())


def minimum_samples(order: tuple[int, int, int]) -> int:
    """Shortest record that ARIMA ``order`` is fitted to: ten samples per parameter, 30 at least."""
    p, d, q = order
    return max(30, 10 * (p + q + 1)) + d


def criteria(loglik: float, nobs: int, spec: ArimaSpec) -> tuple[float, float]:
    k = spec.n_params
    return -2 * loglik + 2 * k, -2 * loglik + math.log(nobs) * k


def failed_fit(w: np.ndarray, spec: ArimaSpec, message: str) -> ArimaFit:
    p, _, q = spec.order
    return ArimaFit(
        coefficients=np.zeros(p + q),
        const=float(np.mean(w)),
        sigma2=float(np.var(w)),
        loglik=float("-inf"),
        aic=float("inf"),
        bic=float("inf"),
        converged=False,
        nobs=int(w.size),
        message=message,
    )
