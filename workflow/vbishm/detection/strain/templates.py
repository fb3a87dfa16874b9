"""What a zone of lost stiffness does to each gauge's strain-line area, from the FE statics.

The strain family's ``area`` of a gauge at x_g is the quasi-static strain integrated over the
front axle's travel, from its arrival until the rear axle leaves. Every axle then crosses the
whole girder, so the area is c sum_j W_j int_0^L m(x_g; a) da / EI(x_g), whatever the axles'
spacing or the speed: the gauge's depth c, the axle loads W_j and the area of the gauge's moment
influence line m(x_g; .) over the section's rigidity [1]_. A zone at x_d keeping 1 - s of EI
changes it by the factor I_d(x_g) / I(x_g), I = int_0^L m / EI da in each state. On one simple span
the moment does not depend on the stiffness, and the factor is 1 / (1 - s) at a gauge inside
the zone and 1 elsewhere; on a continuous girder or elastic supports the zone also sheds moment,
and every gauge's factor moves. The template of a candidate is the change of I per unit
s' = s / (1 - s) at small s: a state's change of the areas is A k t(x_d), k = c sum_j W_j the
scale that carries I to the measured areas (the healthy areas over I), and A = s' exactly at
a gauge in a zone of one simple span, to first order in s elsewhere.

References
----------
.. [1] R. C. Hibbeler, *Structural Analysis*, 8th ed., Pearson, 2012, ch. 6 (influence lines
   of statically determinate beams) and ch. 10 (of indeterminate beams, Müller-Breslau).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vbishm.errors import ParameterError
from vbishm.simulation.bridge.elements import hermite_basis
from vbishm.simulation.bridge.girder import Bridge, DamageZone, element_rigidities
from vbishm.simulation.bridge.statics import moment_lines

SMALL_SEVERITY = 1e-4
"""The severity at which the first-order change is taken (its error is of order s)."""

CANDIDATE_STEP_M = 0.25
"""Spacing of the candidate centres, m (as the deflection family's,
:func:`vbishm.detection.deflection.fit.candidates`)."""


@dataclass(frozen=True, eq=False)
class AreaTemplates:
    """Each candidate zone's relative change of every gauge's strain-line area.

    Attributes
    ----------
    centres : ndarray (candidate,)
        Candidate zone centres, m from the first support.
    change : ndarray (candidate, gauge)
        The change of each gauge's I per unit s' = s / (1 - s), 1/N.
    healthy : ndarray (gauge,)
        Each gauge's I on the healthy girder, 1/N (:func:`line_areas`).
    zone_length : float
        The candidates' length, m.
    """

    centres: np.ndarray
    change: np.ndarray
    healthy: np.ndarray
    zone_length: float


def line_areas(bridge: Bridge, gauges: np.ndarray, damage: tuple = ()) -> np.ndarray:
    """int_0^L m(x_g; a) / EI(x_g) da for each gauge, 1/N (the moment per unit load, m, times the
    load's travel, m, over the rigidity, N m^2).

    Parameters
    ----------
    bridge : Bridge
        The girder: spans (m), supports, EI (N m^2), elements.
    gauges : ndarray
        The gauges' positions, m from the first support.
    damage : tuple of DamageZone or BearingChange
        The state's zones of lost stiffness and damaged bearings.
    """
    h = bridge.element_length
    # the lines are cubic between nodes: Simpson's rule on 8 panels per element is exact
    a = np.linspace(0.0, bridge.span, 8 * bridge.n_elements + 1)
    lines = moment_lines(bridge, gauges, damage)(a)  # (gauge, position)
    element, _ = hermite_basis(np.asarray(gauges, float), bridge.span, bridge.n_elements)
    rigidity = element_rigidities(bridge, damage)[element]
    w = np.ones(a.size)
    w[1:-1:2], w[2:-1:2] = 4.0, 2.0
    return (lines @ w) * (h / 8 / 3) / rigidity


def area_templates(bridge: Bridge, gauges: np.ndarray, zone_length: float) -> AreaTemplates:
    """The change of every gauge's I per unit s' for each candidate zone of ``zone_length``.

    Candidates lie every :data:`CANDIDATE_STEP_M` where a zone of that length fits within one
    span and covers an element's centre; candidates that damage the same elements share one
    FE solve.

    Parameters
    ----------
    bridge : Bridge
        The girder: spans (m), supports, EI (N m^2), elements.
    gauges : ndarray
        The gauges' positions, m from the first support.
    zone_length : float
        The zones' length, m.

    Raises
    ------
    ParameterError
        No zone of that length fits on the girder.
    """
    gauges = np.asarray(gauges, float)
    healthy = line_areas(bridge, gauges)
    s = SMALL_SEVERITY
    centres, rows, seen = [], [], {}
    for x in np.arange(zone_length / 2, bridge.span - zone_length / 2 + 1e-9, CANDIDATE_STEP_M):
        zone = (DamageZone(float(x), zone_length, s),)
        try:
            key = tuple(np.flatnonzero(element_rigidities(bridge, zone) < bridge.flexural_rigidity))
        except ParameterError:
            continue  # straddles a support, or covers no element centre
        if key not in seen:
            seen[key] = (line_areas(bridge, gauges, zone) - healthy) / (s / (1 - s))
        centres.append(float(x))
        rows.append(seen[key])
    if not centres:
        raise ParameterError(
            "damage.length", zone_length, f"a zone that fits within a span of {bridge.span:g} m"
        )
    return AreaTemplates(np.array(centres), np.array(rows), healthy, float(zone_length))
