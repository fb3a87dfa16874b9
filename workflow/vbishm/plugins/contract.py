"""The feature-family contract: what a family is given of a passage, and what it must return.

A family is a function ``family(records, **params) -> Features`` of one passage's records
(:class:`Records`) and its parameters from the config, declared with :func:`feature_family`,
which records its name, its version, the channels it reads and whether it is deterministic.
The built-in ARIMA family meets it through :func:`vbishm.plugins.builtin.arima_coefficients`
(the conformance suite checks it as it checks a user's); a user's family is a package that registers it
under the ``vbishm.families`` entry-point group (``docs/extending.md``).

A family must not write files, draw random numbers other than from ``records.rng`` or read
any passage but the one it is given: the workflow caches each passage's features on its own
and reruns them only when the family's code or parameters change.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

CHANNELS = ("acceleration", "displacement", "vehicle_acceleration", "strain", "wheel_deflection")
"""The channels a family may read: accelerations (m s-2), displacements (m) and strains (m/m) per
sensor, the crossing vehicle's accelerations (m s-2) per instrumented DOF, and the deck's
deflection under its front wheel (m)."""


class PluginError(Exception):
    """A plug-in broke its contract; the message names the plug-in, the passage and what."""


@dataclass(frozen=True, eq=False)
class Records:
    """One passage's records as a family sees them.

    Attributes
    ----------
    time : ndarray (n_time,)
        s, 0 when the front axle reaches the bridge.
    sensor_x : ndarray (n_sensor,)
        Sensor positions from the left support, m.
    acceleration : ndarray (n_sensor, n_time) or None
        m s^-2, upward positive; None when the family did not declare the channel.
    displacement : ndarray (n_sensor, n_time) or None
        m, upward positive; None when the family did not declare the channel.
    speed : float
        The passage's speed, m/s (as the record states it).
    span : float
        The bridge's span, m.
    attrs : Mapping
        The passage file's attributes, read-only (its state, index and settings).
    vehicle_acceleration : ndarray (vehicle_channel, n_time) or None
        The crossing vehicle's instrumented DOFs' accelerations (drive-by records,
        ``simulation.vehicle_channels``), m s^-2 (rad s^-2 for a pitch); None when the family
        did not declare the channel.
    vehicle_channels : tuple of str
        The DOFs of those rows.
    strain : ndarray (n_sensor, n_time) or None
        m/m, tension positive (``simulation.strain_gauge_depth``, or a measured record's gauges);
        None when the family did not declare the channel.
    wheel_deflection : ndarray (n_time,) or None
        The deck's deflection under the crossing vehicle's front wheel (m, upward positive; 0 off
        the deck; ``simulation.wheel_deflection``); None when the family did not declare the channel.
    """

    time: np.ndarray
    sensor_x: np.ndarray
    acceleration: np.ndarray | None
    displacement: np.ndarray | None
    speed: float
    span: float
    attrs: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    vehicle_acceleration: np.ndarray | None = None
    vehicle_channels: tuple[str, ...] = ()
    strain: np.ndarray | None = None
    wheel_deflection: np.ndarray | None = None

    @property
    def sampling_rate(self) -> float:
        """Samples per second, Hz."""
        return float((self.time.size - 1) / (self.time[-1] - self.time[0]))

    def rng(self, seed: int = 0) -> np.random.Generator:
        """The one random generator a family may use: seeded by the passage's own identity
        (study seed, role, index), so that a rerun draws the same numbers."""
        from vbishm import streams

        role = str(self.attrs.get("role", "test"))
        role = role if role in streams.ROLES else "test"  # a monitored (unknown) record
        study_seed, index = int(self.attrs.get("observations.seed", 0)), int(self.attrs.get("seed", 0))
        return np.random.default_rng(streams.plugin(study_seed, role, index, seed))


@dataclass(frozen=True, eq=False)
class Features:
    """A family's answer for one passage: named features with units, per sensor.

    Attributes
    ----------
    names : tuple of str
        One per feature (column of ``values``).
    units : tuple of str
        The unit of each feature (UDUNITS text, ``1`` for none).
    values : ndarray (n_sensor, n_feature)
        One row per sensor of the passage, or a single row for a family ``per="passage"``.
        NaN marks a feature the record could not give (detection leaves that sensor out).
    """

    names: tuple[str, ...]
    units: tuple[str, ...]
    values: np.ndarray
    notes: Mapping[str, float] = field(default_factory=dict)
    """Per-passage numbers stored beside the features and not detected on (the record's
    resolution, say), by name."""


@dataclass(frozen=True)
class FamilyInfo:
    """What a family declares of itself."""

    name: str
    """Its name (``[a-z][a-z0-9_]*``), used for its folder and its results' columns."""
    version: str
    """Its own version: a change reruns its stage (as does an edit of its source)."""
    channels: tuple[str, ...] = ("acceleration",)
    """The channels it reads (:data:`CHANNELS`)."""
    deterministic: bool = True
    """Whether the same records always give the same features (else it draws from ``records.rng``)."""
    per: str = "sensor"
    """``sensor``: a row of features per sensor; ``passage``: one row for the passage."""
    check: Callable[..., None] | None = None
    """``check(sampling_rate, **params)``, called before any job: raises ValueError where the
    parameters ask what records at that rate cannot give (a band above the Nyquist frequency)."""
    locate: Callable[..., Any] | None = None
    """``locate(baseline, test, context)``, optional: where, how sure and how severe a zone is
    for each state, from the family's features (baseline (passage, sensor, feature), test
    (state, passage, sensor, feature), NaN-padded) and a
    :class:`vbishm.plugins.locators.LocateContext`; a sequence of
    :class:`vbishm.detection.strain.zone.StrainZone`, one per state, whose columns join the
    family's summary.csv (:data:`vbishm.detection.dataset.columns.LOCATED`)."""


def feature_family(
    name: str,
    version: str,
    channels: tuple[str, ...] = ("acceleration",),
    deterministic: bool = True,
    per: str = "sensor",
    check: Callable[..., None] | None = None,
    locate: Callable[..., Any] | None = None,
) -> Callable[[Callable[..., Features]], Callable[..., Features]]:
    """Declare a function a feature family: ``@feature_family("modal", "1.0", ("acceleration",))``.

    Parameters
    ----------
    name : str
        The family's name, ``[a-z][a-z0-9_]*``.
    version : str
        Its version; bump it when its results change.
    channels : tuple of str
        The channels of :data:`CHANNELS` it reads.
    deterministic : bool
        Whether it draws no random numbers (otherwise only from ``records.rng()``).
    per : str
        ``sensor`` or ``passage``.
    check : callable, optional
        ``check(sampling_rate, **params)``: the parameters' check against the records' rate
        before any job (:attr:`FamilyInfo.check`).
    locate : callable, optional
        ``locate(baseline, test, context)``: each state's zone from the features
        (:attr:`FamilyInfo.locate`).
    """
    info = FamilyInfo(name, version, tuple(channels), deterministic, per, check, locate)

    def declare(func: Callable[..., Features]) -> Callable[..., Features]:
        func.vbishm_family = info
        return func

    return declare
