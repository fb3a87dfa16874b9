"""Conditioning on the vehicle: a passage's influence lines from its deflection and its axles.

Under axles of loads W_j at a + o_j (a the front axle's position, o_j <= 0 behind it) the
quasi-static deflection at sensor i is the sum of the axles' influence-line ordinates,

    w_i(a) = sum_j W_j IL_i(a + o_j),

so with the axles known (a weigh-in-motion measurement) each passage's own influence line
follows by least squares, as bridge weigh-in-motion calibrates it the other way round [1]_,
[2]_. IL_i is linear between nodes every ``node_step`` metres and zero at both supports; a
second-difference penalty keeps it smooth where the data hold nothing: the records were
low-passed, so wavelengths shorter than speed / cutoff are not in them, and closely spaced
axles (a tridem) cancel others. The penalty's weight is set so that it matches the data term
at that corner wavelength and leaves longer ones alone.

A fleet's passages, each re-expressed as the deflection one reference load would cause
(``REFERENCE_LOAD`` times its influence line), are comparable whatever crossed: the healthy
reference and the damage template (:mod:`vbishm.detection.deflection.fit`, for that one load)
are the same for every passage again.

References
----------
.. [1] E. J. OBrien, M. J. Quilligan, R. Karoumi, "Calculating an influence line from direct
   measurements", Proceedings of the ICE - Bridge Engineering 159 (2006) 31-34.
.. [2] F. Moses, "Weigh-in-motion system using instrumented bridges", Transportation
   Engineering Journal of ASCE 105 (1979) 233-249.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from vbishm.features.deflection import DeflectionSpec, MeasuredVehicle

REFERENCE_LOAD = 1.0e5
"""N: the one load a conditioned passage's deflection is expressed under."""


def nodes(span: float, node_step: float) -> np.ndarray:
    """Influence-line nodes from support to support, m."""
    count = max(int(round(span / node_step)), 2)
    return np.linspace(0.0, span, count + 1)


def design(positions: np.ndarray, offsets, loads, grid: np.ndarray, rates=()) -> np.ndarray:
    """The matrix (position, node) that maps nodal influence-line ordinates to the deflection
    under the axles at every front-axle position (linear interpolation; zero off the span).

    An axle is at ``offsets[j] + rates[j] * position`` (``rates`` empty: all 1, one vehicle);
    a vehicle in the other lane loads the same influence line (one beam, two load paths).
    """
    h = grid[1] - grid[0]
    out = np.zeros((positions.size, grid.size))
    rows = np.arange(positions.size)
    for o, w, r in zip(offsets, loads, rates or (1.0,) * len(loads), strict=True):
        x = positions + o if r == 1 else o + r * positions
        on = (x >= grid[0]) & (x <= grid[-1])
        k = np.clip(np.floor((x - grid[0]) / h).astype(int), 0, grid.size - 2)
        t = (x - grid[k]) / h
        np.add.at(out, (rows[on], k[on]), w * (1 - t[on]))
        np.add.at(out, (rows[on], k[on] + 1), w * t[on])
    return out


def influence_lines(
    deflection: np.ndarray,
    positions: np.ndarray,
    offsets,
    loads,
    span: float,
    node_step: float,
    corner_per_m: float,
    rates=(),
) -> tuple[np.ndarray, np.ndarray]:
    """Each sensor's influence line (m per N) on :func:`nodes`, from one passage.

    Parameters
    ----------
    deflection : ndarray (sensor, position)
        m, NaN where the record did not reach.
    positions : ndarray (position,)
        Front-axle positions, m.
    offsets, loads : sequence of float
        The passage's axles (m behind the front axle, <= 0; N), as measured.
    rates : sequence of float
        Other vehicles' axles with theirs (:class:`vbishm.features.deflection.MeasuredVehicle`).
    corner_per_m : float
        The records' low-pass corner in cycles per metre (cutoff over speed): the penalty's
        weight equals the data term's there.

    Returns
    -------
    grid : ndarray (node,)
    lines : ndarray (sensor, node)
    """
    grid = nodes(span, node_step)
    ok = np.all(np.isfinite(deflection), axis=0)
    a = design(positions[ok], offsets, loads, grid, rates)[:, 1:-1]  # zero at the supports
    inner = grid.size - 2
    d2 = np.diff(np.eye(grid.size), n=2, axis=0)[:, 1:-1]
    # at a smooth function's wavenumber k, A'A ~ (points per node) (sum W)^2 and the penalty
    # ~ (k h)^4: equal at the corner
    h = grid[1] - grid[0]
    per_node = ok.sum() / inner
    k_h = 2 * np.pi * corner_per_m * h
    weight = per_node * float(np.sum(loads)) ** 2 / k_h**4
    lhs = a.T @ a + weight * (d2.T @ d2)
    inner_lines = np.linalg.solve(lhs, a.T @ deflection[:, ok].T).T
    lines = np.zeros((deflection.shape[0], grid.size))
    lines[:, 1:-1] = inner_lines
    return grid, lines


def under_reference(
    grid: np.ndarray, lines: np.ndarray, positions: np.ndarray, load: float = REFERENCE_LOAD
) -> np.ndarray:
    """The deflection (sensor, position) of ``load`` at each position, from influence lines."""
    return load * np.array([np.interp(positions, grid, row, left=0.0, right=0.0) for row in lines])


def conditioned_deflection(
    records: np.ndarray,
    time: np.ndarray,
    seen: MeasuredVehicle,
    spec: DeflectionSpec,
    span: float,
    longest: float,
) -> tuple[np.ndarray, np.ndarray]:
    """One passage's deflection under the reference load, as its feature file stores it.

    Parameters
    ----------
    records, time
        As :func:`vbishm.features.deflection.quasi_static` takes them.
    seen : MeasuredVehicle
        Its vehicle (and any other on the bridge) as weighed in motion.
    longest : float
        The study's longest vehicle, m: the records are fitted until it, or the last of
        ``seen``'s axles, has left.

    Returns
    -------
    positions : ndarray (position,)
        0 .. span, the reference load's.
    deflection : ndarray (sensor, position)
        m.
    """
    from vbishm.features.deflection import position_grid, quasi_static

    recorded = position_grid(span, max(longest, seen.extent(span)), spec.position_step)
    deflection = quasi_static(records, time, seen.speed, recorded, spec)
    grid, lines = influence_lines(
        deflection,
        recorded,
        seen.offsets,
        seen.loads,
        span,
        spec.position_step,
        spec.cutoff / seen.speed,
        seen.rates,
    )
    positions = position_grid(span, 0.0, spec.position_step)
    return positions, under_reference(grid, lines, positions)
