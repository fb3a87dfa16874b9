"""A fleet of vehicles: which class crosses, how heavy and how fast, drawn per passage.

A :class:`Traffic` holds vehicle classes with their shares, a gross-weight distribution per
class and one speed distribution. A passage draws, from its own stream, a class, a gross
weight and a speed; the class's model is scaled to that weight by its sprung masses
(:meth:`VehicleModel.with_mass_factor`), so the axles keep their own masses and the
payload's part of each axle load keeps the class's ratios.

Every distribution is a truncated normal or a mixture of them, drawn by the inverse of its
CDF from one uniform number each: a fixed count of draws per passage, so adding classes or
changing a distribution's shape never shifts another stream.

With a :class:`Flow` other vehicles can share the bridge with the passage's: heavy vehicles
arrive in each lane as a Poisson process at the lane's flow (vehicles per hour), in the
passage's lane no closer than a minimum time headway (a shifted exponential headway, the
classical model of free-flowing traffic [1]_). The first arrival in each lane after the
passage's vehicle entered joins the event if it enters while that vehicle is still on the
bridge; an event thus starts on an empty bridge and holds at most one vehicle per lane
besides the passage's.

References
----------
.. [1] A. D. May, Traffic Flow Fundamentals, Prentice Hall, 1990, ch. 2 (headway distributions).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from vbishm.errors import ParameterError, require_nonnegative, require_positive
from vbishm.records import PassageCompanion, PassageVehicle
from vbishm.simulation.trucks import unsprung_weight
from vbishm.simulation.vehicle import VehicleModel

SHARE_TOLERANCE = 1e-6
"""How far shares may sum from one (rounding in a config file)."""


def _ndtr(x):
    from scipy.special import ndtr

    return ndtr(x)


@dataclass(frozen=True)
class TruncatedNormal:
    """A normal distribution (mean, std) restricted to [lower, upper]; std 0 is the mean itself."""

    mean: float
    std: float
    lower: float
    upper: float

    def quantile(self, u: float) -> float:
        """The value at cumulative probability u of the truncated distribution.

        Parameters
        ----------
        u : float
            A cumulative probability in [0, 1].
        """
        if self.std == 0:
            return float(self.mean)
        from scipy.special import ndtri

        a, b = _ndtr((self.lower - self.mean) / self.std), _ndtr((self.upper - self.mean) / self.std)
        return float(np.clip(self.mean + self.std * ndtri(a + u * (b - a)), self.lower, self.upper))

    def mass(self) -> float:
        """The untruncated probability inside [lower, upper]."""
        if self.std == 0:
            return float(self.lower <= self.mean <= self.upper)
        return float(_ndtr((self.upper - self.mean) / self.std) - _ndtr((self.lower - self.mean) / self.std))


@dataclass(frozen=True)
class Mixture:
    """Modes (for example empty and loaded) with their shares, each a truncated normal."""

    shares: tuple[float, ...]
    modes: tuple[TruncatedNormal, ...]

    def draw(self, u_mode: float, u_value: float) -> float:
        """A value of the mixture from two uniform numbers: the mode, then the value within it.

        Parameters
        ----------
        u_mode : float
            A uniform number choosing the mode.
        u_value : float
            A uniform number for the value within the mode.
        """
        mode = min(int(np.searchsorted(np.cumsum(self.shares), u_mode, side="right")), len(self.modes) - 1)
        return self.modes[mode].quantile(u_value)


def _check_shares(name: str, shares: list[float]) -> None:
    for s in shares:
        require_positive(name, s)
    if abs(sum(shares) - 1) > SHARE_TOLERANCE:
        raise ParameterError(name, shares, f"shares summing to 1 (they sum to {sum(shares):.6g})")


def _distribution(name: str, spec: dict, lower_limit: float) -> TruncatedNormal:
    """A truncated normal from ``{mean, std}`` within ``range``, whose lower end is above ``lower_limit``."""
    lower, upper = (float(v) for v in spec["range"])
    if not lower > lower_limit or not upper > lower:
        raise ParameterError(
            f"{name}.range", spec["range"], f"[lower, upper] with {lower_limit:g} < lower < upper"
        )
    mean, std = float(spec["mean"]), float(spec.get("std", 0.0))
    require_nonnegative(f"{name}.std", std)
    dist = TruncatedNormal(mean, std, lower, upper)
    if not dist.mass() > 1e-9:
        raise ParameterError(
            f"{name}.mean", mean, f"a mode with probability inside the range {[lower, upper]}"
        )
    return dist


@dataclass(frozen=True)
class VehicleClass:
    """One class of the fleet: its model at its nominal weight, its share and its weights."""

    name: str
    share: float
    model: VehicleModel
    gross_weight: Mixture

    @property
    def nominal_weight(self) -> float:
        """The model's own gross weight, N."""
        return float(np.sum(self.model.system().static_loads))

    def at_weight(self, weight: float) -> tuple[VehicleModel, float]:
        """The model scaled to gross weight ``weight`` (N), and the factor on its sprung masses.

        Parameters
        ----------
        weight : float
            Gross weight, N.
        """
        fixed = unsprung_weight(self.model)
        factor = (weight - fixed) / (self.nominal_weight - fixed)
        return self.model.with_mass_factor(factor), factor


@dataclass(frozen=True)
class Draw:
    """What crosses in one passage."""

    vehicle_class: str
    model: VehicleModel
    gross_weight: float
    mass_factor: float
    speed: float


LANES = ("following", "opposing")
"""The passage's own lane (behind its vehicle) and the other lane (driving the other way)."""


@dataclass(frozen=True)
class Flow:
    """Heavy-vehicle flow per lane (the config's ``traffic.flow``).

    Parameters
    ----------
    following, opposing : float
        Vehicles per hour in the passage's lane and in the other lane; 0: none.
    min_headway : float
        s, front axle to front axle in the passage's lane.
    """

    following: float = 0.0
    opposing: float = 0.0
    min_headway: float = 2.0

    def __post_init__(self) -> None:
        for lane in LANES:
            require_nonnegative(f"traffic.flow.{lane}", getattr(self, lane))
        require_positive("traffic.flow.min_headway", self.min_headway)
        if self.following > 0 and not 3600.0 / self.following > self.min_headway:
            raise ParameterError(
                "traffic.flow.min_headway",
                self.min_headway,
                f"shorter than the mean headway 3600 / traffic.flow.following = {3600 / self.following:g} s",
            )

    @property
    def any(self) -> bool:
        return self.following > 0 or self.opposing > 0

    def gaps(self, u: np.ndarray) -> dict[str, float]:
        """Each lane's first arrival after the passage's vehicle entered, s (inf without flow),
        from one uniform number per lane.

        Parameters
        ----------
        u : ndarray
            One uniform number per lane.
        """
        out = {}
        for lane, v in zip(LANES, u, strict=True):
            rate = getattr(self, lane) / 3600.0
            floor = self.min_headway if lane == "following" else 0.0
            out[lane] = floor - (1 / rate - floor) * float(np.log1p(-v)) if rate > 0 else np.inf
        return out


@dataclass(frozen=True)
class Companion:
    """Another vehicle in an event: its lane, what it is, and when its front axle reaches its
    lane's entrance (s after the passage's vehicle's did)."""

    lane: str
    draw: Draw
    entry_time: float


@dataclass(frozen=True)
class Traffic:
    """The fleet of a study (the config's ``traffic`` section).

    Parameters
    ----------
    classes : tuple of VehicleClass
    speed : TruncatedNormal
        m/s, the same for every class.
    flow : Flow
        Other vehicles on the bridge at once; the default has none.
    """

    classes: tuple[VehicleClass, ...]
    speed: TruncatedNormal
    flow: Flow = Flow()

    @classmethod
    def from_config(cls, section: dict, model) -> Traffic:
        """``model(name, vehicle_section)`` builds a class's vehicle model
        (from :mod:`vbishm.simulation.from_config`).

        Parameters
        ----------
        section : dict
            The ``traffic`` section (the schema's defaults filled).
        model : callable
            ``model(name, vehicle_section)``: a class's vehicle model.
        """
        speed = _distribution("traffic.speed", section["speed"], 0.0)
        classes = []
        # by name, so that the draw does not depend on how a mapping was ordered on its way here
        names = sorted(section["classes"])
        if not names:
            raise ParameterError("traffic.classes", section["classes"], "at least one vehicle class")
        _check_shares("traffic.classes.*.share", [float(section["classes"][n]["share"]) for n in names])
        for name in names:
            spec = section["classes"][name]
            key = f"traffic.classes.{name}"
            vehicle = model(f"{key}.vehicle", dict(spec.get("vehicle", {})))
            weights = spec["gross_weight"]
            modes = list(weights["modes"])
            _check_shares(f"{key}.gross_weight.modes.*.share", [float(m["share"]) for m in modes])
            floor = unsprung_weight(vehicle)
            dists = tuple(
                _distribution(f"{key}.gross_weight", {**m, "range": weights["range"]}, floor) for m in modes
            )
            mixture = Mixture(tuple(float(m["share"]) for m in modes), dists)
            classes.append(VehicleClass(name, float(spec["share"]), vehicle, mixture))
        flow = Flow(**dict(section.get("flow", {})))
        longest = max(c.model.system().length for c in classes)
        if flow.following > 0 and not flow.min_headway > longest / speed.lower:
            raise ParameterError(
                "traffic.flow.min_headway",
                flow.min_headway,
                f"longer than the longest class takes to pass a point at the lowest speed "
                f"({longest:g} m at {speed.lower:g} m/s: {longest / speed.lower:.3g} s), or vehicles overlap",
            )
        return cls(tuple(classes), speed, flow)

    @property
    def shares(self) -> np.ndarray:
        return np.array([c.share for c in self.classes])

    def draw(self, rng: np.random.Generator) -> Draw:
        """One passage's vehicle: four uniforms, for the class, the weight's mode, the weight, the speed.

        Parameters
        ----------
        rng : numpy.random.Generator
            The stream it draws from (:mod:`vbishm.streams`).
        """
        u = rng.uniform(size=4)
        index = min(int(np.searchsorted(np.cumsum(self.shares), u[0], side="right")), len(self.classes) - 1)
        vclass = self.classes[index]
        weight = vclass.gross_weight.draw(u[1], u[2])
        model, factor = vclass.at_weight(weight)
        return Draw(vclass.name, model, weight, factor, self.speed.quantile(u[3]))

    def companions(self, rng: np.random.Generator, lead: Draw, on_bridge: float) -> tuple[Companion, ...]:
        """The other vehicles that enter while the passage's vehicle (``lead``) is on the bridge,
        which it is for ``on_bridge`` seconds after its front axle entered.

        Ten uniforms whatever joins (a gap and a vehicle per lane), so the count of draws
        is fixed. A follower keeps the lead's speed (it cannot overtake in its lane).

        Parameters
        ----------
        rng : numpy.random.Generator
            The stream it draws from (:mod:`vbishm.streams`).
        lead : Draw
            The passage's own vehicle.
        on_bridge : float
            Seconds the passage's vehicle is on the bridge, s.
        """
        gaps = self.flow.gaps(rng.uniform(size=2))
        out = []
        for lane in LANES:
            draw = self.draw(rng)
            if gaps[lane] < on_bridge:
                if lane == "following":
                    draw = replace(draw, speed=lead.speed)
                out.append(Companion(lane, draw, gaps[lane]))
        return tuple(out)


def as_recorded(draw: Draw) -> PassageVehicle:
    """What a passage file records of a fleet's vehicle.

    Parameters
    ----------
    draw : Draw
        A fleet's draw: its class, model, weight and speed.
    """
    system = draw.model.system()
    return PassageVehicle(
        draw.vehicle_class,
        float(np.sum(system.static_loads)),
        tuple(float(s) for s in -np.diff(system.offsets)),
        tuple(float(w) for w in system.static_loads),
    )


def recorded_companion(c: Companion) -> PassageCompanion:
    """What a passage file records of another vehicle on the bridge.

    Parameters
    ----------
    c : Companion
        Another vehicle on the bridge during the passage.
    """
    return PassageCompanion(c.lane, as_recorded(c.draw), float(c.draw.speed), float(c.entry_time))
