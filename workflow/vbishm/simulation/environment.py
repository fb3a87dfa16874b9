"""The weather: a study's temperature history, and the girder's stiffness at a temperature.

A study with an ``environment`` section spreads its passages over a monitoring
campaign; each passage happens at a time, the deck has a temperature then, and
the girder's flexural rigidity follows it. Without the section every passage
sees the one constant temperature at which ``bridge.flexural_rigidity`` is given.

Temperature (°C) at time t (days from the campaign's start, ``day0`` its day of
the year):

    T(t) = mean - A_s cos(2 pi (day0 + t - coldest_day) / 365.25)
                - A_d cos(2 pi (frac(t) - coldest_hour / 24)) + w(t),

a seasonal and a daily cycle with their minima at the stated day and hour, and
w an Ornstein-Uhlenbeck process (std ``weather_std``, correlation time
``weather_days``): the weather's departures from the cycles last a few days [1].
w is drawn on an hourly grid over the campaign from the study's own stream and
linearly interpolated, so a passage's temperature depends only on its time.

Stiffness (bilinear, the form measured on the Z24 bridge [2]):

    EI(T) = EI_ref [1 + c (T - T_ref) + c_f max(0, T_f - T)],

with c the fractional change of EI per °C (negative: a warm deck is softer), and
c_f a further stiffening per °C below the transition T_f (asphalt and a wet
deck freezing stiffen the deck). Damage stays a fraction of the local EI, so a
damaged zone follows the same factor. A temperature gradient through the deck,
thermal expansion and support stiffening are out of scope.

References
----------
.. [1] Sohn, H. (2007). Effects of environmental and operational variability on structural
   health monitoring. Phil. Trans. R. Soc. A 365, 539-560.
.. [2] Peeters, B., De Roeck, G. (2001). One-year monitoring of the Z24-Bridge:
   environmental effects versus damage events. Earthq. Eng. Struct. Dyn. 30, 149-171.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from vbishm import streams
from vbishm.errors import ParameterError, require_nonnegative, require_positive
from vbishm.records import PassageWeather

PHYSICAL_RANGE_C = (-60.0, 60.0)
"""°C: a deck temperature outside it is no weather a road bridge sees (the extremes of
the inhabited climates, with margin)."""
ENVELOPE_STDS = 4.0
"""The study's temperature envelope: both cycles' amplitudes and this many weather stds
about the mean (a 4-sigma excursion is expected about once in 15,000 independent hours)."""
HISTORY_STEP_DAYS = 1.0 / 24.0
"""Grid of the drawn weather noise: hourly, far shorter than its correlation time."""
YEAR_DAYS = 365.25


@dataclass(frozen=True)
class TemperatureModel:
    """The deck temperature's cycles and weather (the ``environment.temperature`` section).

    Parameters
    ----------
    mean : float
        Annual mean, °C.
    seasonal_amplitude, daily_amplitude : float
        Half the peak-to-peak swing of the seasonal and the daily cycle, °C.
    coldest_day : float
        Day of the year of the seasonal minimum (1 = 1 January).
    coldest_hour : float
        Hour of the day of the daily minimum.
    weather_std : float
        Std of the weather's departure from the cycles, °C.
    weather_days : float
        Its correlation time, days.
    sensor_noise : float
        Std of a temperature sensor's error, °C (the measured temperature).
    """

    mean: float = 10.0
    seasonal_amplitude: float = 10.0
    daily_amplitude: float = 4.0
    coldest_day: float = 20.0
    coldest_hour: float = 5.0
    weather_std: float = 3.0
    weather_days: float = 3.0
    sensor_noise: float = 0.2

    def __post_init__(self) -> None:
        lo, hi = PHYSICAL_RANGE_C
        if not lo <= float(self.mean) <= hi:
            raise ParameterError("environment.temperature.mean", self.mean, f"in [{lo:g}, {hi:g}] °C")
        for key in ("seasonal_amplitude", "daily_amplitude", "weather_std", "sensor_noise"):
            require_nonnegative(f"environment.temperature.{key}", getattr(self, key))
        require_positive("environment.temperature.weather_days", self.weather_days)
        if not 1 <= float(self.coldest_day) <= 366:
            raise ParameterError("environment.temperature.coldest_day", self.coldest_day, "in [1, 366]")
        if not 0 <= float(self.coldest_hour) < 24:
            raise ParameterError("environment.temperature.coldest_hour", self.coldest_hour, "in [0, 24)")
        low, high = self.envelope
        if low < lo or high > hi:
            raise ParameterError(
                "environment.temperature",
                {"envelope": [round(low, 1), round(high, 1)]},
                f"within the physical range [{lo:g}, {hi:g}] °C: the mean, both amplitudes and "
                f"{ENVELOPE_STDS:g} weather stds reach outside it",
            )

    @property
    def envelope(self) -> tuple[float, float]:
        """(lowest, highest) °C a passage of the study can be expected to see."""
        reach = self.seasonal_amplitude + self.daily_amplitude + ENVELOPE_STDS * self.weather_std
        return self.mean - reach, self.mean + reach

    def cycles(self, day_of_year: np.ndarray) -> np.ndarray:
        """The seasonal and daily cycles about the mean at fractional days of the year, °C.

        Parameters
        ----------
        day_of_year : ndarray
            Fractional days of the year (0 at 1 January, midnight).
        """
        d = np.asarray(day_of_year, float)
        seasonal = np.cos(2 * np.pi * (d - self.coldest_day) / YEAR_DAYS)
        daily = np.cos(2 * np.pi * (np.mod(d, 1.0) - self.coldest_hour / 24.0))
        return self.mean - self.seasonal_amplitude * seasonal - self.daily_amplitude * daily


SCHEDULES = ("random", "timeline")


@dataclass(frozen=True)
class Campaign:
    """When the passages happen: from ``start`` (an ISO date) for ``duration_days``.

    ``random``: each passage at a uniform time over the campaign (a parameter study: every set
    of passages spreads over the seasons). ``timeline``: a monitoring campaign, ``passages_per_day``
    in slots one after another; the baseline passages fill the first ``baseline_days`` (the
    healthy reference period) and the test passages follow from then, each at a uniform time
    within its slot.
    """

    start: str = "2025-01-01"
    duration_days: float = 365.0
    schedule: str = "random"
    passages_per_day: float = 2.0
    baseline_days: float = 0.0

    def __post_init__(self) -> None:
        try:
            dt.date.fromisoformat(str(self.start))
        except ValueError:
            raise ParameterError(
                "environment.campaign.start", self.start, "an ISO date, e.g. 2025-01-01"
            ) from None
        require_positive("environment.campaign.duration_days", self.duration_days)
        if self.schedule not in SCHEDULES:
            raise ParameterError("environment.campaign.schedule", self.schedule, f"one of {SCHEDULES}")
        require_positive("environment.campaign.passages_per_day", self.passages_per_day)
        require_nonnegative("environment.campaign.baseline_days", self.baseline_days)
        if not self.baseline_days < self.duration_days:
            raise ParameterError(
                "environment.campaign.baseline_days",
                self.baseline_days,
                f"less than duration_days = {self.duration_days:g} (the test passages follow it)",
            )

    def slot_day(self, role: str, index: int) -> float:
        """``timeline``: the day the slot of passage (role, index) starts.

        Parameters
        ----------
        role : str
            ``baseline`` or ``test``.
        index : int
            The passage index within its role.
        """
        start = 0.0 if role == "baseline" else self.baseline_days
        return start + int(index) / self.passages_per_day

    def test_index_from(self, day: float) -> int:
        """``timeline``: the first test passage whose slot starts at or after ``day``.

        Parameters
        ----------
        day : float
            Days from the campaign's start.
        """
        return max(0, int(np.ceil((float(day) - self.baseline_days) * self.passages_per_day - 1e-9)))

    @property
    def start_day_of_year(self) -> float:
        """Day of the year of the campaign's start (1 = 1 January), at midnight."""
        return float(dt.date.fromisoformat(str(self.start)).timetuple().tm_yday)

    def timestamp(self, t_days: float) -> str:
        """ISO 8601 time of ``t_days`` after the start, to the second.

        Parameters
        ----------
        t_days : float
            Days from the campaign's start.
        """
        start = dt.datetime.combine(dt.date.fromisoformat(str(self.start)), dt.time())
        return (start + dt.timedelta(days=float(t_days))).isoformat(timespec="seconds")


@dataclass(frozen=True)
class StiffnessModel:
    """EI as a function of temperature (the ``environment.stiffness`` section).

    Parameters
    ----------
    reference_temperature : float
        °C at which ``bridge.flexural_rigidity`` holds.
    coefficient : float
        dEI/EI per °C, 1/°C (negative: softer when warmer).
    transition : float
        °C below which the deck stiffens further.
    freezing_coefficient : float
        The further stiffening, dEI/EI per °C below ``transition`` (>= 0).
    """

    reference_temperature: float = 10.0
    coefficient: float = -0.003
    transition: float = 0.0
    freezing_coefficient: float = 0.0

    def __post_init__(self) -> None:
        lo, hi = PHYSICAL_RANGE_C
        for key in ("reference_temperature", "transition"):
            if not lo <= float(getattr(self, key)) <= hi:
                raise ParameterError(
                    f"environment.stiffness.{key}", getattr(self, key), f"in [{lo:g}, {hi:g}] °C"
                )
        require_nonnegative("environment.stiffness.freezing_coefficient", self.freezing_coefficient)
        if not np.isfinite(float(self.coefficient)):
            raise ParameterError("environment.stiffness.coefficient", self.coefficient, "a finite number")

    def factor(self, temperature: float | np.ndarray) -> np.ndarray:
        """EI(T) / EI_ref.

        Parameters
        ----------
        temperature : float or ndarray
            Deck temperature, °C.
        """
        t = np.asarray(temperature, float)
        return (
            1.0
            + self.coefficient * (t - self.reference_temperature)
            + self.freezing_coefficient * np.maximum(0.0, self.transition - t)
        )


@dataclass(frozen=True)
class Environment:
    """A study's weather: its temperature, its campaign and the stiffness it moves."""

    temperature: TemperatureModel = TemperatureModel()
    campaign: Campaign = Campaign()
    stiffness: StiffnessModel = StiffnessModel()

    def __post_init__(self) -> None:
        low, high = self.temperature.envelope
        # the factor is piecewise linear: its extremes over the envelope are at the ends or the kink
        probes = np.array([low, high, min(max(self.stiffness.transition, low), high)])
        worst = float(self.stiffness.factor(probes).min())
        if not worst > 0:
            raise ParameterError(
                "environment.stiffness.coefficient",
                self.stiffness.coefficient,
                f"a coefficient that keeps EI positive over the study's temperatures "
                f"[{low:.1f}, {high:.1f}] °C (EI(T)/EI_ref reaches {worst:.3g})",
            )

    @classmethod
    def from_config(cls, section: Mapping[str, Any]) -> Environment:
        """The ``environment`` section of a study config (the schema's defaults filled).

        Parameters
        ----------
        section : Mapping
            The ``environment`` section (the schema's defaults filled).
        """
        return cls(
            TemperatureModel(**dict(section.get("temperature", {}))),
            Campaign(**dict(section.get("campaign", {}))),
            StiffnessModel(**dict(section.get("stiffness", {}))),
        )

    def passage_time(self, rng: np.random.Generator, role: str, index: int) -> float:
        """A passage's time, days from the campaign's start (see :class:`Campaign`'s schedules).

        Parameters
        ----------
        rng : numpy.random.Generator
            The stream it draws from (:mod:`vbishm.streams`).
        role : str
            ``baseline`` or ``test``.
        index : int
            The passage index within its role.
        """
        c = self.campaign
        if c.schedule == "random":
            return float(rng.uniform(0.0, c.duration_days))
        return c.slot_day(role, index) + float(rng.uniform()) / c.passages_per_day

    def weather(self, rng: np.random.Generator) -> np.ndarray:
        """The weather's departure from the cycles on the hourly grid over the campaign, °C.

        An Ornstein-Uhlenbeck process sampled exactly: w_k = phi w_(k-1) + sqrt(1 - phi^2)
        sigma e_k, phi = exp(-step / tau), started from its stationary distribution.

        Parameters
        ----------
        rng : numpy.random.Generator
            The stream it draws from (:mod:`vbishm.streams`).
        """
        tm = self.temperature
        n = int(np.ceil(self.campaign.duration_days / HISTORY_STEP_DAYS)) + 2
        e = rng.standard_normal(n)
        phi = float(np.exp(-HISTORY_STEP_DAYS / tm.weather_days))
        shocks = np.sqrt(1 - phi**2) * tm.weather_std * e
        w = np.empty(n)
        w[0] = tm.weather_std * e[0]
        # a plain loop: 8,800 steps a year take milliseconds, and scipy stays out of the job
        for k in range(1, n):
            w[k] = phi * w[k - 1] + shocks[k]
        return w

    def temperature_at(self, t_days: float | np.ndarray, weather: np.ndarray) -> np.ndarray:
        """The deck temperature at ``t_days`` after the start, given the drawn ``weather``, °C.

        Parameters
        ----------
        t_days : float or ndarray
            Days from the campaign's start.
        weather : ndarray
            The study's hourly weather noise (:meth:`weather`), °C.
        """
        t = np.asarray(t_days, float)
        grid = HISTORY_STEP_DAYS * np.arange(weather.size)
        noise = np.interp(t, grid, weather)
        return self.temperature.cycles(self.campaign.start_day_of_year + t) + noise


def study_weather(environment: Environment, study_seed: int) -> np.ndarray:
    """The study's weather noise on its hourly grid (:meth:`Environment.weather`).

    Parameters
    ----------
    environment : Environment
        The campaign, the temperature model (°C) and EI(T).
    study_seed : int
        The study seed (:func:`vbishm.streams.weather`).
    """
    rng = np.random.default_rng(streams.weather(study_seed))
    return environment.weather(rng)


def passage_weather(environment: Environment, study_seed: int, role: str, index: int) -> PassageWeather:
    """When passage (role, index) happens, the deck's temperature then and what its sensor reads.

    Parameters
    ----------
    environment : Environment
        The campaign, the temperature model (°C) and EI(T).
    study_seed : int
        The study seed.
    role : str
        ``baseline`` or ``test``.
    index : int
        The passage index within its role.

    Returns
    -------
    PassageWeather
        Its time (ISO text, days), true and measured deck temperature (°C), EI factor.
    """
    rng = np.random.default_rng(streams.passage(study_seed, role, index, "time"))
    t = environment.passage_time(rng, role, index)
    true = float(environment.temperature_at(t, study_weather(environment, study_seed)))
    error = np.random.default_rng(streams.passage(study_seed, role, index, "temperature")).standard_normal()
    return PassageWeather(
        time=environment.campaign.timestamp(t),
        days=t,
        temperature=true,
        temperature_measured=true + environment.temperature.sensor_noise * float(error),
        stiffness_factor=float(environment.stiffness.factor(true)),
    )
