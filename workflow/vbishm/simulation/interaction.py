"""Coupled vehicle-bridge equations, integrated by Newmark-beta (average acceleration).

Unknowns: the bridge's modal coordinates q (mass-normalised modes) followed by
the DOFs u of every vehicle on it, all displacements from static equilibrium,
upward positive. Each vehicle drives along its lane at its speed v: a contact j
is at s_j(t) = s_0 + offset_j + v t along the lane, which is x_j = s_j on the
deck in the direction of x and x_j = span - s_j in the other (a second lane,
modelled as a load path on the same beam: dx_j/dt = +-v). Acting on vehicle DOF
d with spring k_j and damper c_j to the road surface r of its lane, the surface
moves w_j = phi(x_j)^T q + r(s_j), and the downward force on the deck is

    P_j = W_j + k_j (w_j - u_d) + c_j (dw_j/dt - du_d/dt),
    dw_j/dt = phi^T dq/dt + (dx_j/dt) phi'^T q + v r'(s_j),

while 0 <= x_j <= span (zero otherwise; the road still acts on the vehicle).
The bridge obeys q'' + 2 zeta omega q' + omega^2 q = -sum_j phi(x_j) P_j and the
vehicle M_v u'' + C_v u' + K_v u = sum_j e_d (k_j r_j + c_j v r'_j) with the
deck motion coupled in, which gives time-dependent [M, C(t), K(t)] as in the
seed's Eqs. 23-27 (there with the contact written through tyre forces). The
system is implicit in the coupling: every step solves with the matrices at the
new wheel positions, so no contact force lags.

Speed: the per-step operators are formed a chunk of steps at a time with batched
LAPACK, leaving only a 3n x 3n matrix-vector recursion in the time loop.

References
----------
.. [1] N. M. Newmark, "A method of computation for structural dynamics", *J. Eng. Mech. Div.
   ASCE* 85(EM3), 67-94, 1959.
.. [2] Y.-B. Yang, J.-D. Yau and Y.-S. Wu, *Vehicle-Bridge Interaction Dynamics*, World
   Scientific, 2004.
.. [3] M. A. Hasan and S. Rana, "Detecting damage in bridges using vehicle induced dynamic
   response: a time series analysis and ARIMA modeling approach" (the seed paper,
   ``../shared/seeds``), Eqs. 23-27.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vbishm.simulation.bridge.modes import Modes
from vbishm.simulation.contacts import Crossing, block_diag, combined, contact_paths
from vbishm.simulation.roughness import RoadProfile
from vbishm.simulation.vehicle import VehicleSystem

GAMMA, BETA = 0.5, 0.25
CHUNK_STEPS = 256
"""Steps whose operators are formed together (:func:`integrate`); any size gives the same bits."""


@dataclass(frozen=True, eq=False)
class Response:
    """Histories of one passage at every integration step.

    Attributes
    ----------
    time : ndarray, shape (n_steps,)
        s; 0 when the front contact reaches the bridge.
    modal_displacement, modal_acceleration : ndarray, shape (n_steps, n_modes)
        q (m kg^1/2) and q'' (m s^-2 kg^1/2).
    vehicle_displacement, vehicle_acceleration : ndarray, shape (n_steps, n_vehicle_dof)
        m and m s^-2 (rad and rad s^-2 for pitch).
    contact_position : ndarray, shape (n_steps, n_contact)
        m along the deck (x), every vehicle's contacts in turn.
    modal_velocity, vehicle_velocity : ndarray, shape (n_steps, n_modes / n_vehicle_dof)
        q' and u' (for :func:`~vbishm.simulation.contacts.contact_loads`).
    road, road_slope : ndarray, shape (n_steps, n_contact)
        The road's elevation (m) and slope under each contact, as integrated (for
        :func:`~vbishm.simulation.contacts.contact_loads`).
    """

    time: np.ndarray
    modal_displacement: np.ndarray
    modal_acceleration: np.ndarray
    vehicle_displacement: np.ndarray
    contact_position: np.ndarray
    vehicle_acceleration: np.ndarray | None = None
    modal_velocity: np.ndarray | None = None
    vehicle_velocity: np.ndarray | None = None
    road: np.ndarray | None = None
    road_slope: np.ndarray | None = None


def integrate(
    modes: Modes,
    vehicle: VehicleSystem,
    road: RoadProfile,
    speed: float,
    time_step: float,
    start_step: int,
    n_steps: int,
) -> Response:
    """Integrate one passage of one vehicle (:func:`integrate_event` with one crossing).

    Parameters
    ----------
    modes : Modes
        Bridge modes (frequencies, shapes, damping ratio).
    vehicle : VehicleSystem
    road : RoadProfile
        Road elevation along the wheel path, x = 0 at the bridge entrance.
    speed : float
        m/s, constant.
    time_step : float
        s.
    start_step : int
        Steps before the front contact reaches x = 0; the front contact starts
        at x = -start_step * speed * time_step, at rest in static equilibrium.
    n_steps : int
        Number of time points, the start included.
    """
    return integrate_event(modes, (Crossing(vehicle, road, speed, start_step),), time_step, n_steps)


def integrate_event(
    modes: Modes, crossings: tuple[Crossing, ...], time_step: float, n_steps: int
) -> Response:
    """Integrate an event: one or more vehicles on the bridge, coupled through it.

    Time 0 is when the first crossing's front contact reaches its lane's entrance.

    Parameters
    ----------
    modes : Modes
        The bridge's modes (frequencies Hz, mass-normalised shapes), span m.
    crossings : tuple of Crossing
        Each vehicle's system, road (m), speed (m/s), entry step and direction.
    time_step : float
        The Newmark-beta step, s.
    n_steps : int
        Steps integrated.

    Returns
    -------
    Response
        Modal coordinates and vehicle DOFs at every step, and the contact forces (N).
    """
    vehicle = combined(tuple(c.vehicle for c in crossings))
    nm, nv = modes.frequencies.size, vehicle.n_dof
    n = nm + nv
    dt = time_step
    time = (np.arange(n_steps) - crossings[0].entry_step) * dt
    pos, rate, r, dr = contact_paths(modes.span, crossings, dt, n_steps)
    mass, damp, stiff, force = coupled_matrices(modes, vehicle, pos, r, dr, rate)
    state = initial_state(vehicle, nm, mass, stiff, force, r)
    history = np.empty((n_steps, 3 * n))
    history[0] = state
    # the operators of a few hundred steps at a time: formed for all steps at once they are the
    # passage's largest arrays, and allocating them cost more than the arithmetic
    for first in range(1, n_steps, CHUNK_STEPS):
        last = min(first + CHUNK_STEPS, n_steps)
        trans, offset = step_operators(mass, damp[first:last], stiff[first:last], force[first:last], dt, nm)
        for k in range(last - first):
            state = trans[k] @ state + offset[k]
            history[first + k] = state
    return Response(
        time=time,
        modal_displacement=history[:, :nm],
        modal_acceleration=history[:, 2 * n : 2 * n + nm],
        vehicle_displacement=history[:, nm:n],
        contact_position=pos,
        vehicle_acceleration=history[:, 2 * n + nm : 3 * n],
        modal_velocity=history[:, n : n + nm],
        vehicle_velocity=history[:, n + nm : 2 * n],
        road=r,
        road_slope=dr,
    )


def coupled_matrices(
    modes: Modes, vehicle: VehicleSystem, pos: np.ndarray, r: np.ndarray, dr: np.ndarray, rate: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """M, C(t), K(t) and Q(t) of the coupled system at every step (seed Eqs. 23-27).

    Parameters
    ----------
    modes : Modes
        The bridge's modes (frequencies Hz, mass-normalised shapes).
    vehicle : VehicleSystem
        The vehicles on the bridge, combined.
    pos, r, dr : ndarray (steps, contact)
        Contact positions on the deck (m); elevation (m) and slope (-) of its lane's road.
    rate : ndarray (contact,)
        dx/dt on the deck, m/s (< 0 in the other lane); its speed along its lane is |rate|.

    Returns
    -------
    mass : ndarray (n, n)
    damp, stiff : ndarray (steps, n, n)
    force : ndarray (steps, n)
    """
    nm, nv = modes.frequencies.size, vehicle.n_dof
    n = nm + nv
    n_steps = pos.shape[0]
    # the shapes vanish off the span, so the deck terms of a contact there are zero unmasked
    phi = modes.shape(pos)  # (steps, contact, modes)
    dphi = modes.shape(pos, derivative=1)
    omega = modes.angular_frequencies
    mass = block_diag(np.eye(nm), vehicle.mass)
    damp0 = block_diag(np.diag(2 * modes.damping_ratio * omega), vehicle.damping)
    stiff0 = block_diag(np.diag(omega**2), vehicle.stiffness)
    stiff = np.broadcast_to(stiff0, (n_steps, n, n)).copy()
    damp = np.broadcast_to(damp0, (n_steps, n, n)).copy()
    k, c = vehicle.contact_stiffness, vehicle.contact_damping
    road_force = k * r + c * np.abs(rate) * dr  # (steps, contact)
    force = np.zeros((n_steps, n))
    force[:, :nm] = -np.einsum("sj,sjm->sm", vehicle.static_loads + road_force, phi)
    sprung = np.flatnonzero(vehicle.contact_dof >= 0)  # the others are moving forces
    ph, dph = phi[:, sprung], dphi[:, sprung]
    ks, cs, vs = k[sprung, None], c[sprung, None], rate[sprung, None]
    # sum over contacts of k phi phi' + c v phi dphi' and of c phi phi', as (steps, modes, modes)
    stiff[:, :nm, :nm] += ph.transpose(0, 2, 1) @ (ks * ph + cs * vs * dph)
    damp[:, :nm, :nm] += ph.transpose(0, 2, 1) @ (cs * ph)
    for j, p, dp in zip(sprung, ph.transpose(1, 0, 2), dph.transpose(1, 0, 2), strict=True):
        dof = nm + vehicle.contact_dof[j]
        force[:, dof] += road_force[:, j]
        stiff[:, :nm, dof] -= k[j] * p
        stiff[:, dof, :nm] -= k[j] * p + c[j] * rate[j] * dp
        damp[:, :nm, dof] -= c[j] * p
        damp[:, dof, :nm] -= c[j] * p
    return mass, damp, stiff, force


def step_operators(
    mass: np.ndarray, damp: np.ndarray, stiff: np.ndarray, force: np.ndarray, dt: float, n_varying: int
) -> tuple[np.ndarray, np.ndarray]:
    """Newmark's step as an affine map of the state (u, v, a): state[k] = T[k] state[k-1] + f[k].

    Formed for all steps at once with batched LAPACK, so the time loop is a
    3n x 3n matrix-vector recursion. The effective stiffness varies only in its first
    ``n_varying`` rows and columns (the deck's modes and their coupling to the vehicles); the
    rest, the vehicles' own block D, is the same at every step. So each step's solve goes
    through the Schur complement A - B D^-1 C, of the size of the modes, with D inverted once:
    the vehicles' size then costs matrix products, not factorisations.

    Parameters
    ----------
    mass, damp, stiff : ndarray
        The coupled system's M (kg), C (N s/m) and K (N/m) at each varying step, (step, n, n).
    force : ndarray
        The load vector at each step, N.
    dt : float
        The time step, s.
    n_varying : int
        Steps whose matrices vary (the contacts move over the deck).
    """
    n, n_steps = mass.shape[0], stiff.shape[0]
    a0, a1 = 1 / (BETA * dt**2), GAMMA / (BETA * dt)
    a2, a3 = 1 / (BETA * dt), 1 / (2 * BETA) - 1
    a4, a5 = GAMMA / BETA - 1, dt / 2 * (GAMMA / BETA - 2)
    eff = stiff + a0 * mass + a1 * damp
    # the right-hand sides: H, which maps the state (u, v, a) at step k to the load at step k + 1,
    # and the load vector, written in place (these arrays are the step's largest)
    rhs = np.empty((n_steps, n, 3 * n + 1))
    for block, (cm, cc) in enumerate(((a0, a1), (a2, a4), (a3, a5))):
        rhs[:, :, block * n : (block + 1) * n] = cm * mass + cc * damp
    rhs[:, :, 3 * n] = force
    sol = _solve_bordered(eff, rhs, n_varying)
    gu, fu = sol[:, :, : 3 * n], sol[:, :, 3 * n]
    # the identity blocks of Newmark's update touch only diagonals: written there alone, since
    # these arrays are the passage's largest and every pass over them costs
    i = np.arange(n)
    trans = np.empty((n_steps, 3 * n, 3 * n))  # rows: u, v, a at step k + 1
    trans[:, :n] = gu
    ta = trans[:, 2 * n :]  # a = a0 (u - u_k) - a2 v_k - a3 a_k
    np.multiply(gu, a0, out=ta)
    ta[:, i, i] = (gu[:, i, i] - 1) * a0
    ta[:, i, n + i] -= a2
    ta[:, i, 2 * n + i] -= a3
    tv = trans[:, n : 2 * n]  # v = v_k + dt ((1 - gamma) a_k + gamma a)
    np.multiply(dt * GAMMA, ta, out=tv)
    tv[:, i, n + i] += 1
    tv[:, i, 2 * n + i] += dt * (1 - GAMMA)
    offset = np.concatenate([fu, dt * GAMMA * a0 * fu, a0 * fu], axis=1)
    return trans, offset


def _solve_bordered(eff: np.ndarray, rhs: np.ndarray, m: int) -> np.ndarray:
    """eff[k]^-1 rhs[k] for every k: by block elimination where eff[k][m:, m:] is the same for
    all k, by the full solve otherwise (a model whose vehicle block varied would still be right)."""
    d = eff[:, m:, m:]
    if m >= eff.shape[1] or not np.array_equal(d, np.broadcast_to(d[0], d.shape)):
        return np.linalg.solve(eff, rhs)
    d_inv = np.linalg.inv(d[0])
    a, b, c = eff[:, :m, :m], eff[:, :m, m:], eff[:, m:, :m]
    e = d_inv @ c
    y = d_inv @ rhs[:, m:]
    top = np.linalg.solve(a - b @ e, rhs[:, :m] - b @ y)
    return np.concatenate([top, y - e @ top], axis=1)


def initial_state(
    vehicle: VehicleSystem, nm: int, mass: np.ndarray, stiff: np.ndarray, force: np.ndarray, r: np.ndarray
) -> np.ndarray:
    """Bridge at rest, vehicle statically settled on the road under it, accelerations in balance.

    Parameters
    ----------
    vehicle : VehicleSystem
        The vehicles, combined.
    nm : int
        Bridge modes.
    mass, stiff : ndarray
        The first step's M (kg) and K (N/m).
    force : ndarray
        The first step's load vector, N.
    r : ndarray
        The road's elevation under each contact at the first step, m.
    """
    n = mass.shape[0]
    nv = vehicle.n_dof
    state = np.zeros(3 * n)
    if nv:
        road_static = np.zeros(nv)
        for j, d in enumerate(vehicle.contact_dof):
            if d >= 0:
                road_static[d] += vehicle.contact_stiffness[j] * r[0, j]
        state[nm:n] = np.linalg.solve(vehicle.stiffness, road_static)
    state[2 * n :] = np.linalg.solve(mass, force[0] - stiff[0] @ state[:n])
    return state
