"""Where an event's contacts are on the deck, and what they push on it.

The paths of every vehicle's contacts, several vehicles as one system, and the contacts' forces
of an integrated event (:mod:`vbishm.simulation.interaction`'s equations)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vbishm.simulation.bridge.modes import Modes
from vbishm.simulation.roughness import RoadProfile
from vbishm.simulation.vehicle import VehicleSystem


@dataclass(frozen=True)
class Crossing:
    """One vehicle of an event: what it is, its lane's road, and when and which way it drives.

    Parameters
    ----------
    vehicle : VehicleSystem
    road : RoadProfile
        Its lane's elevation, 0 at the lane's entrance to the bridge.
    speed : float
        m/s, constant, > 0.
    entry_step : float
        Steps (from the event's first) until its front contact reaches the lane's entrance;
        it starts there minus ``entry_step * speed * time_step``, at rest in static equilibrium.
    direction : int
        +1: enters at x = 0 and drives toward x = span; -1: the other lane, from x = span.
    """

    vehicle: VehicleSystem
    road: RoadProfile
    speed: float
    entry_step: float
    direction: int = 1


def contact_paths(
    span: float, crossings: tuple[Crossing, ...], time_step: float, n_steps: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Where every contact of an event is at each step, how fast it moves, and its road.

    Parameters
    ----------
    span : float
        The deck's length, m.
    crossings : tuple of Crossing
        The event's vehicles, their roads (m), speeds (m/s), entry steps and directions.
    time_step : float
        s.
    n_steps : int
        Steps integrated.

    Returns
    -------
    pos : ndarray (steps, contact)
        x on the deck, m.
    rate : ndarray (contact,)
        dx/dt, m/s.
    r, dr : ndarray (steps, contact)
        The road's elevation (m) and slope (-) under each contact.
    """
    steps = np.arange(n_steps)
    pos, r, dr = [], [], []
    for c in crossings:
        s0 = -c.entry_step * c.speed * time_step
        lane = s0 + c.vehicle.offsets[None, :] + c.speed * time_step * steps[:, None]  # (steps, contact)
        pos.append(lane if c.direction > 0 else span - lane)
        elevation, slope = c.road.along(s0 + c.vehicle.offsets, c.speed * time_step, n_steps)
        r.append(elevation)
        dr.append(slope)
    return (
        np.concatenate(pos, axis=1),
        contact_rates(crossings),
        np.concatenate(r, axis=1),
        np.concatenate(dr, axis=1),
    )


def contact_rates(crossings: tuple[Crossing, ...]) -> np.ndarray:
    """dx/dt of every contact of an event, m/s: its vehicle's speed, signed by its direction.

    Parameters
    ----------
    crossings : tuple of Crossing
        The event's vehicles (speeds m/s, directions), their contacts in turn.
    """
    return np.concatenate(
        [np.full(c.vehicle.offsets.size, c.direction * c.speed, dtype=float) for c in crossings]
    )


@dataclass(frozen=True, eq=False)
class ContactLoads:
    """What the contacts of an integrated event do to the deck from a step on.

    Attributes
    ----------
    forces : ndarray (steps, contact)
        Downward forces, N; 0 off the deck and before ``from_step``.
    shapes : ndarray (steps - from_step, contact, mode)
        The modes' shapes under the contacts from ``from_step`` on.
    from_step : int
    """

    forces: np.ndarray
    shapes: np.ndarray
    from_step: int

    def static_share(self, modes: Modes) -> np.ndarray:
        """Each mode's static share under the forces, q_s = -phi^T P / omega^2 (steps, mode):
        what the mode-acceleration method takes out of the modal coordinates; 0 before
        ``from_step``.

        Parameters
        ----------
        modes : Modes
            The bridge's modes the forces act on (their angular frequencies, rad/s).
        """
        out = np.zeros((self.forces.shape[0], modes.frequencies.size))
        share = np.einsum("sjm,sj->sm", self.shapes, self.forces[self.from_step :])
        out[self.from_step :] = -share / modes.angular_frequencies**2
        return out


def contact_loads(
    modes: Modes, crossings: tuple[Crossing, ...], response, from_step: int = 0
) -> ContactLoads:
    """The downward force of every contact on the deck at each step of an integrated event, N:
    P_j = W_j + k_j (w_j - u_d) + c_j (dw_j/dt - du_d/dt) of the module's equations, 0 off the
    deck; with the modes' shapes under them.

    Parameters
    ----------
    modes : Modes
        The bridge's modes the event was integrated on.
    crossings : tuple of Crossing
        The event's vehicles, as integrated.
    response : Response
        Its integration (:func:`integrate_event`).
    from_step : int
        The first step wanted: the rows before it are left 0, not computed (a record that
        starts later needs none of them).

    Returns
    -------
    ContactLoads
    """
    vehicle = combined(tuple(c.vehicle for c in crossings))
    n_steps = response.time.size
    rate = contact_rates(crossings)
    # where the contacts were and the road under them, as integrated
    pos = response.contact_position[from_step:]
    r, dr = response.road[from_step:], response.road_slope[from_step:]
    q, dq = response.modal_displacement[from_step:], response.modal_velocity[from_step:]
    phi = modes.shape(pos)  # (steps, contact, modes), zero off the span
    w = np.einsum("sjm,sm->sj", phi, q)
    dw = np.einsum("sjm,sm->sj", phi, dq) + rate * np.einsum("sjm,sm->sj", modes.shape(pos, derivative=1), q)
    k, c = vehicle.contact_stiffness, vehicle.contact_damping
    force = vehicle.static_loads + k * r + c * np.abs(rate) * dr
    sprung = vehicle.contact_dof >= 0  # the others are moving forces: no deck or vehicle term
    d = vehicle.contact_dof[sprung]
    u, du = response.vehicle_displacement[from_step:, d], response.vehicle_velocity[from_step:, d]
    force[:, sprung] += k[sprung] * (w[:, sprung] - u) + c[sprung] * (dw[:, sprung] - du)
    on = (pos >= 0) & (pos <= modes.span)
    out = np.zeros((n_steps, force.shape[1]))
    out[from_step:] = np.where(on, force, 0.0)
    return ContactLoads(out, phi, int(from_step))


def combined(vehicles: tuple[VehicleSystem, ...]) -> VehicleSystem:
    """Several vehicles as one system: their DOFs and contacts in turn, uncoupled but by the deck.

    Parameters
    ----------
    vehicles : tuple of VehicleSystem
        The vehicles on the bridge, in the order of their crossings.
    """
    if len(vehicles) == 1:
        return vehicles[0]
    first = np.cumsum([0] + [v.n_dof for v in vehicles[:-1]])
    return VehicleSystem(
        mass=block_diag(*(v.mass for v in vehicles)),
        damping=block_diag(*(v.damping for v in vehicles)),
        stiffness=block_diag(*(v.stiffness for v in vehicles)),
        offsets=np.concatenate([v.offsets for v in vehicles]),
        contact_dof=np.concatenate(
            [
                np.where(v.contact_dof >= 0, v.contact_dof + f, -1)
                for v, f in zip(vehicles, first, strict=True)
            ]
        ),
        contact_stiffness=np.concatenate([v.contact_stiffness for v in vehicles]),
        contact_damping=np.concatenate([v.contact_damping for v in vehicles]),
        static_loads=np.concatenate([v.static_loads for v in vehicles]),
        dof_names=tuple(f"{i}.{name}" for i, v in enumerate(vehicles) for name in v.dof_names),
    )


def block_diag(*blocks: np.ndarray) -> np.ndarray:
    """Square blocks on the diagonal, zeros elsewhere (scipy's, without importing scipy into
    every simulation job)."""
    n = sum(b.shape[0] for b in blocks)
    out = np.zeros((n, n))
    at = 0
    for b in blocks:
        out[at : at + b.shape[0], at : at + b.shape[0]] = b
        at += b.shape[0]
    return out
