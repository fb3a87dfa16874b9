"""A girder's statics under unit loads: support reactions, bending moments and shears.

Influence lines of any bridge the simulator takes (one or more spans, elastic or rigid
supports, damaged zones), from the FE model's static solution: with Hermite elements of
uniform EI and consistent loads, the nodal displacements are exact [1]_, and so are the
support reactions R = K u - f taken from them. The moment and shear at a section then follow
from the equilibrium of the girder to its left, exactly, wherever the load stands: the
moment influence line a statically indeterminate girder's template needs (Müller-Breslau's
principle gives the same lines as the deflected shapes of a released structure [2]_).

Signs: loads downward, reactions upward, couples counter-clockwise, moments sagging positive.

References
----------
.. [1] P. Tong, "Exact solution of certain problems by finite-element method", *AIAA J.* 7(1),
   178-180, 1969: nodal exactness of the Hermite beam element.
.. [2] A. Ghali, A. M. Neville and T. G. Brown, *Structural Analysis: A Unified Classical and
   Matrix Approach*, 6th ed., Spon, 2009, ch. 12 (influence lines of continuous beams).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vbishm.simulation.bridge.elements import assemble, assemble_full, free_dofs, hermite_basis
from vbishm.simulation.bridge.flexibility import inverse_stiffness
from vbishm.simulation.bridge.girder import Bridge, DamageZone
from vbishm.simulation.bridge.modes import Modes


@dataclass(frozen=True, eq=False)
class Reactions:
    """Support reactions for a unit downward load at each of a set of positions.

    Attributes
    ----------
    positions : ndarray, shape (load,)
        Where the unit load stands, m from the first support.
    support_x : ndarray, shape (support,)
        Where each support is, m.
    force : ndarray, shape (load, support)
        Upward reaction, N per N of load.
    couple : ndarray, shape (load, support)
        Counter-clockwise reaction couple, N m per N of load (0 at a hinge).
    """

    positions: np.ndarray
    support_x: np.ndarray
    force: np.ndarray
    couple: np.ndarray

    def moment(self, x: np.ndarray) -> np.ndarray:
        """Sagging bending moment at sections ``x`` for each unit load, (section, load), m.

        Parameters
        ----------
        x : array_like
            Sections, m from the first support.
        """
        x = np.atleast_1d(np.asarray(x, float))[:, None]
        return moment_left_of(x, self.positions[None, :], self.force[None], self.couple[None], self.support_x)

    def shear(self, x: np.ndarray) -> np.ndarray:
        """Shear force at sections ``x`` for each unit load, (section, load), N per N: dM/dx.

        Parameters
        ----------
        x : array_like
            Sections, m from the first support.
        """
        x = np.atleast_1d(np.asarray(x, float))[:, None]
        return shear_left_of(x, self.positions[None, :], self.force[None], self.support_x)


def moment_left_of(
    x: np.ndarray, a: np.ndarray, force: np.ndarray, couple: np.ndarray, support_x: np.ndarray
) -> np.ndarray:
    """Sagging moment at ``x`` for a unit load at ``a``, from the equilibrium of the girder left
    of ``x`` (m per N of load).

    Parameters
    ----------
    x, a : ndarray
        Sections and unit-load positions, m from the first support (broadcast together).
    force, couple : ndarray
        The supports' reactions to that load (:class:`Reactions`), the broadcast shape of ``x``
        and ``a`` + (support,): N per N and N m per N.
    support_x : ndarray
        Where each support is, m.
    """
    arm = x[..., None] - support_x
    m = np.sum(np.where(arm > 0, force * arm - couple, 0.0), axis=-1)
    return m - np.maximum(x - a, 0.0)


def shear_left_of(x: np.ndarray, a: np.ndarray, force: np.ndarray, support_x: np.ndarray) -> np.ndarray:
    """Shear force at ``x`` for a unit load at ``a`` (N per N), d/dx of :func:`moment_left_of`.

    Parameters
    ----------
    x, a : ndarray
        Sections and unit-load positions, m from the first support (broadcast together).
    force : ndarray
        The supports' vertical reactions to that load, the broadcast shape + (support,), N per N.
    support_x : ndarray
        Where each support is, m.
    """
    return np.sum(np.where(x[..., None] > support_x, force, 0.0), axis=-1) - (a < x)


def reactions(bridge: Bridge, positions: Sequence[float], damage: Sequence[DamageZone] = ()) -> Reactions:
    """The support reactions for a unit downward load at each position (one solve, many loads).

    Parameters
    ----------
    bridge : Bridge
        The girder: spans (m), supports, EI (N m^2), elements.
    positions : sequence of float
        Where the unit load stands, m from the first support (within the bridge).
    damage : sequence of DamageZone
        Zones of lost stiffness: centre (m), length (m), severity (fraction of EI lost).
    """
    a = np.asarray(positions, float)
    beam, u, f, nodes = _unit_loads(bridge, a, damage)
    r = beam @ u - f  # the supports' forces on the girder, zero away from them
    return Reactions(
        positions=a,
        support_x=nodes * bridge.element_length,
        force=r[2 * nodes].T,
        couple=r[2 * nodes + 1].T,
    )


def support_motions(
    bridge: Bridge, positions: Sequence[float], damage: Sequence[DamageZone] = ()
) -> tuple[np.ndarray, np.ndarray]:
    """Each support's rotation and upward displacement for a unit downward load at each position.

    By Maxwell's reciprocity the rotation at support s for a unit load at a is the deflection
    at a under a unit couple at s: the influence line a bearing's change acts through
    (:mod:`vbishm.detection.deflection.bearings`). Zero where a support holds rigidly.

    Parameters
    ----------
    bridge : Bridge
        The girder: spans (m), supports, EI (N m^2), elements.
    positions : sequence of float
        Where the unit load stands, m from the first support (within the bridge).
    damage : sequence of DamageZone
        Zones of lost stiffness and damaged bearings, as :func:`reactions` takes them.

    Returns
    -------
    rotation : ndarray, shape (load, support)
        Counter-clockwise rotation, rad per N of load.
    displacement : ndarray, shape (load, support)
        Upward displacement, m per N of load.
    """
    _, u, _, nodes = _unit_loads(bridge, np.asarray(positions, float), damage)
    return u[2 * nodes + 1].T, u[2 * nodes].T


def support_flexibility(bridge: Bridge) -> tuple[np.ndarray, np.ndarray]:
    """Each support's own flexibility: its rotation under a unit couple there and its
    displacement under a unit force there (0 where it holds rigidly).

    Parameters
    ----------
    bridge : Bridge
        The girder: spans (m), supports, EI (N m^2), elements.

    Returns
    -------
    rotation : ndarray, shape (support,)
        rad per N m.
    displacement : ndarray, shape (support,)
        m per N.
    """
    beam, springs, free, nodes = assemble_full(bridge)
    k = (beam + springs)[np.ix_(free, free)]
    out = []
    for dof in (2 * nodes + 1, 2 * nodes):
        f = np.zeros((beam.shape[0], dof.size))
        f[dof, np.arange(dof.size)] = 1.0
        u = np.zeros_like(f)
        u[free] = np.linalg.solve(k, f[free])
        out.append(u[dof, np.arange(dof.size)])
    return out[0], out[1]


@dataclass(frozen=True, eq=False)
class MomentLines:
    """The bending moment at fixed sections for a unit downward load anywhere: each section's
    moment influence line, exact for the FE model (:func:`moment_lines`), cheap to evaluate at
    many load positions (a moving load's every step).

    Attributes
    ----------
    sections : ndarray, shape (section,)
        m from the first support.
    force, couple : ndarray, shape (support, 2 (N + 1))
        Each support's upward reaction (N) and counter-clockwise couple (N m) per unit downward
        nodal force (or clockwise nodal couple) at each DOF.
    support_x : ndarray, shape (support,)
        m.
    span : float
        m.
    n_elements : int
    """

    sections: np.ndarray
    force: np.ndarray
    couple: np.ndarray
    support_x: np.ndarray
    span: float
    n_elements: int

    def __call__(self, a: np.ndarray) -> np.ndarray:
        """The moment at each section for a unit downward load at each of ``a``, m per N:
        shape (section,) + a.shape; 0 for a load off the girder.

        Parameters
        ----------
        a : array_like
            Load positions, m from the first support.
        """
        a = np.asarray(a, dtype=float)
        e, basis = hermite_basis(a, self.span, self.n_elements)
        dofs = 2 * e[..., None] + np.arange(4)  # a.shape + (4,)
        # the supports' reactions to the load's consistent nodal forces, a.shape + (support,)
        force = np.einsum("p...k,...k->...p", self.force[:, dofs], basis)
        couple = np.einsum("p...k,...k->...p", self.couple[:, dofs], basis)
        x = self.sections.reshape((-1,) + (1,) * a.ndim)
        m = moment_left_of(x, a, force, couple, self.support_x)
        return np.where((a >= 0) & (a <= self.span), m, 0.0)


def moment_lines(bridge: Bridge, sections: Sequence[float], damage: Sequence[DamageZone] = ()) -> MomentLines:
    """The moment influence lines of ``sections`` on the FE model, in one solve of every DOF.

    The moment at a section is the equilibrium of the girder to its left (:func:`moment_left_of`);
    its reactions are linear in the load's consistent nodal forces, so a unit force at each
    DOF gives them all, and a load between nodes is its element's Hermite weights of those.

    Parameters
    ----------
    bridge : Bridge
        The girder: spans (m), supports, EI (N m^2), elements.
    sections : sequence of float
        Where the moment is wanted, m from the first support.
    damage : sequence of DamageZone
        Zones of lost stiffness and damaged bearings (they move the moments of an indeterminate
        girder, not of a determinate one).
    """
    beam, springs, free, nodes = assemble_full(bridge, damage)
    ndof = beam.shape[0]
    flex = inverse_stiffness(beam + springs, free)
    # a unit downward force at DOF j is f = -e_j; the girder's forces at the supports r = K_beam u - f
    r = -(beam @ flex) + np.eye(ndof)  # (DOF of reaction, DOF of the unit downward load)
    return MomentLines(
        sections=np.asarray(sections, dtype=float),
        force=r[2 * nodes],
        couple=r[2 * nodes + 1],
        support_x=nodes * bridge.element_length,
        span=float(bridge.span),
        n_elements=int(bridge.n_elements),
    )


def _unit_loads(bridge: Bridge, a: np.ndarray, damage: Sequence[DamageZone]):
    """The full nodal solution for a unit downward load at each of ``a``: the elements'
    stiffness, the displacements and the loads (DOF, load), and the support nodes."""
    beam, springs, free, nodes = assemble_full(bridge, damage)
    ndof = beam.shape[0]
    f = np.zeros((ndof, a.size))
    e, basis = hermite_basis(a, bridge.span, bridge.n_elements)
    for k in range(4):
        np.add.at(f, (2 * e + k, np.arange(a.size)), -basis[:, k])
    u = np.zeros_like(f)
    u[free] = np.linalg.solve((beam + springs)[np.ix_(free, free)], f[free])
    return beam, u, f, nodes


def static_deflection(
    bridge: Bridge,
    load_positions: Sequence[float],
    loads: Sequence[float],
    x: np.ndarray,
    damage: Sequence[DamageZone] = (),
) -> np.ndarray:
    """Static vertical displacement (upward positive, m) under downward point loads.

    Solved on the full FE model (no modal truncation); a load between nodes is
    distributed by the element's Hermite shape functions (consistent loads).

    Parameters
    ----------
    bridge : Bridge
        The girder: span (m), EI (N m^2).
    damage : sequence of DamageZone
        Zones of lost stiffness (:func:`element_rigidities`) and damaged bearings
        (:class:`~vbishm.simulation.bridge.supports.BearingChange`).
    load_positions : sequence of float
        m from the left support.
    loads : sequence of float
        Downward forces, N.
    x : array_like
        Where to report the displacement, m.
    """
    k, _ = assemble(bridge, damage)
    n = bridge.n_elements
    ndof = 2 * (n + 1)
    identity = Modes(np.zeros(ndof), np.eye(ndof), float(bridge.span), 0.0)
    f = np.zeros(ndof)
    for xp, p in zip(load_positions, loads, strict=True):
        f -= p * identity.shape(np.array([xp]))[0]
    free = free_dofs(bridge)
    u = np.zeros(ndof)
    u[free] = np.linalg.solve(k, f[free])
    return identity.shape(np.asarray(x, dtype=float)) @ u
