"""How many damaged zones, where, how large and how sure: the deflection template with several zones.

On a simply supported (statically determinate) girder the bending moments do not depend on
the stiffness, so the unit-load theorem gives the static deflection change of several
damaged zones as the sum of each zone's own term (:mod:`vbishm.detection.deflection`):

    dw = sum_k A_k g(x_k) + B w_ref + e,    A_k = s'_k L_k / EI,

linear in the amplitudes once the centres x_k are chosen. A state's mean change from the
healthy baseline mean is fitted by this model with K = 1, 2, ... zones (every norm weighted
by sensor, as the single-zone fit's: :func:`vbishm.detection.deflection_noise.sensor_weights`):

1. **The fit for a given K** places the zones one at a time, each where its template adds the
   most explained squared norm with every amplitude positive, at least ``separation`` from
   the others (zones do not overlap), then moves each zone in turn to its best place given
   the others until no zone moves (a coordinate search over the candidates, which the
   greedy start alone would leave biased towards the zones' common centre of gravity).
2. **How many zones.** None where the family's existence test does not reject (no location
   without evidence). Otherwise one, and a further zone while the squared norm it adds
   exceeds the ``1 - false_zone_rate`` quantile of what the best admissible template adds to
   noise alone, given the zones already fitted. That noise is drawn as the threshold's is
   (:func:`vbishm.detection.deflection_noise.null_threshold`): Gaussian with the baseline's own
   sample covariance, scaled to a mean of ``n_test`` passages less a mean of ``n_baseline``,
   projected off the fitted zones and the nuisance term. Maximising over the candidates in
   the draws as in the data accounts for the search, so a second zone appears in a
   one-zone state at about the stated rate (Monte Carlo in ``tests/test_zones.py``).
3. **Intervals** by parametric bootstrap: the fitted model plus draws of that noise, refitted
   with the same K; the zones of each draw are paired with the fitted ones in order along the
   span, and the percentile interval of each centre and extent is reported. Coverage is
   checked by Monte Carlo against known truth.

References
----------
.. [1] Efron, B., Tibshirani, R. J. *An Introduction to the Bootstrap*, Chapman & Hall,
   1993, ch. 6 and 13 (parametric bootstrap, percentile intervals).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .pair_search import best_pair

SEPARATION_M = 3.0
"""Least distance between two zones' centres, m: closer templates are nearly collinear, and
zones of the default 1 m would touch."""

FALSE_ZONE_RATE = 0.05
"""Default probability that noise alone adds a zone to a fitted state (``detection.zones``)."""

MAX_ZONES = 3
"""Default largest number of zones tried (``detection.zones.max``)."""

NULL_DRAWS = 2000
"""Noise draws for each further zone's test."""

BOOTSTRAP_DRAWS = 200
"""Refits for the intervals: the 2.5 and 97.5 % points of 200 draws are each within about
+-1.5 percentage points of coverage of their true quantile (binomial)."""


@dataclass(frozen=True)
class ZoneSettings:
    """``detection.zones``: how many zones may be reported and how sure each must be.

    Attributes
    ----------
    max_zones : int
        Largest number of zones tried (0: no zone is reported).
    false_zone_rate : float
        Probability that noise alone adds a further zone.
    confidence : float
        Coverage of each centre's and extent's interval.
    separation_m : float
        Least distance between two zones' centres, m.
    """

    max_zones: int = MAX_ZONES
    false_zone_rate: float = FALSE_ZONE_RATE
    confidence: float = 0.95
    separation_m: float = SEPARATION_M

    @classmethod
    def from_config(cls, section: Mapping[str, Any]) -> ZoneSettings:
        """``detection.zones`` of a study config's ``detection`` section (defaults where absent)."""
        zones = section.get("zones", {})
        return cls(
            max_zones=int(zones.get("max", MAX_ZONES)),
            false_zone_rate=float(zones.get("false_zone_rate", FALSE_ZONE_RATE)),
            confidence=float(zones.get("confidence", 0.95)),
            separation_m=float(zones.get("separation", SEPARATION_M)),
        )


@dataclass(frozen=True, eq=False)
class Problem:
    """A state's mean change, reduced to what every fit of it needs: inner products.

    Index 0 of every array is the nuisance term (the baseline mean deflection), indices
    1..C the candidates' templates; all fits, the null draws and the bootstrap work on
    these (C + 1)-vectors, never on the (sensor x position) records again.

    Attributes
    ----------
    gram : ndarray (C + 1, C + 1)
        Inner products of the nuisance term and the templates over the recorded points.
    b : ndarray (C + 1,)
        Their inner products with the state's mean change.
    x : ndarray (C,)
        Candidate centres, m.
    noise : ndarray (C + 1, baseline observation)
        Inner products with the baseline passages' deviations from their mean, times
        sqrt((1/n_test + 1/n_baseline) / (n_baseline - 1)): ``noise @ z`` for standard normal
        ``z`` is a draw of ``b`` for a change of noise alone, with the baseline's own sample
        covariance (see :func:`vbishm.detection.deflection_noise.null_threshold`).
    norm : float
        The change's squared norm.
    """

    gram: np.ndarray
    b: np.ndarray
    x: np.ndarray
    noise: np.ndarray
    norm: float

    @classmethod
    def of(
        cls,
        change: np.ndarray,
        reference: np.ndarray,
        g: np.ndarray,
        x: np.ndarray,
        baseline: np.ndarray,
        n_test: int,
        weights: np.ndarray | None = None,
    ) -> Problem:
        """From (sensor, position) arrays: ``g`` is (candidate, sensor, position), ``baseline``
        (observation, sensor, position); points not recorded in the change, the reference or
        every baseline passage are left out. ``weights`` (sensor,) weight every array by
        sensor, as the family's fits do (:func:`vbishm.detection.deflection_noise.sensor_weights`)."""
        if weights is not None:
            w = np.asarray(weights, float)[:, None]
            change, reference, g, baseline = w * change, w * reference, w * g, w * baseline
        ok = np.isfinite(change) & np.isfinite(reference) & np.all(np.isfinite(baseline), axis=0)
        n_b = baseline.shape[0]
        basis = np.vstack([reference[ok][None, :], g[:, ok]])
        deviations = (baseline - np.nanmean(baseline, axis=0))[:, ok]
        scale = np.sqrt((1 / max(n_test, 1) + 1 / n_b) / (n_b - 1))
        y = change[ok]
        return cls(
            basis @ basis.T, basis @ y, np.asarray(x, float), scale * basis @ deviations.T, float(y @ y)
        )


@dataclass(frozen=True)
class Fit:
    """Zones fitted to one change: centres (m, ascending) and the candidates they are
    (``index`` into the problem's ``x``), amplitudes A_k, the nuisance B, and the squared norm
    the model explains."""

    centres: np.ndarray
    index: list[int]
    amplitudes: np.ndarray
    nuisance: float
    explained: float


def _rows(chosen: list[int]) -> list[int]:
    """Rows of the problem's arrays for the nuisance term and the chosen candidates."""
    return [0, *(c + 1 for c in chosen)]


def _solve(p: Problem, b: np.ndarray, chosen: list[int]) -> tuple[np.ndarray, float]:
    s = _rows(chosen)
    coef = np.linalg.solve(p.gram[np.ix_(s, s)], b[s])
    return coef, float(b[s] @ coef)


def _admissible(x: np.ndarray, chosen: list[int], separation: float) -> np.ndarray:
    ok = np.ones(x.size, bool)
    for c in chosen:
        ok &= np.abs(x - x[c]) >= separation
    return ok


def _projection(p: Problem, chosen: list[int]) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """W = M_SS^-1 M_S: and each template's squared norm off the span of S (its gain's denominator)."""
    s = _rows(chosen)
    w = np.linalg.solve(p.gram[np.ix_(s, s)], p.gram[s, 1:])
    den = np.diag(p.gram)[1:] - np.einsum("sc,sc->c", p.gram[s, 1:], w)
    return w, den, s


def _gains(p: Problem, b: np.ndarray, chosen: list[int], separation: float) -> np.ndarray:
    """The squared norm each candidate's template adds to the fit with ``chosen`` (columns of
    ``b`` are fitted alike); -inf where inadmissible or where its own direction is negative."""
    w, den, s = _projection(p, chosen)
    num = b[1:] - w.T @ b[s]
    ok = _admissible(p.x, chosen, separation) & (den > 0)
    if num.ndim > 1:
        ok = ok[:, None]
        den = den[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(ok & (num > 0), num**2 / np.where(den > 0, den, 1.0), -np.inf)


def _add(p: Problem, b: np.ndarray, chosen: list[int], separation: float, tries: int = 8) -> int | None:
    """The best admissible candidate whose joint fit keeps every amplitude positive."""
    gain = _gains(p, b, chosen, separation)
    for c in np.argsort(gain)[::-1][:tries]:
        if not np.isfinite(gain[c]):
            return None
        coef, _ = _solve(p, b, [*chosen, int(c)])
        if np.all(coef[1:] > 0):
            return int(c)
    return None


def fit(p: Problem, k: int, b: np.ndarray | None = None, separation: float = SEPARATION_M) -> Fit | None:
    """Fit ``k`` zones to the change whose products are ``b`` (the problem's by default): the
    best pair over every pair, further zones one at a time, then each zone moved to its best
    place given the others until none moves. None where fewer zones fit."""
    b = p.b if b is None else b
    if k == 1:
        c = _add(p, b, [], separation)
        chosen = [] if c is None else [c]
    else:
        chosen = best_pair(p.gram, b, p.x, separation) or []
        while chosen and len(chosen) < k:
            c = _add(p, b, chosen, separation)
            if c is None:
                break
            chosen.append(c)
    if len(chosen) < k:
        return None
    explained = _solve(p, b, chosen)[1]
    for _ in range(10 if k > 1 else 0):
        moved = False
        for j in range(k):
            others = chosen[:j] + chosen[j + 1 :]
            c = _add(p, b, others, separation)
            if c is not None and c != chosen[j]:
                trial = _solve(p, b, [*others, c])[1]
                if trial > explained:
                    chosen[j], explained, moved = c, trial, True
        if not moved:
            break
    order = sorted(chosen, key=lambda c: p.x[c])
    coef, explained = _solve(p, b, order)
    return Fit(p.x[order], order, coef[1:], float(coef[0]), explained)


def added_norm_null(
    p: Problem,
    fitted: Fit,
    rng: np.random.Generator,
    draws: int = NULL_DRAWS,
    separation: float = SEPARATION_M,
) -> np.ndarray:
    """What the best admissible further zone adds to noise alone, given ``fitted``'s zones: (draw,)."""
    b = p.noise @ rng.standard_normal((p.noise.shape[1], draws))
    gain = _gains(p, b, fitted.index, separation)
    return np.max(np.where(np.isfinite(gain), gain, 0.0), axis=0)


@dataclass(frozen=True)
class Zones:
    """A state's zones: the fit with the chosen number of zones, and each zone's interval.

    Attributes
    ----------
    fit : Fit or None
        None where no zone is reported (``reason`` says why).
    added : ndarray (tried,)
        Squared norm each further zone added, from the second zone on.
    limit : ndarray (tried,)
        The null quantile each was compared with.
    centre_interval, amplitude_interval : ndarray (zone, 2)
        Percentile intervals at ``confidence``.
    reason : str
        Why no zone is reported, or ``""``.
    """

    fit: Fit | None
    added: np.ndarray
    limit: np.ndarray
    centre_interval: np.ndarray
    amplitude_interval: np.ndarray
    reason: str = ""

    @property
    def count(self) -> int:
        return 0 if self.fit is None else int(self.fit.centres.size)


DEFAULT = ZoneSettings()
"""The defaults of ``detection.zones``."""


def _none(reason: str) -> Zones:
    empty = np.empty((0, 2))
    return Zones(None, np.empty(0), np.empty(0), empty, empty, reason)


def bootstrap(
    p: Problem,
    fitted: Fit,
    rng: np.random.Generator,
    confidence: float,
    draws: int = BOOTSTRAP_DRAWS,
    separation: float = SEPARATION_M,
) -> tuple[np.ndarray, np.ndarray]:
    """Percentile intervals (zone, 2) of the centres and amplitudes, by refitting the fitted
    model plus noise draws with the same number of zones."""
    k = fitted.centres.size
    s = _rows(fitted.index)
    model = p.gram[:, s] @ np.concatenate([[fitted.nuisance], fitted.amplitudes])
    noise = p.noise @ rng.standard_normal((p.noise.shape[1], draws))
    centres = np.full((draws, k), np.nan)
    amplitudes = np.full((draws, k), np.nan)
    for d in range(draws):
        f = fit(p, k, model + noise[:, d], separation)
        if f is not None:
            centres[d], amplitudes[d] = f.centres, f.amplitudes
    tail = 100 * (1 - confidence) / 2
    q = [tail, 100 - tail]
    centre_iv = np.nanpercentile(centres, q, axis=0).T
    amplitude_iv = np.nanpercentile(amplitudes, q, axis=0).T
    return resolution_floor(p, fitted, centre_iv, amplitude_iv)


def resolution_floor(
    p: Problem, fitted: Fit, centre_iv: np.ndarray, amplitude_iv: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Intervals (zone, 2) no narrower than the fit can resolve: the centres lie on the
    candidates' grid, so a true centre between two candidates is half a step from the one
    fitted, and each centre's interval holds at least ``centre +- step / 2``; each amplitude's
    holds the amplitudes refitted with that zone half a step either way (interpolated halfway to
    the refit at the next candidate, the other zones kept). Where the bootstrap's noise draws
    all return the same candidate (a large change), its percentile interval has no width at
    all, which no grid of finite step can claim."""
    centre_iv, amplitude_iv = centre_iv.copy(), amplitude_iv.copy()
    step = float(np.min(np.diff(p.x))) if p.x.size > 1 else 0.0
    for j, c in enumerate(fitted.centres):
        centre_iv[j] = [min(centre_iv[j, 0], c - step / 2), max(centre_iv[j, 1], c + step / 2)]
        a = fitted.amplitudes[j]
        near = [a]
        for shift in (-1, 1):
            i = fitted.index[j] + shift
            if 0 <= i < p.x.size:
                chosen = [*fitted.index[:j], i, *fitted.index[j + 1 :]]
                near.append((a + _solve(p, p.b, chosen)[0][1 + j]) / 2)
        amplitude_iv[j] = [min(amplitude_iv[j, 0], *near), max(amplitude_iv[j, 1], *near)]
    return centre_iv, amplitude_iv


MODEL_FLOOR = 1e-4
"""A further zone must add more than this fraction of the change's squared norm. Noise-free
changes have a null quantile of zero, and the short-zone template's own error (a zone's
flexibility loss spread over its length, not at its centre) leaves a residual of about 1e-6
of the squared norm for a 1 m zone: that is not a zone. A second zone a tenth the extent of
the first adds about 1e-2."""


def identify(
    p: Problem, established: bool, rng: np.random.Generator, settings: ZoneSettings = DEFAULT
) -> Zones:
    """The number of zones, their centres and amplitudes, and their intervals (see the module)."""
    max_zones, false_zone_rate = settings.max_zones, settings.false_zone_rate
    confidence, separation = settings.confidence, settings.separation_m
    if not established:
        return _none("no damage established")
    if max_zones < 1:
        return _none("no zone tried (detection.zones.max = 0)")
    first = _gains(p, p.b, [], separation)
    best = fit(p, 1, separation=separation) if np.max(first) > MODEL_FLOOR * p.norm else None
    if best is None:
        return _none("no template with a positive amplitude explains the change")
    added, limit = [], []
    for k in range(2, max_zones + 1):
        # the data's statistic is the null's: the best admissible template added to the zones
        # fitted so far, those held where they are
        gain = _gains(p, p.b, best.index, separation)
        null = added_norm_null(p, best, rng, separation=separation)
        added.append(float(np.max(gain)) if np.any(np.isfinite(gain)) else 0.0)
        limit.append(max(float(np.quantile(null, 1 - false_zone_rate)), MODEL_FLOOR * p.norm))
        more = fit(p, k, separation=separation) if added[-1] > limit[-1] else None
        if more is None:
            break
        best = more
    centre_iv, amp_iv = bootstrap(p, best, rng, confidence, separation=separation)
    return Zones(best, np.array(added), np.array(limit), centre_iv, amp_iv)


def match(found: np.ndarray, true: np.ndarray) -> np.ndarray:
    """For each true centre, the index of the found zone paired with it (-1: missed), pairing
    one to one so that the total distance is least (the assignment problem, solved exactly by
    ``scipy.optimize.linear_sum_assignment``: trying every assignment grows factorially)."""
    from scipy.optimize import linear_sum_assignment

    found, true = np.asarray(found, float), np.asarray(true, float)
    pairs = np.full(true.size, -1)
    if not found.size or not true.size:
        return pairs
    t_idx, f_idx = linear_sum_assignment(np.abs(true[:, None] - found[None, :]))
    pairs[t_idx] = f_idx
    return pairs
