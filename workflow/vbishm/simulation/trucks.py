"""Multi-axle trucks: a rigid truck with any number of axles, and a tractor-semitrailer.

Both are planar rigid bodies on independent axles, one vertical hop per axle; a tandem or
tridem group is closely spaced axles. Positions are along the vehicle, measured backwards
from the front axle (m), as a weigh-in-motion system reports axle spacings; a body pitches
positive nose-up, so its point at x moves ``y + (x_cg - x) theta``.

The equations are built in one way for both (:func:`_assemble`): each body's bounce and
pitch are linear in the generalised coordinates q, ``[y_b, theta_b] = T_b q``; its mass
matrix is ``T_b' diag(m_b, J_b) T_b``; a suspension i between body b at x_i and axle i
adds ``k_i e_i e_i'`` with ``e_i`` the body point's displacement minus the axle's. The
rigid truck's q is (bounce, pitch, axles); the articulated truck's is (tractor bounce,
tractor pitch, trailer pitch, axles): the fifth wheel ties the trailer's front to the
tractor, ``y_2 = y_h + (x_h - x_cg2) theta_2``, ``y_h = y_1 + (x_cg1 - x_h) theta_1``.

The static axle loads follow from the springs (K u = f_gravity, each tyre's compression),
as in VBI-2D [1]: with three or more axles on a rigid body the statics are indeterminate,
and the springs decide the split, as they do on a real chassis without load-equalising
linkages. With two axles per body the statics are determinate and the springs drop out.

References
----------
.. [1] D. Cantero, "VBI-2D: Road vehicle-bridge interaction simulation tool",
   github.com/DanielCanteroNTNU/VBI-2D (``B45_VehicleModel.m``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from vbishm.constants import GRAVITY
from vbishm.errors import ParameterError, require_nonnegative, require_positive
from vbishm.simulation.vehicle import VehicleSystem


def _numbers(name: str, value, count: int | None = None) -> tuple[float, ...]:
    values = tuple(float(v) for v in np.atleast_1d(value))
    if count is not None and len(values) != count:
        raise ParameterError(name, value, f"a list of {count} numbers, one per axle")
    return values


def _assemble(
    bodies: list[tuple[np.ndarray, float, float, float]],
    axle_body: list[int],
    axle_x: np.ndarray,
    axle_masses: tuple[float, ...],
    suspension: tuple[tuple[float, ...], tuple[float, ...]],
    tyre_stiffness: tuple[float, ...],
    dof_names: tuple[str, ...],
) -> VehicleSystem:
    """The VehicleSystem of bodies on axles.

    Parameters
    ----------
    bodies : list of (T, mass, inertia, x_cg)
        Each body's kinematics T (2, n_dof): its bounce and pitch from q.
    axle_body : list of int
        The body each axle's suspension hangs from.
    axle_x : ndarray
        Axle positions behind the front axle, m.
    suspension : (stiffness, damping)
        Per axle, N/m and N s/m.
    """
    n_body_dof = bodies[0][0].shape[1]
    n_axle = len(axle_x)
    n = n_body_dof + n_axle
    mass = np.zeros((n, n))
    gravity = np.zeros(n)
    for t, m, j, _ in bodies:
        tt = np.zeros((2, n))
        tt[:, :n_body_dof] = t
        mass += tt.T @ np.diag([m, j]) @ tt
        gravity -= GRAVITY * m * tt[0]
    stiffness, damping = np.zeros((n, n)), np.zeros((n, n))
    for i, (b, x) in enumerate(zip(axle_body, axle_x, strict=True)):
        t, _, _, x_cg = bodies[b]
        e = np.zeros(n)
        e[:n_body_dof] = t[0] + (x_cg - x) * t[1]
        e[n_body_dof + i] = -1.0
        stiffness += suspension[0][i] * np.outer(e, e)
        damping += suspension[1][i] * np.outer(e, e)
        mass[n_body_dof + i, n_body_dof + i] = axle_masses[i]
        stiffness[n_body_dof + i, n_body_dof + i] += tyre_stiffness[i]
        gravity[n_body_dof + i] -= GRAVITY * axle_masses[i]
    settled = np.linalg.solve(stiffness, gravity)
    loads = -np.asarray(tyre_stiffness) * settled[n_body_dof:]
    return VehicleSystem(
        mass=mass,
        damping=damping,
        stiffness=stiffness,
        offsets=-np.asarray(axle_x, float),
        contact_dof=np.arange(n_body_dof, n),
        contact_stiffness=np.asarray(tyre_stiffness, float),
        contact_damping=np.zeros(n_axle),
        static_loads=loads,
        dof_names=dof_names + tuple(f"axle_{i + 1}" for i in range(n_axle)),
    )


@dataclass(frozen=True)
class Axles:
    """The axles of a truck, front to rear (the keys every multi-axle model shares).

    Parameters
    ----------
    axle_spacings : tuple of float
        Distance from each axle to the next, m (n_axle - 1 values, each > 0).
    axle_masses : tuple of float
        Unsprung mass per axle, kg.
    suspension_stiffness, suspension_damping, tyre_stiffness : tuple of float
        Per axle, N/m, N s/m, N/m.
    """

    axle_spacings: tuple[float, ...]
    axle_masses: tuple[float, ...]
    suspension_stiffness: tuple[float, ...]
    suspension_damping: tuple[float, ...]
    tyre_stiffness: tuple[float, ...]

    def __post_init__(self) -> None:
        spacings = _numbers("vehicle.axle_spacings", self.axle_spacings)
        if not spacings:
            raise ParameterError("vehicle.axle_spacings", self.axle_spacings, "at least one spacing")
        for s in spacings:
            require_positive("vehicle.axle_spacings", s)
        object.__setattr__(self, "axle_spacings", spacings)
        count = len(spacings) + 1
        for key in ("axle_masses", "suspension_stiffness", "tyre_stiffness", "suspension_damping"):
            values = _numbers(f"vehicle.{key}", getattr(self, key), count)
            check = require_nonnegative if key == "suspension_damping" else require_positive
            for v in values:
                check(f"vehicle.{key}", v)
            object.__setattr__(self, key, values)

    @property
    def positions(self) -> np.ndarray:
        """Axle positions behind the front axle, m."""
        return np.concatenate([[0.0], np.cumsum(self.axle_spacings)])

    def assemble(self, bodies, axle_body, dof_names) -> VehicleSystem:
        """The axles' suspension and tyre matrices over the bodies' DOFs, and the contacts.

        Parameters
        ----------
        bodies : sequence
            Each body's (mass kg, pitch inertia kg m^2, DOF offset).
        axle_body : sequence of int
            The body each axle's suspension acts on.
        dof_names : sequence of str
            The model's DOF names, bodies' first.
        """
        system = _assemble(
            bodies,
            axle_body,
            self.positions,
            self.axle_masses,
            (self.suspension_stiffness, self.suspension_damping),
            self.tyre_stiffness,
            dof_names,
        )
        for i, w in enumerate(system.static_loads):
            if not w > 0:
                raise ParameterError(
                    "vehicle.centre_of_gravity",
                    f"axle {i + 1} static load {w:.4g} N",
                    "a layout in which every axle carries load (centres of gravity between the axles)",
                )
        return system


def _inside(name: str, value: float, low: float, high: float) -> None:
    require_nonnegative(name, value)
    if not low <= value <= high:
        raise ParameterError(name, value, f"between {low:g} and {high:g} m behind the front axle")


@dataclass(frozen=True)
class RigidTruck(Axles):
    """A rigid truck on any number of axles: body bounce and pitch, one hop per axle.

    Defaults: EN 1991-2's fatigue lorry 2 (axles 4.2 m and 1.3 m apart, 310 kN, 70 kN on the
    front axle; the springs split the tandem's 240 kN 126/114), with the per-axle suspension
    and tyre values of VBI-2D's example trucks (sources in ``config/README.md``).

    Parameters
    ----------
    body_mass, pitch_inertia : float
        Sprung mass (kg) and its inertia about its centre of gravity (kg m^2).
    centre_of_gravity : float
        Of the sprung mass, m behind the front axle.
    """

    axle_spacings: tuple[float, ...] = (4.2, 1.3)
    axle_masses: tuple[float, ...] = (700.0, 1100.0, 1100.0)
    suspension_stiffness: tuple[float, ...] = (4.0e5, 1.0e6, 1.0e6)
    suspension_damping: tuple[float, ...] = (1.0e4, 2.0e4, 2.0e4)
    tyre_stiffness: tuple[float, ...] = (1.75e6, 3.5e6, 3.5e6)
    body_mass: float = 28_700.0
    pitch_inertia: float = 1.0e5
    centre_of_gravity: float = 3.74

    def __post_init__(self) -> None:
        super().__post_init__()
        require_positive("vehicle.body_mass", self.body_mass)
        require_positive("vehicle.pitch_inertia", self.pitch_inertia)
        _inside("vehicle.centre_of_gravity", self.centre_of_gravity, 0.0, float(self.positions[-1]))

    def with_mass_factor(self, factor: float) -> RigidTruck:
        """Scale the sprung mass and its inertia (payload spread like the body's mass).

        Parameters
        ----------
        factor : float
            Factor on the masses and inertias (> 0; 1 leaves the model as it is).
        """
        return replace(self, body_mass=self.body_mass * factor, pitch_inertia=self.pitch_inertia * factor)

    def system(self) -> VehicleSystem:
        body = (np.eye(2), self.body_mass, self.pitch_inertia, self.centre_of_gravity)
        return self.assemble([body], [0] * len(self.positions), ("body_bounce", "body_pitch"))


@dataclass(frozen=True)
class ArticulatedTruck(Axles):
    """A tractor and a semitrailer joined at the fifth wheel (a hinge): bounce and pitch of the
    tractor, pitch of the trailer, one hop per axle.

    Defaults: VBI-2D's five-axle example (a two-axle tractor and a tridem semitrailer, 36 t
    of bodies), its masses, inertias, axle positions, suspensions and tyres.

    Parameters
    ----------
    tractor_axles : int
        How many of the axles, from the front, hang from the tractor; the rest from the trailer.
    tractor_mass, tractor_inertia, trailer_mass, trailer_inertia : float
        Sprung masses (kg) and their inertias about their centres of gravity (kg m^2).
    tractor_centre_of_gravity, trailer_centre_of_gravity, hinge : float
        m behind the front axle.
    """

    axle_spacings: tuple[float, ...] = (3.0, 7.6, 1.1, 1.1)
    axle_masses: tuple[float, ...] = (700.0, 1100.0, 750.0, 750.0, 750.0)
    suspension_stiffness: tuple[float, ...] = (4.0e5, 1.0e6, 7.5e5, 7.5e5, 7.5e5)
    suspension_damping: tuple[float, ...] = (1.0e4, 2.0e4, 2.0e4, 2.0e4, 2.0e4)
    tyre_stiffness: tuple[float, ...] = (1.75e6, 3.5e6, 3.5e6, 3.5e6, 3.5e6)
    tractor_axles: int = 2
    tractor_mass: float = 4500.0
    tractor_inertia: float = 4604.0
    tractor_centre_of_gravity: float = 0.5
    trailer_mass: float = 31_450.0
    trailer_inertia: float = 16_302.0
    trailer_centre_of_gravity: float = 8.8
    hinge: float = 2.65

    def __post_init__(self) -> None:
        super().__post_init__()
        n = len(self.positions)
        if not (isinstance(self.tractor_axles, int | np.integer) and 1 <= self.tractor_axles < n):
            raise ParameterError("vehicle.tractor_axles", self.tractor_axles, f"an integer in [1, {n - 1}]")
        for key in ("tractor_mass", "tractor_inertia", "trailer_mass", "trailer_inertia"):
            require_positive(f"vehicle.{key}", getattr(self, key))
        last_tractor = float(self.positions[self.tractor_axles - 1])
        rear = float(self.positions[-1])
        _inside("vehicle.tractor_centre_of_gravity", self.tractor_centre_of_gravity, 0.0, last_tractor)
        # the fifth wheel sits over the tractor, ahead of the trailer's first axle
        _inside("vehicle.hinge", self.hinge, 0.0, float(self.positions[self.tractor_axles]))
        _inside("vehicle.trailer_centre_of_gravity", self.trailer_centre_of_gravity, self.hinge, rear)

    def with_mass_factor(self, factor: float) -> ArticulatedTruck:
        """Scale both bodies' masses and inertias (the payload's share of each axle load keeps its ratio).

        Parameters
        ----------
        factor : float
            Factor on the masses and inertias (> 0; 1 leaves the model as it is).
        """
        return replace(
            self,
            tractor_mass=self.tractor_mass * factor,
            tractor_inertia=self.tractor_inertia * factor,
            trailer_mass=self.trailer_mass * factor,
            trailer_inertia=self.trailer_inertia * factor,
        )

    def system(self) -> VehicleSystem:
        x1, xh, x2 = self.tractor_centre_of_gravity, self.hinge, self.trailer_centre_of_gravity
        tractor = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        # trailer bounce at its centre: the hinge's motion plus the trailer's own pitch
        trailer = np.array([[1.0, x1 - xh, xh - x2], [0.0, 0.0, 1.0]])
        bodies = [
            (tractor, self.tractor_mass, self.tractor_inertia, x1),
            (trailer, self.trailer_mass, self.trailer_inertia, x2),
        ]
        n = len(self.positions)
        axle_body = [0] * self.tractor_axles + [1] * (n - self.tractor_axles)
        return self.assemble(bodies, axle_body, ("tractor_bounce", "tractor_pitch", "trailer_pitch"))


def unsprung_weight(model) -> float:
    """The weight a vehicle keeps when its bodies weigh nothing (its axles), N; 0 without axles.

    Parameters
    ----------
    model : VehicleModel
        A vehicle model.
    """
    masses = [getattr(model, k) for k in ("axle_masses", "axle_mass") if hasattr(model, k)]
    return GRAVITY * float(np.sum(masses)) if masses else 0.0
