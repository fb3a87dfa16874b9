"""Exact Gaussian likelihood of ARMA(p, q) with unknown mean, from the compiled kernel.

The arithmetic lives in ``_arma.c`` (built by ``pip install`` where a C compiler is found) and is called
through ctypes: a C library loads in milliseconds, where a JIT would cost every
Snakemake fit job a few tenths of a second of start-up. The model (statsmodels
/ R signs) is

    y_t - mu = sum_i phi_i (y_{t-i} - mu) + e_t + sum_j theta_j e_{t-j},  e_t ~ N(0, sigma2),

in Harvey's state-space form with r = max(p, q + 1) states, started from the
stationary distribution. The likelihood is concentrated in mu (GLS, by running
the filter on y and on a column of ones at once) and in sigma2, so the
optimiser only sees the p + q coefficients, through the partial-autocorrelation
transform that keeps them stationary and invertible. The optimiser is
Levenberg-Marquardt on the exact likelihood written as a sum of squares
(Ansley's device), inside the kernel: a fit makes no Python-level call per
iteration.

References
----------
.. [1] A. C. Harvey, *Forecasting, Structural Time Series Models and the Kalman Filter*,
   Cambridge University Press, 1989: the state-space form.
.. [2] C. F. Ansley, "An algorithm for the exact likelihood of a mixed autoregressive-moving
   average process", *Biometrika* 66(1), 59-65, 1979.
.. [3] O. Barndorff-Nielsen and G. Schou, "On the parametrization of autoregressive models
   by partial autocorrelations", *J. Multivariate Anal.* 3(4), 408-419, 1973.
.. [4] J. Durbin and S. J. Koopman, *Time Series Analysis by State Space Methods*, 2nd ed.,
   Oxford University Press, 2012.
"""

from __future__ import annotations

import ctypes
import hashlib
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

EXTRA_SOURCES = ("_arma.c",)
"""The compiled kernel's source: a job's code digest covers it (vbishm.pipeline.digests)."""
FTOL = 1e7 * 2.220446049250313e-16
"""Stop when an iteration reduces the cost by less than this fraction (scipy's L-BFGS-B default)."""
MAX_ORDER = 10
"""Largest p or q the kernel accepts (its state covariance is solved densely)."""

_D = ctypes.POINTER(ctypes.c_double)
_I = ctypes.c_int


class KernelUnavailable(RuntimeError):
    """The compiled kernel is missing or older than its source; says what to do."""


ADVICE = (
    "install a C compiler (gcc or clang with the Python headers; on Windows the MSVC build tools) "
    "and run `pip install -e .` again in this checkout, or set features.arima.engine: statsmodels"
)


def _library_path() -> Path:
    from importlib.util import find_spec

    spec = find_spec("vbishm.features._arma")
    if spec is None or not spec.origin:
        raise KernelUnavailable(f"the compiled ARIMA kernel (vbishm.features._arma) is not built: {ADVICE}")
    return Path(spec.origin)


@cache
def _lib() -> ctypes.CDLL:
    lib = ctypes.CDLL(str(_library_path()))
    lib.vb_source_hash.argtypes = []
    lib.vb_source_hash.restype = ctypes.c_char_p
    source = Path(__file__).with_name("_arma.c")
    if source.exists():  # a checkout or an editable install: the build must match the source
        built = lib.vb_source_hash().decode()
        current = hashlib.sha256(source.read_bytes()).hexdigest()
        if built != current:
            raise KernelUnavailable(
                f"the compiled ARIMA kernel is stale: {source} changed since it was built; {ADVICE}"
            )
    lib.vb_constrain.argtypes = [_D, _I, _I, _D, _D]
    lib.vb_constrain.restype = None
    lib.vb_fit_lm.argtypes = [_D, _I, _D, _I, _I, _I, ctypes.c_double, ctypes.c_double, _D]
    lib.vb_fit_lm.restype = _I
    return lib


def status() -> str | None:
    """None when the kernel loads and matches its source, else why not and what to do."""
    try:
        _lib()
    except (KernelUnavailable, OSError, AttributeError) as exc:
        return str(exc)
    return None


def _ptr(a: np.ndarray):
    return a.ctypes.data_as(_D)


def _vector(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def constrain(x: np.ndarray, p: int, q: int) -> tuple[np.ndarray, np.ndarray]:
    """Unconstrained vector -> (phi, theta), stationary AR and invertible MA."""
    x = _vector(x)
    phi, theta = np.zeros(p), np.zeros(q)
    _lib().vb_constrain(_ptr(x), p, q, _ptr(phi), _ptr(theta))
    return phi, theta


@dataclass(frozen=True, eq=False)
class LMResult:
    """Where Levenberg-Marquardt stopped.

    Attributes
    ----------
    x : ndarray (p + q,)
        Unconstrained parameters (see :func:`constrain`).
    loglik : float
        Exact log-likelihood, concentrated in ``mu`` and ``sigma2``.
    mu, sigma2 : float
        Process mean and innovation variance at ``x``.
    converged : bool
    iterations : int
    """

    x: np.ndarray
    loglik: float
    mu: float
    sigma2: float
    converged: bool
    iterations: int


def fit_lm(y: np.ndarray, x0: np.ndarray, p: int, q: int, max_iter: int, lam0: float = 1.0) -> LMResult:
    """Levenberg-Marquardt from ``x0``.

    The Jacobian of the residuals comes from forward differences every 4
    iterations (and after a failed step, and to confirm convergence), with
    Broyden rank-one updates in between: 2.6x faster than differences at every
    iteration, and on 60 passage records the optimum found differed on 6 (4 lower,
    by up to 11 loglik units, 2 higher, by up to 42): these surfaces are
    multimodal, and which local optimum a path reaches is not a property of the
    record alone. A large initial damping (1: gradient-like first steps) keeps the path in the
    start's basin, which on these multimodal surfaces found better optima than
    bold Gauss-Newton jumps (measured on 48 passage records: never below
    statsmodels' optimum, against 2 of 48 with 1e-3).
    """
    if max(p, q) > MAX_ORDER:
        raise ValueError(f"ARMA orders up to {MAX_ORDER} are supported, got p = {p}, q = {q}")
    y = _vector(y)
    x = _vector(x0).copy()
    out = np.zeros(5)
    if not _lib().vb_fit_lm(_ptr(y), y.size, _ptr(x), p, q, int(max_iter), lam0, FTOL, _ptr(out)):
        raise MemoryError("ARMA kernel could not allocate its work arrays")
    return LMResult(x, float(out[0]), float(out[1]), float(out[2]), bool(out[3]), int(out[4]))
