"""The built-in families on the plug-in contract: what proves the contract is a real one.

The workflow's ARIMA stage (``workflow/scripts/fit_features.py``) and deflection stage
(``workflow/scripts/deflection_features.py``) compute the same features; these are those
families as a plug-in would declare them, so that the conformance suite checks them as it
checks a user's, and a test holds their features to the stages' (``tests/test_plugins.py``).
The strain family is the deflection family's counterpart on strain gauges, shipped on the
contract only (``features.plugins``, family ``strain_lines``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from vbishm.features.arima import ArimaSpec, fit
from vbishm.plugins.contract import Features, Records, feature_family
from vbishm.plugins.locators import strain_zones

ARIMA_VERSION = "1"
DEFLECTION_VERSION = "1"
STRAIN_VERSION = "1"


@feature_family("arima", ARIMA_VERSION, channels=("acceleration",))
def arima_coefficients(
    records: Records, order: tuple[int, int, int] = (3, 0, 2), engine: str = "kalman"
) -> Features:
    """The ARIMA(p, d, q) coefficients of each sensor's acceleration record.

    Parameters
    ----------
    records : Records
        One passage's accelerations, m s^-2.
    order : (int, int, int)
        (p, d, q).
    engine : str
        ``kalman`` or ``statsmodels`` (:class:`vbishm.features.arima.ArimaSpec`).

    Returns
    -------
    Features
        One coefficient per AR and MA term (dimensionless) per sensor; NaN where a fit did
        not converge or the record is not finite.
    """
    spec = ArimaSpec(order=tuple(order), engine=engine)
    values = np.full((len(records.sensor_x), len(spec.terms)), np.nan)
    for s, record in enumerate(records.acceleration):
        if np.all(np.isfinite(record)):
            result = fit(record, spec)
            if result.converged:
                values[s] = result.coefficients
    return Features(tuple(spec.terms), ("1",) * len(spec.terms), values)


def vehicle_of(attrs: Mapping[str, Any]):
    """The study's nominal vehicle model from a passage's ``vehicle.*`` settings (its attributes).

    Parameters
    ----------
    attrs : Mapping
        A passage file's attributes (:attr:`Records.attrs`).
    """
    from vbishm.simulation.from_config import vehicle

    section = {}
    for key, value in attrs.items():
        if key.startswith("vehicle.") and "." not in key[len("vehicle.") :]:
            value = value.tolist() if isinstance(value, np.ndarray) else value
            section[key[len("vehicle.") :]] = value.item() if isinstance(value, np.generic) else value
    return vehicle({"vehicle": section})


@feature_family("deflection", DEFLECTION_VERSION, channels=("displacement",))
def deflection_lines(records: Records, cutoff: float = 1.0, position_step: float = 0.5) -> Features:
    """Each sensor's quasi-static deflection line: its low-passed displacement at every front-axle
    position from the entrance until the rear axle leaves (:func:`vbishm.features.deflection.quasi_static`).

    Parameters
    ----------
    records : Records
        One passage's displacements (m), its speed (m/s) and span (m), and the study's vehicle
        in its attributes (for the wheelbase).
    cutoff : float
        Low-pass corner, Hz (``features.deflection.cutoff``).
    position_step : float
        Spacing of the positions, m (``features.deflection.position_step``).

    Returns
    -------
    Features
        ``w@<position>`` (m) per sensor; NaN where the record does not reach or is not finite.
    """
    return _lines(records, records.displacement, "w", "m", cutoff, position_step)


@feature_family("strain_lines", STRAIN_VERSION, channels=("strain",), locate=strain_zones)
def strain_lines(records: Records, cutoff: float = 1.0, position_step: float = 0.5) -> Features:
    """Each gauge's quasi-static strain line, by its area and its peak: the moment's influence
    line under the axles over the section's EI, times the gauge's depth.

    The line is the low-passed strain at every front-axle position from the entrance until the
    rear axle leaves (as :func:`deflection_lines`); its area over those positions is the
    vehicle's weight times the moment line's area over EI (whatever the axles' spacing or the
    speed), its peak the heaviest arrangement's. Two numbers per gauge, so that a baseline of a
    few tens of passages estimates their covariance; both scale with the vehicle's weight, which
    varies from passage to passage as the study's mass variation says.

    What they see of a zone of lost stiffness follows from statics. On a statically determinate
    girder (one simple span) the moment does not depend on the stiffness, so a gauge's line
    changes only where the gauge stands inside the zone (by 1 / (1 - severity)); a zone between
    gauges leaves every line as it was. On a continuous girder the zone sheds moment to the
    rest of the girder, and every gauge's line moves, as the deflection's do. Its locator
    (:func:`vbishm.plugins.locators.strain_zones`) fits the FE statics' templates of the areas
    to each state's mean change, with intervals.

    Parameters
    ----------
    records : Records
        One passage's strains (m/m), its speed (m/s) and span (m), and the study's vehicle in
        its attributes (for the wheelbase).
    cutoff : float
        Low-pass corner, Hz.
    position_step : float
        Spacing of the positions, m.

    Returns
    -------
    Features
        ``area`` (m/m times m of travel) and ``peak`` (m/m) per gauge; NaN where the record does
        not reach or is not finite.
    """
    lines = _lines(records, records.strain, "e", "1", cutoff, position_step).values
    with np.errstate(invalid="ignore"):
        area = np.trapezoid(lines, dx=position_step, axis=1)
        peak = np.max(lines, axis=1)
    return Features(("area", "peak"), ("m", "1"), np.stack([area, peak], axis=1))


def _lines(
    records: Records, signal: np.ndarray, prefix: str, unit: str, cutoff: float, step: float
) -> Features:
    """A record's quasi-static line per sensor at every front-axle position, as features."""
    from vbishm.features.deflection import DeflectionSpec, position_grid, quasi_static

    spec = DeflectionSpec(cutoff=cutoff, position_step=step)
    grid = position_grid(records.span, vehicle_of(records.attrs).system().length, step)
    values = quasi_static(signal, records.time, records.speed, grid, spec)
    values[~np.all(np.isfinite(signal), axis=1)] = np.nan
    names = tuple(f"{prefix}@{x:g}" for x in grid)
    return Features(names, (unit,) * len(names), values)
