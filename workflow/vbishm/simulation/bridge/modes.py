"""A girder's natural frequencies and mass-normalised mode shapes.

Only numpy is used: the eigenproblem is reduced to a symmetric standard one by
a Cholesky factor of the stiffness matrix (flexibility form: see
:func:`modal_analysis`), which keeps scipy out of the simulation job's import time.

References
----------
.. [1] R. W. Clough and J. Penzien, *Dynamics of Structures*, 2nd ed., McGraw-Hill, 1993:
   mode superposition with modal damping.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vbishm.simulation.bridge.elements import assemble, free_dofs, hermite_basis
from vbishm.simulation.bridge.girder import Bridge, DamageZone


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
        derivative : {0, 1, 2}
            0 for displacement shapes, 1 for slopes (per m), 2 for curvatures (per m^2: the
            element's, linear along it).

        Returns
        -------
        ndarray, shape x.shape + (n_modes,)
        """
        x = np.asarray(x, dtype=float)
        e, basis = hermite_basis(x, self.span, self.n_elements, derivative)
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
        Zones of lost stiffness (:func:`element_rigidities`) and damaged bearings
        (:class:`~vbishm.simulation.bridge.supports.BearingChange`).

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
    phi_free *= np.sign(phi_free[0])  # first free DOF: the rotation at x = 0 of a pinned end
    ndof = 2 * (bridge.n_elements + 1)
    nodal = np.zeros((ndof, bridge.n_modes))
    nodal[free_dofs(bridge)] = phi_free
    return Modes(
        frequencies=np.sqrt(lam) / (2 * np.pi),
        nodal_shapes=nodal,
        span=float(bridge.span),
        damping_ratio=float(bridge.damping_ratio),
    )
