"""Simply supported Euler-Bernoulli girder: Hermite finite elements, damage, modes.

The beam has ``n_elements`` two-node Hermite cubic elements with a consistent
mass matrix; each node carries a vertical displacement (upward positive) and a
rotation. Both vertical displacements at the supports are fixed.

Only numpy is used: the eigenproblem is reduced to a symmetric standard one by
a Cholesky factor of the stiffness matrix (flexibility form: see
:func:`modal_analysis`), which keeps scipy out of the simulation job's import time.

References
----------
.. [1] J. S. Przemieniecki, *Theory of Matrix Structural Analysis*, McGraw-Hill, 1968: the
   Hermite beam element and its consistent mass matrix.
.. [2] R. W. Clough and J. Penzien, *Dynamics of Structures*, 2nd ed., McGraw-Hill, 1993:
   mode superposition with modal damping.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vbishm.errors import ParameterError, require_nonnegative, require_positive


@dataclass(frozen=True)
class Bridge:
    """Girder parameters (the contract's ``bridge`` section).

    Parameters
    ----------
    span : float
        Length between supports, m.
    flexural_rigidity : float
        EI of the healthy girder, N m^2.
    mass_per_length : float
        kg/m.
    damping_ratio : float
        Modal damping ratio, the same for every mode (0.05 = 5 %).
    n_elements : int
        Number of beam elements.
    n_modes : int
        Modes kept in the superposition.
    """

    span: float = 50.0
    flexural_rigidity: float = 6.96e10
    mass_per_length: float = 6818.5
    damping_ratio: float = 0.05
    n_elements: int = 50
    n_modes: int = 2

    def __post_init__(self) -> None:
        require_positive("bridge.span", self.span)
        require_positive("bridge.flexural_rigidity", self.flexural_rigidity)
        require_positive("bridge.mass_per_length", self.mass_per_length)
        require_nonnegative("bridge.damping_ratio", self.damping_ratio)
        if not self.damping_ratio < 1:
            raise ParameterError("bridge.damping_ratio", self.damping_ratio, "in [0, 1)")
        if int(self.n_elements) != self.n_elements or self.n_elements < 2:
            raise ParameterError("bridge.n_elements", self.n_elements, "an integer >= 2")
        # 2 (N + 1) nodal DOFs less the two fixed supports
        if int(self.n_modes) != self.n_modes or not 1 <= self.n_modes <= 2 * self.n_elements:
            raise ParameterError("bridge.n_modes", self.n_modes, f"an integer in [1, {2 * self.n_elements}]")

    @property
    def element_length(self) -> float:
        """Length of one element, m."""
        return self.span / self.n_elements


@dataclass(frozen=True)
class DamageZone:
    """A zone of the girder that keeps ``1 - severity`` of its flexural rigidity.

    Parameters
    ----------
    centre : float
        Centre of the zone, m from the left support.
    length : float
        Length of the zone, m.
    severity : float
        Fraction of EI lost, in [0, 1).
    """

    centre: float
    length: float
    severity: float

    def __post_init__(self) -> None:
        require_positive("damage.length", self.length)
        s = self.severity
        if not (isinstance(s, int | float) and 0 <= s < 1):
            raise ParameterError("damage.severity", s, "in [0, 1)")


def element_rigidities(bridge: Bridge, damage: Sequence[DamageZone] = ()) -> np.ndarray:
    """EI of every element, N m^2, after applying the damage zones.

    An element is damaged when its centre lies inside a zone (ends included).
    Overlapping zones multiply their remaining fractions.

    Parameters
    ----------
    bridge : Bridge
        The girder: span (m), EI (N m^2), mass per length (kg/m), elements.
    damage : sequence of DamageZone
        Zones of lost stiffness: centre (m), length (m), severity (fraction of EI lost).

    Raises
    ------
    ParameterError
        If a zone reaches outside the span or covers no element centre.
    """
    h = bridge.element_length
    centres = (np.arange(bridge.n_elements) + 0.5) * h
    ei = np.full(bridge.n_elements, float(bridge.flexural_rigidity))
    for zone in damage:
        lo, hi = zone.centre - zone.length / 2, zone.centre + zone.length / 2
        if lo < -1e-9 * bridge.span or hi > bridge.span * (1 + 1e-9):
            raise ParameterError(
                "damage zone",
                f"centre {zone.centre} m, length {zone.length} m",
                f"inside the span [0, {bridge.span}] m",
            )
        # a tolerance of 1e-9 h keeps a zone edge that lands on an element centre inclusive
        hit = (centres >= lo - 1e-9 * h) & (centres <= hi + 1e-9 * h)
        if not hit.any():
            raise ParameterError(
                "damage zone",
                f"centre {zone.centre} m, length {zone.length} m",
                f"long enough to cover an element centre (elements are {h:g} m long; "
                "lengthen the zone or refine bridge.n_elements)",
            )
        ei[hit] *= 1.0 - zone.severity
    return ei


def damaged_length(bridge: Bridge, damage: Sequence[DamageZone]) -> float:
    """Girder length that actually loses stiffness (whole elements), m.

    Parameters
    ----------
    bridge : Bridge
        The girder (its element length, m, sets the rounding).
    damage : sequence of DamageZone
        Zones of lost stiffness: centre (m), length (m), severity (fraction).
    """
    ei = element_rigidities(bridge, damage)
    return float((ei < bridge.flexural_rigidity).sum() * bridge.element_length)


def assemble(bridge: Bridge, damage: Sequence[DamageZone] = ()) -> tuple[np.ndarray, np.ndarray]:
    """Global stiffness and consistent mass matrices with the supports removed.

    Parameters
    ----------
    bridge : Bridge
        The girder: span (m), EI (N m^2), mass per length (kg/m), elements.
    damage : sequence of DamageZone
        Zones of lost stiffness (:func:`element_rigidities`).

    Returns
    -------
    stiffness, mass : ndarray, shape (2 N, 2 N)
        Free DOFs in the order: rotation at node 0, then (w, theta) of nodes
        1..N-1, then rotation at node N.
    """
    n, h, m = bridge.n_elements, bridge.element_length, bridge.mass_per_length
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
    m_el = (m * h / 420) * np.array(
        [
            [156, 22 * h, 54, -13 * h],
            [22 * h, 4 * h * h, 13 * h, -3 * h * h],
            [54, 13 * h, 156, -22 * h],
            [-13 * h, -3 * h * h, -22 * h, 4 * h * h],
        ]
    )
    ndof = 2 * (n + 1)
    k_full = np.zeros((ndof, ndof))
    m_full = np.zeros((ndof, ndof))
    for e in range(n):
        s = slice(2 * e, 2 * e + 4)
        k_full[s, s] += ei[e] * k_unit
        m_full[s, s] += m_el
    free = _free_dofs(n)
    return k_full[np.ix_(free, free)], m_full[np.ix_(free, free)]


def _free_dofs(n_elements: int) -> np.ndarray:
    ndof = 2 * (n_elements + 1)
    return np.setdiff1d(np.arange(ndof), [0, ndof - 2])


@dataclass(frozen=True, eq=False)
class Modes:
    """Natural frequencies and mass-normalised mode shapes of one bridge state.

    Attributes
    ----------
    frequencies : ndarray, shape (n_modes,)
        Natural frequencies, Hz, ascending.
    nodal_shapes : ndarray, shape (2 (N + 1), n_modes)
        Mode shapes at all nodal DOFs (w, theta per node; zeros at supports),
        normalised so that phi^T M phi = 1 (units kg^-1/2).
    span, damping_ratio : float
    """

    frequencies: np.ndarray
    nodal_shapes: np.ndarray
    span: float
    damping_ratio: float

    @property
    def n_elements(self) -> int:
        return self.nodal_shapes.shape[0] // 2 - 1

    @property
    def angular_frequencies(self) -> np.ndarray:
        """rad/s."""
        return 2 * np.pi * self.frequencies

    def shape(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        """Mode shapes (or their x-derivative) at arbitrary positions.

        Evaluated with the Hermite shape functions of the element containing
        each point, so positions between nodes are exact for the FE model.
        Positions outside [0, span] return 0.

        Parameters
        ----------
        x : array_like
            Positions, m.
        derivative : {0, 1}
            0 for displacement shapes, 1 for slopes (per m).

        Returns
        -------
        ndarray, shape x.shape + (n_modes,)
        """
        x = np.asarray(x, dtype=float)
        n = self.n_elements
        h = self.span / n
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
        else:
            raise ValueError("derivative must be 0 or 1")
        dofs = 2 * e[..., None] + np.arange(4)
        values = np.einsum("...k,...km->...m", basis, self.nodal_shapes[dofs])
        outside = (x < 0) | (x > self.span)
        values[outside] = 0.0
        return values


def modal_analysis(bridge: Bridge, damage: Sequence[DamageZone] = ()) -> Modes:
    """Solve K phi = omega^2 M phi for the lowest ``bridge.n_modes`` modes.

    The sign of every mode is fixed so that its slope at the left support is
    positive, which makes shapes comparable between damage states.

    The problem is solved in its flexibility form, M phi = mu K phi with
    mu = 1 / omega^2, reduced by a Cholesky factor of K: the lowest modes are then
    the largest eigenvalues of the standard problem, which a symmetric eigensolver
    gets to a small multiple of the machine epsilon of the largest (measured: 7e-12
    in the first frequency, against exact Rayleigh quotients, and the same on every
    OpenBLAS kernel to 1e-14). Reduced by M, as before, they are its smallest, off by
    the epsilon times the mesh's highest eigenvalue: 2.5e-10 to 3e-9 in the first
    frequency of the Teesta Bridge's 50 elements, by a different amount on each CPU,
    as BLAS picks its kernels by CPU (tests/test_bridge.py).

    Parameters
    ----------
    bridge : Bridge
        The girder: span (m), EI (N m^2), mass per length (kg/m), damping ratio, modes kept.
    damage : sequence of DamageZone
        Zones of lost stiffness (:func:`element_rigidities`).

    Returns
    -------
    Modes
        Natural frequencies (Hz), mass-normalised shapes (kg^-1/2) and their slopes.
    """
    k, m = assemble(bridge, damage)
    chol = np.linalg.cholesky(k)
    # M phi = mu K phi with K = L L^T  ->  (L^-1 M L^-T) y = mu y, phi = L^-T y / sqrt(mu)
    linv_m = np.linalg.solve(chol, m)
    a = np.linalg.solve(chol, linv_m.T)
    a = 0.5 * (a + a.T)
    mu, y = np.linalg.eigh(a)
    mu, y = mu[::-1][: bridge.n_modes], y[:, ::-1][:, : bridge.n_modes]
    lam = 1.0 / mu
    # y orthonormal: phi^T K phi = 1, phi^T M phi = mu; scaled to unit modal mass
    phi_free = np.linalg.solve(chol.T, y) / np.sqrt(mu)
    phi_free *= np.sign(phi_free[0])  # first free DOF is the rotation at x = 0
    ndof = 2 * (bridge.n_elements + 1)
    nodal = np.zeros((ndof, bridge.n_modes))
    nodal[_free_dofs(bridge.n_elements)] = phi_free
    return Modes(
        frequencies=np.sqrt(lam) / (2 * np.pi),
        nodal_shapes=nodal,
        span=float(bridge.span),
        damping_ratio=float(bridge.damping_ratio),
    )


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
        Zones of lost stiffness (:func:`element_rigidities`).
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
    free = _free_dofs(n)
    u = np.zeros(ndof)
    u[free] = np.linalg.solve(k, f[free])
    return identity.shape(np.asarray(x, dtype=float)) @ u
