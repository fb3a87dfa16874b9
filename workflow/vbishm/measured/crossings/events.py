"""Vehicle crossings found in a continuous record, and each one's speed, entry time and axles.

A monitoring system's logger records without pause; a passage is one vehicle's crossing. Two
steps, as bridge weigh-in-motion systems take them [1]_:

1. **Events** (:func:`find_events`): the trigger channel's quasi-static part (low-passed) is
   compared with its own noise (the median absolute deviation of the whole record, robust to
   the crossings in it while they fill less than half of it); every stretch above the
   threshold, with a window before and after, is an event, and stretches closer than
   ``merge`` seconds are one.
2. **Crossings** (:func:`identify`): within an event, the strain gauges' records are the
   moment lines of the girder (:func:`vbishm.simulation.bridge.statics.moment_lines`) under an
   unknown train of axles at one speed: for each trial speed, the axle loads on a grid of
   positions behind the front axle follow by non-negative least squares (Moses' algorithm
   with the axles unknown [2]_), the bridge's first modes' oscillation projected out of the fit
   (each mode's curvature at the gauges, its frequency under smooth envelopes). The speed
   with the least residual is the crossing's, the grid's loads in clusters are its axles, the
   front cluster gives the time the front axle reached the bridge.

What a girder's gauges resolve: the speed from the time the load takes between gauges at
known positions; the axles from the kinks their moment lines have under each load, which a
long span's gauges see only as slope changes of a few microstrain per second, so closely
spaced axles (a tandem or tridem group, 1.1-1.3 m) blur into one at highway speeds and 100 Hz.

References
----------
.. [1] X. Yu, C. S. Cai and L. Deng, "State-of-the-art review on bridge weigh-in-motion
   technology", *Adv. Struct. Eng.* 19(9), 1514-1530, 2016.
.. [2] F. Moses, "Weigh-in-motion system using instrumented bridges", *Transp. Eng. J. ASCE*
   105(3), 233-249, 1979.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vbishm.errors import ParameterError, require_positive
from vbishm.measured.crossings.axle_classes import AxleClass, classify


@dataclass(frozen=True)
class EventSpec:
    """How events are found and crossings identified.

    Parameters
    ----------
    cutoff : float
        The trigger's low-pass corner, Hz: its quasi-static part.
    threshold : float
        Noise standard deviations (1.4826 x the median absolute deviation) the quasi-static
        part must exceed.
    pre, post : float
        Seconds kept before the trigger rises and after it falls.
    merge : float
        Triggers closer than this (s) are one event.
    speeds : (float, float)
        The speeds searched, m/s.
    offset_step : float
        Spacing of the trial axle positions behind the front axle, m.
    max_length : float
        The longest vehicle, m (the trial positions reach this far behind the front axle).
    axle_merge : float
        Trial loads closer than this (m) are one axle.
    axle_share : float
        An axle carries at least this share of the vehicle's load (smaller clusters are the
        fit's noise).
    modes : int
        The bridge's modes whose oscillation is projected out of the fit.
    envelope : float
        Knot spacing of their amplitude envelopes, s.
    """

    cutoff: float = 1.0
    threshold: float = 10.0
    pre: float = 2.0
    post: float = 2.0
    merge: float = 1.0
    speeds: tuple[float, float] = (3.0, 40.0)
    offset_step: float = 0.25
    max_length: float = 25.0
    axle_merge: float = 0.6
    axle_share: float = 0.04
    modes: int = 3
    envelope: float = 1.0

    def __post_init__(self) -> None:
        for key in ("cutoff", "threshold", "offset_step", "max_length", "axle_merge", "envelope"):
            require_positive(f"events.{key}", getattr(self, key))
        lo, hi = (float(s) for s in self.speeds)
        if not 0 < lo < hi:
            raise ParameterError("events.speeds", self.speeds, "[min, max] m/s with 0 < min < max")
        object.__setattr__(self, "speeds", (lo, hi))


@dataclass(frozen=True, eq=False)
class Crossing:
    """One vehicle's crossing as the gauges saw it.

    Attributes
    ----------
    entry_time : float
        When its front axle reached the bridge's first support, s on the record's time axis.
    speed : float
        m/s; negative for a vehicle that entered at the far end.
    axle_offsets : ndarray
        Each axle's distance behind the front axle, m (0 first).
    axle_shares : ndarray
        Each axle's share of the vehicle's load.
    load : float
        The vehicle's load times the gauges' depth over EI (m/m per m of moment line: the
        weight in N where the record's strains are divided by depth / EI).
    residual : float
        The fit's residual RMS over the gauges' RMS.
    vehicle_class : str
        The class of the fleet whose axles fit best (:class:`AxleClass`), or "" where
        :func:`identify` was given none and found the axles unknown.
    """

    entry_time: float
    speed: float
    axle_offsets: np.ndarray
    axle_shares: np.ndarray
    load: float
    residual: float
    vehicle_class: str = ""

    @property
    def axles(self) -> int:
        return int(self.axle_offsets.size)


def quasi_static(signal: np.ndarray, rate: float, cutoff: float) -> np.ndarray:
    """A record's quasi-static part: zero-phase 4th-order Butterworth low-pass at ``cutoff`` Hz,
    the record's ends extended by their mirror images (an odd extension would lift a whole
    stretch by the first sample's noise, which the trigger takes for a crossing)."""
    from scipy.signal import butter, sosfiltfilt

    return sosfiltfilt(butter(4, cutoff, fs=rate, output="sos"), signal, axis=-1, padtype="even")


@dataclass(frozen=True)
class Event:
    """One event's samples: its window's first and last, and where its trigger rose."""

    first: int
    rise: int
    last: int


def find_events(trigger: np.ndarray, rate: float, spec: EventSpec = EventSpec()) -> list[Event]:
    """The events of a continuous record, in order.

    Parameters
    ----------
    trigger : ndarray (time,)
        The trigger channel (a gauge's strain or a deflection), any unit.
    rate : float
        Samples per second, Hz.
    spec : EventSpec
        The low-pass, the threshold, the windows.
    """
    qs = quasi_static(np.asarray(trigger, float), rate, spec.cutoff)
    centre = np.median(qs)
    noise = 1.4826 * np.median(np.abs(qs - centre))
    scale = max(noise, 1e-12 * max(float(np.abs(qs).max()), 1e-300))
    above = np.abs(qs - centre) > spec.threshold * scale
    edges = np.diff(np.r_[0, above.astype(np.int8), 0])
    rises, falls = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    events: list[list[int]] = []
    gap, pre, post = int(spec.merge * rate), int(round(spec.pre * rate)), int(round(spec.post * rate))
    for r, f in zip(rises, falls, strict=True):
        first, last = max(0, r - pre), min(qs.size - 1, f - 1 + post)
        if events and r - events[-1][3] <= gap:
            events[-1][2], events[-1][3] = last, f
        else:
            events.append([first, r, last, f])
    return [Event(a, r, b) for a, r, b, _ in events]


def identify(
    strain: np.ndarray,
    time: np.ndarray,
    rise: float,
    lines,
    mode_shapes: np.ndarray,
    frequencies: np.ndarray,
    spec: EventSpec = EventSpec(),
    classes: Sequence[AxleClass] = (),
) -> Crossing:
    """One event's crossing from its gauges' records (:func:`find_events` gives the events).

    Parameters
    ----------
    strain : ndarray (gauge, time)
        The gauges' strains over the event (m/m, or any unit proportional to it).
    time : ndarray (time,)
        s.
    rise : float
        When the event's trigger rose, s (:attr:`Event.rise`): the front axle entered at most a
        span's travel before and the rear axle at most ``max_length`` behind it.
    lines : MomentLines
        The gauges' moment lines (:func:`vbishm.simulation.bridge.statics.moment_lines`).
    mode_shapes : ndarray (gauge, mode)
        Each mode's curvature at the gauges (any scale).
    frequencies : ndarray (mode,)
        The modes' frequencies, Hz.
    spec : EventSpec
        The speeds searched, the grid of trial axles, the clusters.
    classes : sequence of AxleClass
        The fleet's classes: given, the crossing is the class whose axles fit best
        (:func:`vbishm.measured.crossings.axle_classes.classify`), its entry time from that fit; none,
        the axles are found unknown.
    """
    from scipy.optimize import minimize_scalar

    strain = np.asarray(strain, float)
    scale = float(np.sqrt(np.mean(strain**2))) or 1.0
    anchor = float(rise)
    # coarse: every trial speed, both directions, on a fifth of the samples and a 1 m grid
    coarse = _Problem(
        strain[:, ::COARSE] / scale, time[::COARSE], anchor, lines, mode_shapes, frequencies, spec, rounds=0
    )
    grid = np.arange(-lines.span, spec.max_length + 0.5, 1.0)
    lo, hi = spec.speeds
    trial = np.concatenate([-np.arange(hi, lo - 1e-9, -1.0), np.arange(lo, hi + 1e-9, 1.0)])
    best = trial[int(np.argmin([coarse.misfit(v, grid)[0] for v in trial]))]
    _, w = coarse.misfit(best, grid)
    loaded = grid[w > 0]
    # fine: every sample, the spec's grid around the coarse loads, the speed refined
    fine = _Problem(strain / scale, time, anchor, lines, mode_shapes, frequencies, spec, GAUGE_SCALE_ROUNDS)
    offsets = np.arange(loaded.min() - 3.0, loaded.max() + 3.0 + spec.offset_step / 2, spec.offset_step)
    v = float(
        minimize_scalar(
            lambda u: fine.misfit(u, offsets)[0], bounds=(best - 1.0, best + 1.0), method="bounded",
            options={"xatol": 1e-3},
        ).x
    )  # fmt: skip
    residual, w = fine.misfit(v, offsets)
    positions, shares = _axles(offsets, w, spec)
    front = positions[0]
    chosen = classify(fine, v, front, classes) if classes else None
    if chosen is not None:
        kind, front, residual, w = chosen
        return Crossing(
            entry_time=anchor + front / abs(v), speed=v, axle_offsets=np.asarray(kind.offsets),
            axle_shares=w / w.sum(), load=float(w.sum() * scale),
            residual=float(np.sqrt(residual / fine.y.size)), vehicle_class=kind.name,
        )  # fmt: skip
    return Crossing(
        entry_time=anchor + front / abs(v),
        speed=v,
        axle_offsets=positions - front,
        axle_shares=shares,
        load=float(w.sum() * scale),
        residual=float(np.sqrt(residual / fine.y.size)),
    )


COARSE = 5
"""The coarse speed search keeps every 5th sample."""
GAUGE_SCALE_ROUNDS = 2
"""Rounds of the gauges' own scale factors fitted in turn with the loads (:meth:`_Problem.misfit`),
in the fine search only: the coarse one's integer speeds need no more than the nearest, which
the refinement searches around."""


class _Problem:
    """One event's least-squares problem: the gauges' records with the modes' oscillation
    projected out, and the trial axles' moment lines at a trial speed."""

    def __init__(self, strain, time, anchor, lines, mode_shapes, frequencies, spec, rounds: int = 0):
        self.time, self.anchor, self.lines, self.rounds = time, anchor, lines, rounds
        dynamics = _dynamics(time, mode_shapes[:, : spec.modes], frequencies[: spec.modes], spec.envelope)
        self.q = np.linalg.qr(dynamics)[0]
        y = strain.reshape(-1)
        self.y = y - self.q @ (self.q.T @ y)
        self.strain = self.y.reshape(strain.shape)  # per gauge, the oscillation projected out

    def misfit(self, v: float, offsets: np.ndarray) -> tuple[float, np.ndarray]:
        """The squared residual and the non-negative loads on ``offsets`` at speed ``v``.

        Each gauge's lines are scaled by its own factor (their median 1), fitted in turns with
        the loads: a zone of lost stiffness at a gauge of a determinate girder scales that
        gauge's strain and leaves its shape, and an unscaled fit would take the misfit out of
        the speed and the entry (a 60 % zone at one of nine gauges biased the speed by 1.3 %)."""
        from scipy.optimize import nnls

        # the trial axle o reaches the first support at anchor + o / |v|
        travelled = abs(v) * (self.time[:, None] - self.anchor) - offsets[None, :]
        position = travelled if v > 0 else self.lines.span - travelled
        raw = self.lines(position)  # (gauge, time, offset)
        scale = np.ones(raw.shape[0])
        for _ in range(self.rounds + 1):
            a = (raw * scale[:, None, None]).reshape(-1, offsets.size)  # (gauge x time, offset)
            a = a - self.q @ (self.q.T @ a)
            w, norm = nnls(a, self.y, maxiter=20 * offsets.size)
            fitted = (raw @ w).reshape(raw.shape[0], -1)
            y = self.strain
            power = np.einsum("gt,gt->g", fitted, fitted)
            if not np.all(power > 0):
                break
            found = np.einsum("gt,gt->g", y, fitted) / power
            if not np.all(found > 0):
                break
            scale = found / np.median(found)
        return norm**2, w


def _dynamics(time: np.ndarray, shapes: np.ndarray, frequencies: np.ndarray, envelope: float) -> np.ndarray:
    """Each mode's oscillation at the gauges under hat envelopes: the columns projected out."""
    knots = np.arange(time[0], time[-1] + envelope, envelope)
    hats = np.maximum(0.0, 1.0 - np.abs(time[:, None] - knots[None, :]) / envelope)  # (time, knot)
    cols = []
    for shape, f in zip(shapes.T, frequencies, strict=True):
        for wave in (np.cos(2 * np.pi * f * time), np.sin(2 * np.pi * f * time)):
            cols.append((shape[:, None, None] * (hats * wave[:, None])[None]).reshape(-1, knots.size))
    return np.concatenate(cols, axis=1) if cols else np.zeros((shapes.shape[0] * time.size, 0))


def _axles(offsets: np.ndarray, w: np.ndarray, spec: EventSpec) -> tuple[np.ndarray, np.ndarray]:
    """Clusters of the trial loads: each axle's position (the cluster's centroid) and share."""
    total = float(w.sum())
    if total <= 0:
        return np.zeros(1), np.ones(1)
    clusters: list[list[int]] = []
    for i in np.flatnonzero(w > 0):
        if clusters and offsets[i] - offsets[clusters[-1][-1]] > spec.axle_merge:
            clusters.append([])
        if not clusters:
            clusters.append([])
        clusters[-1].append(i)
    kept = [c for c in clusters if w[c].sum() >= spec.axle_share * total] or [
        max(clusters, key=lambda c: w[c].sum())
    ]
    positions = np.array([np.average(offsets[c], weights=w[c]) for c in kept])
    shares = np.array([w[c].sum() for c in kept])
    return positions, shares / shares.sum()
