"""The FE model's static flexibility between two deck points.

The displacement at one point under a unit load at another, exact for the FE model wherever
either stands (both between nodes: each element's Hermite shape functions); what the
deflection under a moving wheel needs at every step (:mod:`vbishm.simulation.recording`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from vbishm.simulation.bridge.elements import assemble_full, hermite_basis
from vbishm.simulation.bridge.girder import Bridge, DamageZone


def inverse_stiffness(stiffness: np.ndarray, free: np.ndarray) -> np.ndarray:
    """The flexibility of every DOF: the free DOFs' stiffness inverted, zeros at the restrained.

    Parameters
    ----------
    stiffness : ndarray (dof, dof)
        The assembled stiffness, supports' springs included (N/m, N m/rad).
    free : ndarray of int
        The DOFs not restrained.
    """
    flex = np.zeros_like(stiffness)
    flex[np.ix_(free, free)] = np.linalg.inv(stiffness[np.ix_(free, free)])
    return flex


@dataclass(frozen=True, eq=False)
class Flexibility:
    """The static displacement at one deck point under a unit load at another, exact for the FE
    model (:func:`flexibility`): cheap to evaluate where both points move (under a wheel, from
    every wheel, at each step).

    Attributes
    ----------
    inverse : ndarray, shape (2 (N + 1), 2 (N + 1))
        The flexibility of every DOF (m per N, rad per N m), zeros at the restrained.
    span : float
        m.
    n_elements : int
    """

    inverse: np.ndarray
    span: float
    n_elements: int

    def __call__(self, x: np.ndarray, a: np.ndarray) -> np.ndarray:
        """The upward displacement at each of ``x`` under a unit downward load at each of ``a``,
        m per N: shape ``a.shape``, with ``x`` broadcast against ``a``; 0 where either is off the
        girder.

        Parameters
        ----------
        x, a : array_like
            Where the displacement is wanted and where the load stands, m from the first support.
        """
        a, x = np.asarray(a, dtype=float), np.asarray(x, dtype=float)
        ex, bx = hermite_basis(x, self.span, self.n_elements)  # x's own shape: each once
        ea, ba = hermite_basis(a, self.span, self.n_elements)
        return self._between(x, ex, bx, a, ea, ba)

    def under(self, a: np.ndarray, k: int = 0) -> np.ndarray:
        """``self(a[..., k:k + 1], a)``: the displacement under the load ``k`` of each row of
        ``a`` for a unit load at each of the row's, m per N (one Hermite evaluation of ``a``).

        Parameters
        ----------
        a : array_like (..., load)
            Load positions, m from the first support.
        k : int
            The load under which the displacement is wanted.
        """
        a = np.asarray(a, dtype=float)
        ea, ba = hermite_basis(a, self.span, self.n_elements)
        pick = slice(k, k + 1)
        return self._between(a[..., pick], ea[..., pick], ba[..., pick, :], a, ea, ba)

    def _between(self, x, ex, bx, a, ea, ba) -> np.ndarray:
        dx, da = 2 * ex[..., None] + np.arange(4), 2 * ea[..., None] + np.arange(4)
        block = self.inverse[dx[..., :, None], da[..., None, :]]  # a.shape + (4, 4)
        g = -(np.broadcast_to(bx, ba.shape) * np.einsum("...kl,...l->...k", block, ba)).sum(axis=-1)
        on = (x >= 0) & (x <= self.span) & (a >= 0) & (a <= self.span)
        return np.where(on, g, 0.0)


def flexibility(bridge: Bridge, damage: Sequence[DamageZone] = ()) -> Flexibility:
    """The FE model's static flexibility between any two deck points, in one inversion.

    Parameters
    ----------
    bridge : Bridge
        The girder: spans (m), supports (their springs included), EI (N m^2), elements.
    damage : sequence of DamageZone
        Zones of lost stiffness and damaged bearings.
    """
    beam, springs, free, _ = assemble_full(bridge, damage)
    inverse = inverse_stiffness(beam + springs, free)
    inverse.setflags(write=False)  # shared by the passages of a state (state_flexibility)
    return Flexibility(inverse, float(bridge.span), int(bridge.n_elements))


@lru_cache(maxsize=4)
def state_flexibility(bridge: Bridge, damage: tuple[DamageZone, ...] = ()) -> Flexibility:
    """:func:`flexibility` of the last few bridge states a process asked for: the passages of
    one state in one job (a bundle) share it, as they share the state (one assembly and one
    inversion of the stiffness, 8 ms of a 40 ms default passage, where each passage had its own).

    Parameters
    ----------
    bridge : Bridge
        The girder (hashable: a frozen dataclass).
    damage : tuple of DamageZone
        Its zones and damaged bearings.
    """
    return flexibility(bridge, damage)
