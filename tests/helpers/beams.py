"""Closed forms of continuous Euler-Bernoulli beams, independent of the FE model.

A beam of uniform EI and m over spans L_1 .. L_N on rigid supports, with rotational springs
k_0 and k_N at its ends: in span i, w_i(s) = A sin(l s) + B cos(l s) + C sinh(l s) + D cosh(l s)
(s from the span's left support), and the frequency equation is the determinant of the
4N conditions (w = 0 at both ends of every span; slope and moment continuous over the
inner supports; EI w'' = k_0 w' at the left end and EI w'' = -k_N w' at the right) [1].

.. [1] R. D. Blevins, *Formulas for Natural Frequency and Mode Shape*, Van Nostrand Reinhold,
   1979, tables 8-1 and 8-2 (continuous beams; beams with rotational end springs).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq


def _row(l: float, s: float, derivative: int) -> np.ndarray:
    """d^k/ds^k of (sin, cos, sinh, cosh)(l s), divided by l^k."""
    sin, cos, sinh, cosh = np.sin(l * s), np.cos(l * s), np.sinh(l * s), np.cosh(l * s)
    return {
        0: [sin, cos, sinh, cosh],
        1: [cos, -sin, cosh, sinh],
        2: [-sin, -cos, sinh, cosh],
    }[derivative]


def conditions(l: float, spans, k_ends=(0.0, 0.0), ei: float = 1.0) -> np.ndarray:
    """The 4N x 4N matrix whose determinant vanishes at a natural wavenumber ``l`` (1/m)."""
    n = len(spans)
    a = np.zeros((4 * n, 4 * n))
    r = 0
    for i, length in enumerate(spans):
        c = slice(4 * i, 4 * i + 4)
        a[r, c] = _row(l, 0.0, 0)
        a[r + 1, c] = _row(l, length, 0)
        r += 2
        if i + 1 < n:  # slope and moment continuous over the support at the span's right end
            d = slice(4 * i + 4, 4 * i + 8)
            for k in (1, 2):
                a[r, c] = _row(l, length, k)
                a[r, d] = -np.asarray(_row(l, 0.0, k))
                r += 1
    k0, kn = k_ends
    # EI l^2 row2 = k l row1  ->  row2 - k / (EI l) row1 (divided by l^2)
    a[r, 0:4] = np.asarray(_row(l, 0.0, 2)) - k0 / (ei * l) * np.asarray(_row(l, 0.0, 1))
    a[r + 1, -4:] = np.asarray(_row(l, spans[-1], 2)) + kn / (ei * l) * np.asarray(_row(l, spans[-1], 1))
    return a


def wavenumbers(spans, count: int, k_ends=(0.0, 0.0), ei: float = 1.0) -> np.ndarray:
    """The lowest ``count`` natural wavenumbers lambda (1/m), by sign changes of the determinant."""

    def det(l: float) -> float:
        a = conditions(l, spans, k_ends, ei)
        return np.linalg.det(a / np.abs(a).max(axis=1, keepdims=True))

    short = min(spans)
    grid = np.linspace(0.05 / short, (count + 3) * np.pi / short, 20000 * (count + 3))
    values = np.array([det(g) for g in grid])
    roots = []
    for lo, hi, vlo, vhi in zip(grid, grid[1:], values, values[1:], strict=False):
        if np.sign(vlo) != np.sign(vhi):
            roots.append(brentq(det, lo, hi, xtol=1e-14))
            if len(roots) == count:
                break
    return np.array(roots)


def mode_shape(l: float, spans, m: float, k_ends=(0.0, 0.0), ei: float = 1.0):
    """The mode of wavenumber ``l``, mass-normalised (kg^-1/2): a function of x (m from the
    first support)."""
    a = conditions(l, spans, k_ends, ei)
    coef = np.linalg.svd(a)[2][-1].reshape(-1, 4)
    edges = np.concatenate([[0.0], np.cumsum(spans)])

    def at(points):
        points = np.asarray(points, float)
        i = np.clip(np.searchsorted(edges, points, side="right") - 1, 0, len(spans) - 1)
        rows = np.stack(_row(l, points - edges[i], 0), axis=-1)
        return np.einsum("...k,...k->...", rows, coef[i])

    fine = np.linspace(0.0, edges[-1], 200001)
    y = at(fine) ** 2
    norm = np.sqrt(m * np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(fine)))
    return lambda x: at(x) / norm


PIER_STIFFNESS, END_ROTATION_STIFFNESS = 5e7, 1e10
"""The two-span girder the statics tests share: an elastic pier (N/m) at 25 m of 50, and a
rotational spring (N m/rad) at the right end."""


def elastic_two_spans(ei: float):
    """That girder as vbishm's FE model (100 elements), EI ``ei`` (N m^2)."""
    from vbishm.simulation.bridge.girder import Bridge
    from vbishm.simulation.bridge.supports import RIGID, Support

    supports = (Support(), Support(PIER_STIFFNESS, 0.0), Support(RIGID, END_ROTATION_STIFFNESS))
    return Bridge(span=50.0, spans=(25.0, 25.0), supports=supports, n_elements=100, flexural_rigidity=ei)


def pycba_two_spans(a: float, ei_spans) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """pycba's (x, moment, deflection) of that girder under a unit downward load at ``a`` (m),
    EI per span (N m^2), at distinct positions (pycba repeats each span's ends)."""
    import pycba

    restraints = [-1, 0, PIER_STIFFNESS, 0, -1, END_ROTATION_STIFFNESS]
    load = [1 + (a > 25), 2, 1.0, a - 25.0 * (a > 25), 0]  # span, point load, N, m into the span
    ba = pycba.BeamAnalysis([25.0, 25.0], list(ei_spans), restraints, [load])
    ba.analyze(npts=400)
    r = ba.beam_results.results
    inner = np.r_[True, np.diff(r.x) > 1e-12] & np.r_[np.diff(r.x) > 1e-12, True]
    return r.x[inner], r.M[inner], r.D[inner]
