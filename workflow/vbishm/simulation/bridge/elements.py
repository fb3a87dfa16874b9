"""The girder's finite elements: stiffness and consistent mass, the supports' restraints.

Two-node Hermite cubic elements, each node carrying a vertical displacement (upward
positive) and a rotation. A rigid restraint removes its DOF, a spring adds its stiffness;
for one span on pinned supports, both vertical displacements at the ends are fixed.

References
----------
.. [1] J. S. Przemieniecki, *Theory of Matrix Structural Analysis*, McGraw-Hill, 1968: the
   Hermite beam element and its consistent mass matrix.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vbishm.simulation.bridge.girder import Bridge, DamageZone, element_rigidities
from vbishm.simulation.bridge.supports import BearingChange, changed_supports, restrained_dofs


def assemble(bridge: Bridge, damage: Sequence[DamageZone] = ()) -> tuple[np.ndarray, np.ndarray]:
    """Global stiffness (the supports' springs added) and consistent mass matrices, the rigid
    restraints removed.

    Parameters
    ----------
    bridge : Bridge
        The girder: span (m), EI (N m^2), mass per length (kg/m), elements.
    damage : sequence of DamageZone
        Zones of lost stiffness (:func:`element_rigidities`) and damaged bearings
        (:class:`~vbishm.simulation.bridge.supports.BearingChange`).

    Returns
    -------
    stiffness, mass : ndarray, shape (free, free)
        Free DOFs in ascending order of (w, theta) per node; for one pinned span: rotation at
        node 0, then (w, theta) of nodes 1..N-1, then rotation at node N.
    """
    beam, springs, free, _ = assemble_full(bridge, damage)
    return (beam + springs)[np.ix_(free, free)], _mass(bridge)[np.ix_(free, free)]


def assemble_full(bridge: Bridge, damage: Sequence[DamageZone] = ()):
    """The girder's stiffness at every nodal DOF, the supports' springs apart.

    Parameters
    ----------
    bridge : Bridge
        The girder: spans (m), supports, EI (N m^2), elements.
    damage : sequence of DamageZone
        Zones of lost stiffness (:func:`element_rigidities`) and damaged bearings
        (:class:`~vbishm.simulation.bridge.supports.BearingChange`).

    Returns
    -------
    beam : ndarray, shape (2 (N + 1), 2 (N + 1))
        The elements' stiffness, N/m (N m/rad on rotations).
    springs : ndarray, shape (2 (N + 1), 2 (N + 1))
        The supports' finite springs, on the diagonal.
    free : ndarray of int
        The DOFs no rigid restraint removes, ascending.
    nodes : ndarray of int
        The node on each support.
    """
    n, h = bridge.n_elements, bridge.element_length
    ei = element_rigidities(bridge, damage)
    k_unit = (
        np.array(
            [
                [12, 6 * h, -12, 6 * h],
                [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                [-12, -6 * h, 12, -6 * h],
                [6 * h, 2 * h * h, -6 * h, 4 * h * h],
            ]
        )
        / h**3
    )
    ndof = 2 * (n + 1)
    k_full = np.zeros((ndof, ndof))
    for e in range(n):
        s = slice(2 * e, 2 * e + 4)
        k_full[s, s] += ei[e] * k_unit
    nodes = bridge.support_nodes
    bearings = [d for d in damage if isinstance(d, BearingChange)]
    ei_healthy = float(bridge.flexural_rigidity)
    supports = (
        changed_supports(bridge.supports, bridge.spans, ei_healthy, bearings) if bearings else bridge.supports
    )
    fixed, springs = restrained_dofs(supports, nodes)
    k_springs = np.zeros((ndof, ndof))
    for dof, k in springs:
        k_springs[int(dof), int(dof)] += k
    return k_full, k_springs, np.setdiff1d(np.arange(ndof), fixed), nodes


def _mass(bridge: Bridge) -> np.ndarray:
    """The consistent mass matrix at every nodal DOF, kg (kg m^2 on rotations)."""
    n, h, m = bridge.n_elements, bridge.element_length, bridge.mass_per_length
    m_el = (m * h / 420) * np.array(
        [
            [156, 22 * h, 54, -13 * h],
            [22 * h, 4 * h * h, 13 * h, -3 * h * h],
            [54, 13 * h, 156, -22 * h],
            [-13 * h, -3 * h * h, -22 * h, 4 * h * h],
        ]
    )
    ndof = 2 * (n + 1)
    m_full = np.zeros((ndof, ndof))
    for e in range(n):
        s = slice(2 * e, 2 * e + 4)
        m_full[s, s] += m_el
    return m_full


def free_dofs(bridge: Bridge) -> np.ndarray:
    """The DOFs no rigid restraint removes, ascending.

    Parameters
    ----------
    bridge : Bridge
        The girder: its elements and supports.
    """
    fixed, _ = restrained_dofs(bridge.supports, bridge.support_nodes)
    return np.setdiff1d(np.arange(2 * (bridge.n_elements + 1)), fixed)


def hermite_basis(x: np.ndarray, span: float, n_elements: int, derivative: int = 0):
    """The element holding each position and its four Hermite shape functions there.

    Parameters
    ----------
    x : array_like
        Positions, m from the first support (outside [0, span]: the end element's, extended).
    span : float
        Length of the girder, m.
    n_elements : int
        Elements, all of length ``span / n_elements``.
    derivative : {0, 1, 2}
        0 for the shape functions, 1 for their slopes (per m), 2 for their curvatures (per m^2).

    Returns
    -------
    element : ndarray of int, shape x.shape
    basis : ndarray, shape x.shape + (4,)
        Weights of the element's (w, theta) at its two nodes.
    """
    x = np.asarray(x, dtype=float)
    n = n_elements
    h = span / n
    e = np.clip(np.floor(x / h).astype(int), 0, n - 1)
    xi = x / h - e
    if derivative == 0:
        basis = np.stack(
            [
                1 - 3 * xi**2 + 2 * xi**3,
                h * (xi - 2 * xi**2 + xi**3),
                3 * xi**2 - 2 * xi**3,
                h * (-(xi**2) + xi**3),
            ],
            axis=-1,
        )
    elif derivative == 1:
        basis = np.stack(
            [
                (-6 * xi + 6 * xi**2) / h,
                1 - 4 * xi + 3 * xi**2,
                (6 * xi - 6 * xi**2) / h,
                -2 * xi + 3 * xi**2,
            ],
            axis=-1,
        )
    elif derivative == 2:
        basis = np.stack(
            [(-6 + 12 * xi) / h**2, (-4 + 6 * xi) / h, (6 - 12 * xi) / h**2, (-2 + 6 * xi) / h],
            axis=-1,
        )
    else:
        raise ValueError("derivative must be 0, 1 or 2")
    return e, basis
