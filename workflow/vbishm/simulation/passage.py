"""One passage of a vehicle over the bridge: from parameters and a seed to sensor records.

Random streams: every draw comes from the study seed through :mod:`vbishm.streams` (never
global state): a passage's road phases (when ``roughness.per_passage``), its speed and mass
draws (or, with a fleet, its vehicle's class, weight and speed), its sensor noise, its time
in the campaign and its temperature sensor's error are its own streams
(:func:`vbishm.streams.passage`); the study's single road (``per_passage: false``) and its
weather are the study's (:func:`vbishm.streams.road`, :func:`vbishm.streams.weather`).

So every state (healthy or damaged) crossed with the same test index sees the
same road, speed, mass and noise draws (common random numbers), and adding
passages never changes existing ones.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from vbishm import streams
from vbishm.errors import ParameterError
from vbishm.records import Passage, PassageVehicle
from vbishm.simulation.bridge.elements import hermite_basis
from vbishm.simulation.bridge.flexibility import state_flexibility
from vbishm.simulation.bridge.girder import Bridge, DamageZone, element_rigidities
from vbishm.simulation.bridge.modes import modal_analysis
from vbishm.simulation.bridge.statics import moment_lines
from vbishm.simulation.bridge.supports import RIGID
from vbishm.simulation.contacts import contact_loads
from vbishm.simulation.environment import Environment, passage_weather
from vbishm.simulation.interaction import Crossing, integrate_event
from vbishm.simulation.recording import (
    measured_channels,
    sensor_records,
    strain_records,
    vehicle_records,
    wheel_deflection_record,
)
from vbishm.simulation.roughness import RoadProfile, Roughness, road_profile
from vbishm.simulation.sampling import add_noise, filter_half_length
from vbishm.simulation.settings import Operation, Simulation
from vbishm.simulation.traffic import Companion, Traffic, as_recorded, recorded_companion
from vbishm.simulation.vehicle import HalfCar, VehicleModel

ROAD_GRID = 0.01
"""Spacing of the stored roughness profile, m."""


@dataclass(frozen=True)
class PassageSetup:
    """Everything that defines the passages of a study, bar the damage state and seed."""

    bridge: Bridge = field(default_factory=Bridge)
    vehicle: VehicleModel = field(default_factory=HalfCar)
    operation: Operation = field(default_factory=Operation)
    roughness: Roughness = field(default_factory=Roughness)
    simulation: Simulation = field(default_factory=Simulation)
    sensors: tuple[float, ...] = (5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0)
    environment: Environment | None = None
    """The weather; None: one constant temperature, at which ``bridge`` holds."""
    traffic: Traffic | None = None
    """A fleet; None: every passage is ``vehicle`` at ``operation``'s speeds and masses. With a
    fleet, ``operation`` is the speed envelope of its distribution
    (:func:`vbishm.simulation.from_config.operation`)."""

    def __post_init__(self) -> None:
        sensors = tuple(float(s) for s in self.sensors)
        if not sensors:
            raise ParameterError("sensors", self.sensors, "a non-empty list of positions")
        for s in sensors:
            if not 0 < s < self.bridge.span:
                raise ParameterError("sensors", s, f"strictly inside the span (0, {self.bridge.span}) m")
            for k, (x, support) in enumerate(zip(self.bridge.support_x, self.bridge.supports, strict=True)):
                if abs(s - x) < 1e-9 * self.bridge.span and support.vertical == RIGID:
                    raise ParameterError(
                        "sensors",
                        s,
                        f"off the supports: {s:g} m is on support {k}, which is rigid vertically "
                        "(it records no deflection and no acceleration there)",
                    )
        if len(set(sensors)) != len(sensors):
            raise ParameterError("sensors", self.sensors, "distinct positions")
        object.__setattr__(self, "sensors", sensors)

    @property
    def vehicles(self) -> tuple[VehicleModel, ...]:
        """Every vehicle model a passage of the study can be: the fleet's classes, or the one vehicle."""
        return (self.vehicle,) if self.traffic is None else tuple(c.model for c in self.traffic.classes)

    @property
    def vehicle_lengths(self) -> tuple[float, float]:
        """Front to rear axle of the shortest and of the longest vehicle, m."""
        lengths = [v.system().length for v in self.vehicles]
        return min(lengths), max(lengths)

    @property
    def vehicle_dofs(self) -> int:
        """DOFs of the largest vehicle model."""
        return max(v.system().n_dof for v in self.vehicles)

    @property
    def lanes_with_flow(self) -> int:
        """How many vehicles besides the passage's an event can hold (``traffic.flow``)."""
        if self.traffic is None:
            return 0
        return int(self.traffic.flow.following > 0) + int(self.traffic.flow.opposing > 0)

    def companion_seconds(self) -> float:
        """How much longer than its vehicle's crossing an event may last, s: a companion that
        enters as the passage's vehicle leaves and crosses at the lowest speed."""
        if not self.lanes_with_flow:
            return 0.0
        return 2 * (self.bridge.span + self.vehicle_lengths[1]) / self.operation.min_speed

    def road_length(self) -> float:
        """Road a profile must cover for any passage of the study, m.

        From the rear contact's start to the front contact at the end of the
        longest record plus the filter's look-ahead; it depends on the config
        only, so a study-wide road is the same for every passage.
        """
        wheelbase = self.vehicle_lengths[1]
        pad = (filter_half_length(self.simulation.decimation) + 2) * self.simulation.time_step
        return (
            self.roughness.approach_length
            + 2 * wheelbase
            + self.bridge.span
            + self.operation.max_speed * (self.simulation.free_vibration + pad + self.companion_seconds())
            + 2 * self.operation.max_speed * self.simulation.time_step
        )


def study_road(setup: PassageSetup, study_seed: int, lane: int = 0) -> RoadProfile:
    """The single road of a study with ``roughness.per_passage: false``.

    Parameters
    ----------
    setup : PassageSetup
        The study's passage set-up (its roughness and road length, m).
    study_seed : int
        The study seed (``observations.seed``): the road's stream is :func:`vbishm.streams.road`.
    lane : int
        0 the passages' lane, 1 the other lane's (``traffic.flow.opposing``).
    """
    rng = np.random.default_rng(streams.road(study_seed, lane))
    return road_profile(setup.roughness, setup.road_length(), rng)


def simulate(
    setup: PassageSetup,
    damage: Sequence[DamageZone] = (),
    *,
    study_seed: int = 2024,
    role: str = "test",
    index: int = 0,
) -> Passage:
    """Simulate the passage of (role, index) over the bridge in the given damage state.

    Parameters
    ----------
    setup : PassageSetup
        Bridge, vehicle (or fleet), roughness, operation (speeds m/s, mass factors), simulation
        (time step s, sampling rate Hz, noise ratios), sensors (m) and weather.
    damage : sequence of DamageZone
        Zones of lost stiffness: centre (m), length (m), severity (fraction of EI).
    study_seed : int
        The study seed; every draw of the passage comes from :func:`vbishm.streams.passage`.
    role : str
        ``baseline`` or ``test``.
    index : int
        The passage index within its role.

    Returns
    -------
    Passage
        Its records: time (s), accelerations (m s^-2) and displacements (m) per sensor.
    """
    vehicle, speed, mass_factor, crossing, companions = _vehicle(setup, study_seed, role, index)
    if setup.roughness.per_passage:
        rng_road = np.random.default_rng(streams.passage(study_seed, role, index, "roughness"))
        road = road_profile(setup.roughness, setup.road_length(), rng_road)
        # the other lane's road after this lane's, so that drawing it moves no other draw
        roads = (road, road_profile(setup.roughness, setup.road_length(), rng_road) if companions else road)
    else:
        roads = (study_road(setup, study_seed), study_road(setup, study_seed, lane=1) if companions else None)
    kwargs = {
        "vehicle": vehicle,
        "mass_factor": mass_factor,
        "companions": companions,
        "other_road": roads[1],
    }
    noise_rng = np.random.default_rng(streams.passage(study_seed, role, index, "noise"))
    if setup.environment is None:
        passage = simulate_on_road(setup, damage, roads[0], speed, noise_rng, **kwargs)
        return replace(passage, vehicle=crossing)
    weather = passage_weather(setup.environment, study_seed, role, index)
    # damage is a fraction of the local EI, so the damaged zones follow the same factor
    stiffer = replace(
        setup.bridge, flexural_rigidity=setup.bridge.flexural_rigidity * weather.stiffness_factor
    )
    passage = simulate_on_road(replace(setup, bridge=stiffer), damage, roads[0], speed, noise_rng, **kwargs)
    return replace(passage, weather=weather, vehicle=crossing)


def _vehicle(
    setup: PassageSetup, study_seed: int, role: str, index: int
) -> tuple[VehicleModel, float, float, PassageVehicle | None, tuple[Companion, ...] | None]:
    """The vehicle of passage (role, index), its speed and mass factor, what a fleet's passage
    records of it (None without a fleet), and the other vehicles that join it on the bridge."""
    if setup.traffic is not None:
        draw = setup.traffic.draw(np.random.default_rng(streams.passage(study_seed, role, index, "traffic")))
        companions: tuple[Companion, ...] | None = None
        if setup.traffic.flow.any:
            on_bridge = (setup.bridge.span + draw.model.system().length) / draw.speed
            rng = np.random.default_rng(streams.passage(study_seed, role, index, "company"))
            companions = setup.traffic.companions(rng, draw, on_bridge)
        return draw.model, draw.speed, draw.mass_factor, as_recorded(draw), companions
    op = setup.operation
    rng_op = np.random.default_rng(streams.passage(study_seed, role, index, "operation"))
    speed = op.speed * (1 + op.speed_variation * rng_op.uniform(-1, 1))
    mass_factor = 1 + op.mass_variation * rng_op.uniform(-1, 1)
    vehicle = setup.vehicle.with_mass_factor(mass_factor) if mass_factor != 1 else setup.vehicle
    return vehicle, speed, mass_factor, None, None


def _crossings(
    setup: PassageSetup, lead: Crossing, companions: tuple[Companion, ...], other_road: RoadProfile | None
) -> tuple[tuple[Crossing, ...], float]:
    """The event's vehicles as the integrator takes them, and when the last leaves the bridge (s
    after the passage's vehicle entered)."""
    dt = setup.simulation.time_step
    crossings = [lead]
    leaves = [(setup.bridge.span + lead.vehicle.length) / lead.speed]
    for c in companions:
        system = c.draw.model.system()
        road, direction = (lead.road, 1) if c.lane == "following" else (other_road, -1)
        crossings.append(Crossing(system, road, c.draw.speed, lead.entry_step + c.entry_time / dt, direction))
        leaves.append(c.entry_time + (setup.bridge.span + system.length) / c.draw.speed)
    return tuple(crossings), max(leaves)


def simulate_on_road(
    setup: PassageSetup,
    damage: Sequence[DamageZone],
    road: RoadProfile,
    speed: float,
    noise_rng: np.random.Generator | None = None,
    *,
    vehicle: VehicleModel | None = None,
    mass_factor: float = 1.0,
    companions: tuple[Companion, ...] | None = None,
    other_road: RoadProfile | None = None,
) -> Passage:
    """Simulate one passage with an explicit road (m), speed (m/s) and noise stream.

    Parameters
    ----------
    setup, damage : PassageSetup, sequence of DamageZone
        As :func:`simulate`.
    road, other_road : RoadProfile
        This lane's road and the other lane's (elevation m, x m from the bridge entrance).
    speed : float
        The vehicle's speed, m/s.
    noise_rng : numpy.random.Generator, optional
        The sensor noise's stream (None: noise-free records).
    vehicle, mass_factor : VehicleModel, float
        Another vehicle than the set-up's; a factor on the set-up vehicle's masses.
    companions : tuple of Companion, optional
        Other vehicles sharing the bridge (an opposing one on ``other_road``).
    """
    sim = setup.simulation
    vsys = (vehicle or setup.vehicle).system()
    modes = modal_analysis(setup.bridge, damage)
    dt, factor = sim.time_step, sim.decimation
    half = filter_half_length(factor)
    start = int(round(setup.roughness.approach_length / (speed * dt)))
    crossings, leaves = _crossings(setup, Crossing(vsys, road, speed, start), companions or (), other_road)
    record_time = leaves + sim.free_vibration
    # the last sample is the first at or after the end, so the exit lies inside the record
    count = int(np.ceil(record_time * sim.sampling_rate - 1e-9)) + 1
    last = start + (count - 1) * factor
    response = integrate_event(modes, crossings, dt, last + half + 1)

    acceleration, displacement = sensor_records(setup, modes, response, start, count, noise_rng)
    # the vehicle's own records only where the study instruments it: a passage without them
    # skips their filtering (6 % of a default passage)
    own = None
    if sim.vehicle_channels:
        own = vehicle_records(vsys, response, start, count, factor)
        own = measured_channels(own, sim.vehicle_channels, sim.vehicle_noise, noise_rng)
    strain, wheel = _gauges_and_wheel(setup, damage, modes, crossings, response, start, count, noise_rng)
    x_start = response.contact_position[0, : vsys.offsets.size].min()
    x_end = response.contact_position[last, 0]
    n_road = int(np.floor((x_end - x_start) / ROAD_GRID)) + 2
    return Passage(
        time=np.arange(count) / sim.sampling_rate,
        sensor_x=np.asarray(setup.sensors, dtype=float),
        acceleration=acceleration,
        displacement=displacement,
        x_road=x_start + ROAD_GRID * np.arange(n_road),
        roughness=road.on_grid(x_start, ROAD_GRID, n_road),
        natural_frequency=modes.frequencies.copy(),
        speed=float(speed),
        mass_factor=float(mass_factor),
        companions=None if companions is None else tuple(map(recorded_companion, companions)),
        vehicle_records=own,
        strain=strain,
        wheel_deflection=wheel,
    )


def _noisy(record: np.ndarray, ratio: float, noise_rng) -> np.ndarray:
    """A record with its sensor's noise (:func:`add_noise`), from the passage's noise stream."""
    if ratio == 0:
        return record
    if noise_rng is None:
        raise ValueError("sensor noise needs a noise stream")
    return add_noise(record, ratio, noise_rng)


def _gauges_and_wheel(
    setup: PassageSetup, damage, modes, crossings, response, start: int, count: int, noise_rng
):
    """The gauges' strains and the wheel's deflection where the study asks for them (else None),
    from the contacts' exact forces, their noise after every other record's (:func:`_noisy`)."""
    sim = setup.simulation
    strain, wheel = None, None
    # the records start at the front contact's arrival, less the decimation filter's reach
    first = max(0, start - filter_half_length(sim.decimation))
    wanted = sim.strain_gauge_depth is not None or sim.wheel_deflection
    loads = contact_loads(modes, crossings, response, first) if wanted else None
    if sim.strain_gauge_depth is not None:
        strain = _strain(setup, damage, modes, loads, response, start, count)
        # the gauges' noise after every other, so that a study without them draws those as before
        strain = _noisy(strain, sim.strain_noise_ratio, noise_rng)
    if sim.wheel_deflection:
        flex = state_flexibility(setup.bridge, tuple(damage))
        wheel = wheel_deflection_record(setup, modes, response, loads, flex, start, count)
        wheel = _noisy(wheel, sim.wheel_deflection_noise_ratio, noise_rng)  # the last draws
    return strain, wheel


def _strain(setup: PassageSetup, damage, modes, loads, response, start: int, count: int) -> np.ndarray:
    """The gauges' noise-free strains (m/m) of an integrated passage (:func:`strain_records`)."""
    bridge = setup.bridge
    sensors = np.asarray(setup.sensors, float)
    element, _ = hermite_basis(sensors, bridge.span, bridge.n_elements)
    rigidity = element_rigidities(bridge, damage)[element]
    lines = moment_lines(bridge, sensors, damage)
    return strain_records(setup, modes, response, loads, lines, rigidity, start, count)
