"""Vehicle models as linear systems that touch the road at contact points.

Every model is reduced to the same description (:class:`VehicleSystem`):
mass, damping and stiffness matrices of its own DOFs (displacements from static
equilibrium, upward positive; the contact springs and dampers to the road are
included on the diagonal), and its contacts: where each sits relative to the
front contact, which DOF it acts on, its spring and damper to the road surface,
and its static load. The interaction solver needs nothing else, so a new model
is one small class.

The half car follows the seed paper's Eqs. 1-9 as derived from free-body
diagrams: pitch ``theta`` positive nose-up, so the body point above the front
axle moves ``y_s + a1 theta`` and the one above the rear axle ``y_s - a2 theta``.

References
----------
.. [1] M. A. Hasan and S. Rana, "Detecting damage in bridges using vehicle induced dynamic
   response: a time series analysis and ARIMA modeling approach" (the seed paper,
   ``../shared/seeds``), Eqs. 1-9 (the half car).
.. [2] D. Cebon, *Handbook of Vehicle-Road Interaction*, Swets & Zeitlinger, 1999.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np

from vbishm.constants import GRAVITY
from vbishm.errors import ParameterError, require_nonnegative, require_positive


@dataclass(frozen=True, eq=False)
class VehicleSystem:
    """A vehicle as the interaction solver sees it.

    Attributes
    ----------
    mass, damping, stiffness : ndarray, shape (n_dof, n_dof)
        Of the vehicle's own DOFs, contact springs/dampers included.
    offsets : ndarray, shape (n_contact,)
        Contact positions relative to the front contact, m (<= 0).
    contact_dof : ndarray of int, shape (n_contact,)
        The DOF a contact acts on, or -1 for a force that has no DOF.
    contact_stiffness, contact_damping : ndarray, shape (n_contact,)
        Spring (N/m) and damper (N s/m) between that DOF and the road.
    static_loads : ndarray, shape (n_contact,)
        Downward static force at each contact, N.
    dof_names : tuple of str
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    offsets: np.ndarray
    contact_dof: np.ndarray
    contact_stiffness: np.ndarray
    contact_damping: np.ndarray
    static_loads: np.ndarray
    dof_names: tuple[str, ...]

    @property
    def n_dof(self) -> int:
        return self.mass.shape[0]

    @property
    def length(self) -> float:
        """Distance from the front to the rearmost contact, m."""
        return float(-self.offsets.min())


class VehicleModel(Protocol):
    """What every vehicle model provides."""

    def system(self) -> VehicleSystem: ...

    def with_mass_factor(self, factor: float) -> VehicleModel:
        """The model with its masses (and inertias) scaled, as a loaded or emptied vehicle.

        Parameters
        ----------
        factor : float
            Factor on the masses and inertias (> 0; 1 leaves the model as it is).
        """
        ...


def _pair(name: str, value) -> tuple[float, float]:
    v = tuple(float(x) for x in np.atleast_1d(value))
    if len(v) != 2:
        raise ParameterError(name, value, "a list of two numbers (front, rear)")
    return v


@dataclass(frozen=True)
class HalfCar:
    """Four-DOF half car (bounce, pitch, front and rear axle hop); AASHTO H20-44 defaults.

    Parameters
    ----------
    body_mass : float
        Sprung mass, kg.
    pitch_inertia : float
        Of the sprung mass about its centre of gravity, kg m^2.
    axle_masses : (float, float)
        Unsprung masses, front then rear, kg.
    suspension_stiffness, suspension_damping : (float, float)
        N/m and N s/m, front then rear.
    tyre_stiffness : (float, float)
        N/m, front then rear.
    axle_distances : (float, float)
        Front and rear axle to the centre of gravity, m.
    """

    body_mass: float = 16337.0
    pitch_inertia: float = 24791.0
    axle_masses: tuple[float, float] = (700.0, 1100.0)
    suspension_stiffness: tuple[float, float] = (4.0e5, 1.0e6)
    suspension_damping: tuple[float, float] = (1.0e4, 2.0e4)
    tyre_stiffness: tuple[float, float] = (1.75e6, 3.5e6)
    axle_distances: tuple[float, float] = (3.502, 0.765)

    def __post_init__(self) -> None:
        require_positive("vehicle.body_mass", self.body_mass)
        require_positive("vehicle.pitch_inertia", self.pitch_inertia)
        for key in (
            "axle_masses",
            "suspension_stiffness",
            "tyre_stiffness",
            "axle_distances",
        ):
            for v in _pair(f"vehicle.{key}", getattr(self, key)):
                require_positive(f"vehicle.{key}", v)
            object.__setattr__(self, key, _pair(f"vehicle.{key}", getattr(self, key)))
        for v in _pair("vehicle.suspension_damping", self.suspension_damping):
            require_nonnegative("vehicle.suspension_damping", v)
        object.__setattr__(
            self, "suspension_damping", _pair("vehicle.suspension_damping", self.suspension_damping)
        )

    @property
    def wheelbase(self) -> float:
        return sum(self.axle_distances)

    def with_mass_factor(self, factor: float) -> HalfCar:
        """Scale the body mass and, with it, the pitch inertia (same mass distribution).

        Parameters
        ----------
        factor : float
            Factor on the masses and inertias (> 0; 1 leaves the model as it is).
        """
        return replace(self, body_mass=self.body_mass * factor, pitch_inertia=self.pitch_inertia * factor)

    def system(self) -> VehicleSystem:
        ms, j = self.body_mass, self.pitch_inertia
        mt1, mt2 = self.axle_masses
        ks1, ks2 = self.suspension_stiffness
        cs1, cs2 = self.suspension_damping
        kt1, kt2 = self.tyre_stiffness
        a1, a2 = self.axle_distances
        a = a1 + a2

        def matrix(s1: float, s2: float, t1: float, t2: float) -> np.ndarray:
            # the seed's Eqs. 8-9, with the typos of Eqs. 1 and 4 corrected
            return np.array(
                [
                    [s1 + s2, s1 * a1 - s2 * a2, -s1, -s2],
                    [s1 * a1 - s2 * a2, s1 * a1**2 + s2 * a2**2, -s1 * a1, s2 * a2],
                    [-s1, -s1 * a1, s1 + t1, 0.0],
                    [-s2, s2 * a2, 0.0, s2 + t2],
                ]
            )

        w1 = (mt1 + ms * a2 / a) * GRAVITY
        w2 = (mt2 + ms * a1 / a) * GRAVITY
        return VehicleSystem(
            mass=np.diag([ms, j, mt1, mt2]),
            damping=matrix(cs1, cs2, 0.0, 0.0),
            stiffness=matrix(ks1, ks2, kt1, kt2),
            offsets=np.array([0.0, -a]),
            contact_dof=np.array([2, 3]),
            contact_stiffness=np.array([kt1, kt2]),
            contact_damping=np.zeros(2),
            static_loads=np.array([w1, w2]),
            dof_names=("body_bounce", "body_pitch", "front_axle", "rear_axle"),
        )


@dataclass(frozen=True)
class QuarterCar:
    """Two-DOF quarter car: body over one axle, suspension spring/damper, tyre spring.

    Parameters
    ----------
    body_mass, axle_mass : float
        kg.
    suspension_stiffness, suspension_damping, tyre_stiffness : float
        N/m, N s/m, N/m.
    """

    body_mass: float = 16337.0
    axle_mass: float = 1800.0
    suspension_stiffness: float = 1.4e6
    suspension_damping: float = 3.0e4
    tyre_stiffness: float = 5.25e6

    def __post_init__(self) -> None:
        for key in ("body_mass", "axle_mass", "suspension_stiffness", "tyre_stiffness"):
            require_positive(f"vehicle.{key}", getattr(self, key))
        require_nonnegative("vehicle.suspension_damping", self.suspension_damping)

    def with_mass_factor(self, factor: float) -> QuarterCar:
        """The quarter car with its body mass scaled.

        Parameters
        ----------
        factor : float
            Factor on the masses and inertias (> 0; 1 leaves the model as it is).
        """
        return replace(self, body_mass=self.body_mass * factor)

    def system(self) -> VehicleSystem:
        ks, cs, kt = self.suspension_stiffness, self.suspension_damping, self.tyre_stiffness
        return VehicleSystem(
            mass=np.diag([self.body_mass, self.axle_mass]),
            damping=np.array([[cs, -cs], [-cs, cs]]),
            stiffness=np.array([[ks, -ks], [-ks, ks + kt]]),
            offsets=np.zeros(1),
            contact_dof=np.array([1]),
            contact_stiffness=np.array([kt]),
            contact_damping=np.zeros(1),
            static_loads=np.array([(self.body_mass + self.axle_mass) * GRAVITY]),
            dof_names=("body_bounce", "axle"),
        )


@dataclass(frozen=True)
class SprungMass:
    """One mass on a spring and damper that ride directly on the road.

    Parameters
    ----------
    mass : float
        kg.
    stiffness : float
        N/m.
    damping : float
        N s/m.
    """

    mass: float = 18137.0
    stiffness: float = 1.0e6
    damping: float = 2.0e4

    def __post_init__(self) -> None:
        require_positive("vehicle.mass", self.mass)
        require_positive("vehicle.stiffness", self.stiffness)
        require_nonnegative("vehicle.damping", self.damping)

    def with_mass_factor(self, factor: float) -> SprungMass:
        """The sprung mass scaled.

        Parameters
        ----------
        factor : float
            Factor on the masses and inertias (> 0; 1 leaves the model as it is).
        """
        return replace(self, mass=self.mass * factor)

    def system(self) -> VehicleSystem:
        return VehicleSystem(
            mass=np.array([[self.mass]]),
            damping=np.array([[self.damping]]),
            stiffness=np.array([[self.stiffness]]),
            offsets=np.zeros(1),
            contact_dof=np.array([0]),
            contact_stiffness=np.array([self.stiffness]),
            contact_damping=np.array([self.damping]),
            static_loads=np.array([self.mass * GRAVITY]),
            dof_names=("mass",),
        )


@dataclass(frozen=True)
class MovingForce:
    """A constant downward force crossing the bridge; no DOF, no roughness effect.

    Parameters
    ----------
    force : float
        N.
    """

    force: float = 177_900.0

    def __post_init__(self) -> None:
        require_positive("vehicle.force", self.force)

    def with_mass_factor(self, factor: float) -> MovingForce:
        """The force scaled (a moving force is its weight alone).

        Parameters
        ----------
        factor : float
            Factor on the masses and inertias (> 0; 1 leaves the model as it is).
        """
        return replace(self, force=self.force * factor)

    def system(self) -> VehicleSystem:
        return VehicleSystem(
            mass=np.zeros((0, 0)),
            damping=np.zeros((0, 0)),
            stiffness=np.zeros((0, 0)),
            offsets=np.zeros(1),
            contact_dof=np.array([-1]),
            contact_stiffness=np.zeros(1),
            contact_damping=np.zeros(1),
            static_loads=np.array([float(self.force)]),
            dof_names=(),
        )
