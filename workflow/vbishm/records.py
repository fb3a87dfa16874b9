"""A passage's records, the one type that both sources of passages give.

A simulation (:mod:`vbishm.simulation.passage`) and a measured record
(:mod:`vbishm.measured.ingest`) both give a :class:`Passage`, which the passage
file stores (:mod:`vbishm.files.passage_file`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class Passage:
    """One passage's records as a passage file stores them, whatever made them (a simulation or
    a measured record).

    Attributes
    ----------
    time : ndarray (n_time,)
        s, 0 when the front contact reaches the bridge.
    sensor_x : ndarray (n_sensor,)
        m.
    acceleration, displacement : ndarray (n_sensor, n_time)
        m s^-2 and m, upward positive, noise included.
    x_road, roughness : ndarray (n_road,)
        The profile the wheels saw, m.
    natural_frequency : ndarray (n_mode,)
        Hz, of the bridge in this state.
    speed, mass_factor : float
        This passage's speed (m/s) and the factor applied to the vehicle's mass.
    weather : PassageWeather or None
        When it happened and the deck's temperature; None at the study's one temperature.
    vehicle : PassageVehicle or None
        Which vehicle of a fleet crossed; None where a study has one vehicle.
    companions : tuple of PassageCompanion or None
        The other vehicles on the bridge during the record (a fleet with ``traffic.flow``);
        None where a study models no other vehicles.
    vehicle_records : VehicleRecords or None
        The crossing vehicle's own response at the sampling rate: a simulation's where
        ``simulation.vehicle_channels`` instruments it; None otherwise.
    strain : ndarray (n_sensor, n_time) or None
        Each sensor's strain gauge (m/m, tension positive, noise included): a simulation's where
        ``simulation.strain_gauge_depth`` places gauges, a measured record's where it has them;
        None otherwise.
    carried : CarriedChannels or None
        A measured record's force and inclination channels; None where it has none.
    wheel_deflection : ndarray (n_time,) or None
        The deck's deflection under the crossing vehicle's front wheel (m, upward positive, noise
        included; 0 off the deck): a simulation's where ``simulation.wheel_deflection``
        instruments it; None otherwise.
    """

    time: np.ndarray
    sensor_x: np.ndarray
    acceleration: np.ndarray
    displacement: np.ndarray
    x_road: np.ndarray
    roughness: np.ndarray
    natural_frequency: np.ndarray
    speed: float
    mass_factor: float
    weather: PassageWeather | None = None
    vehicle: PassageVehicle | None = None
    companions: tuple[PassageCompanion, ...] | None = None
    vehicle_records: VehicleRecords | None = None
    strain: np.ndarray | None = None
    carried: CarriedChannels | None = None
    wheel_deflection: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class CarriedChannels:
    """A measured record's channels that no family reads yet (force, inclination), kept.

    Attributes
    ----------
    names : tuple of str
        Each channel's alias (``force@0``).
    quantities, units : tuple of str
        Its quantity and SI unit (N, rad).
    x : ndarray (channel,)
        Its position from the left support, m.
    values : ndarray (channel, n_time)
        In its SI unit.
    """

    names: tuple[str, ...]
    quantities: tuple[str, ...]
    units: tuple[str, ...]
    x: np.ndarray
    values: np.ndarray


@dataclass(frozen=True, eq=False)
class VehicleRecords:
    """The crossing vehicle's own records on the passage's time axis: every DOF noise-free, and
    the instrumented ones as their accelerometers record them.

    Attributes
    ----------
    dof_names : tuple of str
        The vehicle's degrees of freedom (``mass``; ``body``, ``pitch``, ``axle1`` ...).
    displacement, acceleration : ndarray (dof, n_time)
        Each DOF's displacement from its static equilibrium on a level rigid road (m, rad for a
        pitch) and acceleration (m s^-2, rad s^-2), upward positive.
    contact_position : ndarray (contact, n_time)
        Where each contact (wheel) is along the deck, m from the first support.
    channels : tuple of str
        The DOFs instrumented (``simulation.vehicle_channels``), what a passage file stores.
    measured : ndarray (channel, n_time)
        Their accelerometers' records, noise included (m s^-2; rad s^-2 for a pitch).
    """

    dof_names: tuple[str, ...]
    displacement: np.ndarray
    acceleration: np.ndarray
    contact_position: np.ndarray
    channels: tuple[str, ...] = ()
    measured: np.ndarray | None = None


@dataclass(frozen=True)
class PassageWeather:
    """A passage's time in the campaign and the deck's temperature then.

    Attributes
    ----------
    time : str
        ISO 8601 date and time.
    days : float
        Days since the campaign's start.
    temperature, temperature_measured : float
        The deck's true temperature and what its sensor reads, °C.
    stiffness_factor : float
        EI(T) / EI at the reference temperature.
    """

    time: str
    days: float
    temperature: float
    temperature_measured: float
    stiffness_factor: float


@dataclass(frozen=True)
class PassageVehicle:
    """The vehicle of one passage of a fleet, as it truly was.

    Attributes
    ----------
    vehicle_class : str
        Its class's name in ``traffic.classes``.
    gross_weight : float
        N.
    axle_spacings : tuple of float
        From each axle to the next, m.
    axle_loads : tuple of float
        Static, N, front to rear.
    """

    vehicle_class: str
    gross_weight: float
    axle_spacings: tuple[float, ...]
    axle_loads: tuple[float, ...]


@dataclass(frozen=True)
class PassageCompanion:
    """Another vehicle on the bridge during a passage's record, as it truly was.

    Attributes
    ----------
    lane : str
        ``following`` (behind the passage's vehicle, in its lane) or ``opposing`` (the other
        lane, driving from the far end).
    vehicle : PassageVehicle
    speed : float
        m/s.
    entry_time : float
        s, when its front axle reached its lane's entrance (the passage's vehicle's: 0).
    """

    lane: str
    vehicle: PassageVehicle
    speed: float
    entry_time: float
