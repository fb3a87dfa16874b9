"""The quasi-static deflection of a passage on a grid of vehicle positions (the location feature family).

A passage's displacement records (or its double-integrated accelerations) are
low-passed well below the bridge's first frequency, so that what remains is the
deck's static response to the moving axle loads; time is mapped to the front
axle's position with the passage's measured speed (as axle detectors or
weigh-in-motion give it, with an optional measurement error), and the records
are resampled on a fixed grid of front-axle positions. By Maxwell-Betti this
curve carries where the girder is softer (:mod:`vbishm.detection.deflection.fit`).

References
----------
.. [1] L. Frýba, *Vibration of Solids and Structures under Moving Loads*, 3rd ed., Thomas
   Telford, 1999.
.. [2] E. J. OBrien, M. J. Quilligan and R. Karoumi, "Calculating an influence line from
   direct measurements", *Proc. ICE Bridge Eng.* 159(1), 31-34, 2006.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from vbishm.errors import ParameterError

if TYPE_CHECKING:
    from vbishm.simulation.passage import PassageSetup

SOURCES = ("displacement", "acceleration")
CONDITIONING = ("auto", "none", "influence_line")


@dataclass(frozen=True)
class DeflectionSpec:
    """The contract's ``features.deflection`` section.

    Parameters
    ----------
    enabled : bool
        Compute this feature family.
    source : str
        ``displacement`` (displacement sensors: LVDT, laser, camera) or
        ``acceleration`` (double-integrated accelerations, for users without
        displacement sensors).
    cutoff : float
        Low-pass corner, Hz: well below the first bridge frequency.
    position_step : float
        Spacing of the front-axle position grid, m.
    speed_error : float
        Std of the speed measurement error, as a fraction of the speed.
    conditioning : str
        ``influence_line``: each passage re-expressed as the deflection of one reference load,
        from its own influence lines and its measured axles (:mod:`vbishm.features.influence`);
        ``none``: as recorded, under the study's one template vehicle; ``auto``: the first
        with a fleet, the second without.
    axle_load_error : float
        Std of a fleet passage's weigh-in-motion axle-load error, a fraction of each load.
    """

    enabled: bool = True
    source: str = "displacement"
    cutoff: float = 1.0
    position_step: float = 0.5
    speed_error: float = 0.0
    conditioning: str = "auto"
    axle_load_error: float = 0.05

    @classmethod
    def from_config(cls, section: Mapping[str, Any]) -> DeflectionSpec:
        """The ``features.deflection`` section of a study config."""
        return cls(**dict(section))

    def __post_init__(self) -> None:
        if self.source not in SOURCES:
            raise ParameterError("features.deflection.source", self.source, f"one of {SOURCES}")
        if not 0 < self.cutoff < np.inf:
            raise ParameterError("features.deflection.cutoff", self.cutoff, "a frequency > 0 Hz")
        if not 0 < self.position_step < np.inf:
            raise ParameterError("features.deflection.position_step", self.position_step, "a length > 0 m")
        if not 0 <= self.speed_error < 0.5:
            raise ParameterError("features.deflection.speed_error", self.speed_error, "in [0, 0.5)")
        if self.conditioning not in CONDITIONING:
            raise ParameterError(
                "features.deflection.conditioning", self.conditioning, f"one of {CONDITIONING}"
            )
        if not 0 <= self.axle_load_error < 0.5:
            raise ParameterError("features.deflection.axle_load_error", self.axle_load_error, "in [0, 0.5)")

    def conditioned(self, fleet: bool) -> bool:
        """Whether passages are re-expressed under the reference load (``auto``: with a fleet)."""
        return self.conditioning == "influence_line" or (self.conditioning == "auto" and fleet)


@dataclass(frozen=True)
class MeasuredVehicle:
    """What a deployment measures of a passage's vehicle: its speed (m/s) and its axles'
    offsets behind the front axle (m, <= 0) and loads (N).

    With other vehicles on the bridge (``traffic.flow``) their axles follow, each at deck
    position ``offsets[j] + rates[j] * a`` when the passage's front axle is at ``a``: its own
    axles have rate 1, a follower's its speed over the passage's, an opposing one's minus that.
    """

    speed: float
    offsets: tuple[float, ...]
    loads: tuple[float, ...]
    rates: tuple[float, ...] = ()
    """Empty: every axle is the passage's vehicle's (rate 1)."""

    def extent(self, span: float) -> float:
        """How far past the span the front axle is when the last axle leaves the bridge, m
        (the vehicle's length when it is alone)."""
        if not self.rates:
            return -min(self.offsets)
        past = [
            -c if r == 1 else ((span - c) / r if r > 0 else -c / r) - span
            for c, r in zip(self.offsets, self.rates, strict=True)
        ]
        return max(past)


def measured_vehicle(attrs: Mapping[str, Any], spec: DeflectionSpec, setup: PassageSetup) -> MeasuredVehicle:
    """A passage's vehicle as axle detectors and weigh-in-motion give it, from its file's attributes.

    The speed has its error (``speed_error``, the passage's ``speed_measurement`` stream). A
    fleet's passage has its own axles (:func:`measured_axles`); a single vehicle's axles are
    its nominal ones: what is known without weighing each passage.
    """
    speed = measured_speed(attrs, spec)
    if "passage_axle_loads" in attrs:
        seen = MeasuredVehicle(speed, *measured_axles(attrs, spec, speed))
        return with_companions(seen, attrs, spec, setup.bridge.span)
    nominal = setup.vehicle.system()
    return MeasuredVehicle(speed, tuple(map(float, nominal.offsets)), tuple(map(float, nominal.static_loads)))


def measured_speed(attrs: Mapping[str, Any], spec: DeflectionSpec) -> float:
    """A passage's speed as axle detectors give it, m/s: a simulation's true one times
    1 + ``speed_error`` x a standard normal draw from its ``speed_measurement`` stream; a
    measured record's as its manifest gives it."""
    from vbishm import streams

    if "source_file" in attrs:
        return float(attrs["passage_speed"])

    draw = (int(attrs["observations.seed"]), attrs["role"], int(attrs["seed"]))
    rng = np.random.default_rng(streams.passage(*draw, "speed_measurement"))
    return float(attrs["passage_speed"]) * (1 + spec.speed_error * rng.standard_normal())


def measured_axles(
    attrs: Mapping[str, Any], spec: DeflectionSpec, speed: float
) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(offsets, loads) of a fleet passage's axles as weighed in motion at measured ``speed``.

    Simulated: each load with its error (``axle_load_error``, the ``weigh_in_motion`` stream),
    the spacings as the measured speed times the axles' true intervals (so they share the
    speed's error). A measured record's are its manifest's, as they are.
    """
    from vbishm import streams

    loads = np.atleast_1d(np.asarray(attrs["passage_axle_loads"], float))
    spacings = np.atleast_1d(np.asarray(attrs["passage_axle_spacings"], float))
    if "source_file" not in attrs:
        spacings = spacings * speed / float(attrs["passage_speed"])
        draw = (int(attrs["observations.seed"]), attrs["role"], int(attrs["seed"]))
        wim = np.random.default_rng(streams.passage(*draw, "weigh_in_motion"))
        loads = loads * (1 + spec.axle_load_error * wim.standard_normal(loads.size))
    offsets = -np.concatenate([[0.0], np.cumsum(spacings)])
    return tuple(map(float, offsets)), tuple(map(float, loads))


def with_companions(
    seen: MeasuredVehicle, attrs: Mapping[str, Any], spec: DeflectionSpec, span: float
) -> MeasuredVehicle:
    """``seen`` with the axles of the passage's companions, as weighed in motion.

    Each companion's speed, spacings and loads carry errors as the passage's vehicle's do,
    from the passage's ``company_measurement`` stream (lanes in order); its entry time is
    the detectors' timestamp, taken as exact.
    """
    from vbishm import streams
    from vbishm.simulation.traffic import LANES

    lanes = [lane for lane in LANES if f"passage_{lane}_axle_loads" in attrs]
    if not lanes:
        return seen
    draw = (int(attrs["observations.seed"]), attrs["role"], int(attrs["seed"]))
    rng = np.random.default_rng(streams.passage(*draw, "company_measurement"))
    offsets, loads = list(seen.offsets), list(seen.loads)
    rates = [1.0] * len(offsets)
    for lane in lanes:
        true_speed = float(attrs[f"passage_{lane}_speed"])
        speed = true_speed * (1 + spec.speed_error * rng.standard_normal())
        own = np.atleast_1d(np.asarray(attrs[f"passage_{lane}_axle_loads"], float))
        spacings = np.atleast_1d(np.asarray(attrs[f"passage_{lane}_axle_spacings"], float))
        own = own * (1 + spec.axle_load_error * rng.standard_normal(own.size))
        behind = -np.concatenate([[0.0], np.cumsum(spacings * speed / true_speed)])
        # along its lane the axle is at speed (a / seen.speed - entry) + behind
        entry, rate = float(attrs[f"passage_{lane}_entry_time"]), speed / seen.speed
        if lane == "following":
            offsets += list(behind - speed * entry)
            rates += [rate] * own.size
        else:
            offsets += list(span + speed * entry - behind)
            rates += [-rate] * own.size
        loads += list(own)
    return MeasuredVehicle(
        seen.speed, tuple(map(float, offsets)), tuple(map(float, loads)), tuple(map(float, rates))
    )


def position_grid(span: float, wheelbase: float, step: float) -> np.ndarray:
    """Front-axle positions from the bridge entrance until the rear axle leaves, m."""
    n = int(np.floor((span + wheelbase) / step + 1e-9)) + 1
    return step * np.arange(n)


TAPER_END = 1.5
"""The low-pass's gain falls from 1 at (TAPER_END - 1) x its cutoff to 0 at TAPER_END x it: the
highest frequency a record keeps (:mod:`vbishm.study.design` bounds what that band can tell)."""


def lowpass(records: np.ndarray, sampling_rate: float, cutoff: float) -> np.ndarray:
    """Zero-phase low-pass along the last axis: a raised-cosine taper from 0.5 to 1.5 x ``cutoff``.

    The record is mirrored at both ends before the FFT, so the filter sees no
    jump where the record ends (the quasi-static deflection is near zero there,
    its slope is not).
    """
    n = records.shape[-1]
    padded = np.concatenate([records[..., ::-1], records, records[..., ::-1]], axis=-1)
    freq = np.fft.rfftfreq(padded.shape[-1], 1.0 / sampling_rate)
    gain = np.clip((TAPER_END * cutoff - freq) / cutoff, 0.0, 1.0)
    gain = 0.5 - 0.5 * np.cos(np.pi * gain)
    out = np.fft.irfft(np.fft.rfft(padded, axis=-1) * gain, n=padded.shape[-1], axis=-1)
    return out[..., n : 2 * n]


def double_integral(acceleration: np.ndarray, sampling_rate: float) -> np.ndarray:
    """Displacement from acceleration by two trapezoidal integrals, the bridge at rest at both ends.

    The deck is at rest before the front axle arrives (w = w' = 0 at t = 0); the
    linear drift that noise and the unknown end velocity leave is removed so that
    w = 0 at both ends, as the quasi-static deflection is once the vehicle has left.
    """
    dt = 1.0 / sampling_rate

    def integral(f):
        steps = np.cumsum(0.5 * (f[..., 1:] + f[..., :-1]) * dt, axis=-1)
        return np.concatenate([np.zeros(f.shape[:-1] + (1,)), steps], axis=-1)

    w = integral(integral(acceleration))
    ramp = np.linspace(0.0, 1.0, w.shape[-1])
    return w - w[..., -1:] * ramp


def quasi_static(
    records: np.ndarray,
    time: np.ndarray,
    speed: float,
    positions: np.ndarray,
    spec: DeflectionSpec,
) -> np.ndarray:
    """The low-passed deflection (sensor, position) at the front-axle ``positions``, m.

    Parameters
    ----------
    records : ndarray (sensor, time)
        Displacement (m) or, with ``spec.source == "acceleration"``, acceleration (m s-2).
    time : ndarray (time,)
        s, 0 when the front axle reaches the bridge.
    speed : float
        The speed the mapping uses (measured), m/s.
    positions : ndarray (position,)
        Front-axle positions, m; those the record does not reach are NaN.
    """
    fs = 1.0 / float(np.median(np.diff(time)))
    w = double_integral(records, fs) if spec.source == "acceleration" else records
    smooth = lowpass(w, fs, spec.cutoff)
    x = speed * time
    out = np.array([np.interp(positions, x, row, left=np.nan, right=np.nan) for row in smooth])
    return out
