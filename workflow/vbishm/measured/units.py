"""The units a measured channel may be declared in, and the factor that takes each to SI."""

from __future__ import annotations

from math import pi

from vbishm.constants import GRAVITY as G

FACTORS: dict[str, dict[str, float]] = {
    "acceleration": {
        "m s-2": 1.0, "m/s2": 1.0, "m/s^2": 1.0, "m s^-2": 1.0,
        "cm s-2": 1e-2, "cm/s2": 1e-2, "cm/s^2": 1e-2, "gal": 1e-2, "Gal": 1e-2,
        "mm s-2": 1e-3, "mm/s2": 1e-3, "mm/s^2": 1e-3,
        "g": G, "mg": 1e-3 * G,
    },
    "displacement": {
        "m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "micron": 1e-6,
    },
    "strain": {
        "1": 1.0, "m/m": 1.0, "strain": 1.0, "mm/m": 1e-3, "‰": 1e-3,
        "µm/m": 1e-6, "um/m": 1e-6, "microstrain": 1e-6, "µε": 1e-6, "ue": 1e-6, "ppm": 1e-6,
    },
    "force": {"N": 1.0, "kN": 1e3, "MN": 1e6},
    "vehicle_acceleration": {
        "m s-2": 1.0, "m/s2": 1.0, "m/s^2": 1.0, "m s^-2": 1.0, "g": G, "mg": 1e-3 * G,
        "rad s-2": 1.0, "rad/s2": 1.0,
    },
    "inclination": {"rad": 1.0, "mrad": 1e-3, "urad": 1e-6, "µrad": 1e-6, "deg": pi / 180, "°": pi / 180},
    "wheel_deflection": {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "micron": 1e-6},
}  # fmt: skip
"""Quantity -> unit -> factor to the passage file's unit (m s-2, m, m/m, N, rad)."""

SI = {
    "acceleration": "m s-2", "displacement": "m", "strain": "1", "force": "N", "inclination": "rad",
    "vehicle_acceleration": "m s-2", "wheel_deflection": "m",
}  # fmt: skip

CARRIED = ("force", "inclination")
"""Quantities a record may declare and the passage file carries (``auxiliary``), which no family reads yet."""


def factor(quantity: str, unit: str) -> float | None:
    """The factor taking ``unit`` to the SI unit of ``quantity``; None if it cannot."""
    return FACTORS.get(quantity, {}).get(str(unit).strip())


def known(quantity: str) -> list[str]:
    """The units a ``quantity`` channel may be declared in."""
    return sorted(FACTORS.get(quantity, {}))
