"""The vehicle as the deflection template sees it: its axles' offsets and loads."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Vehicle:
    """What the template needs of the vehicle: axle offsets behind the front axle (m, <= 0) and loads (N)."""

    offsets: tuple[float, ...]
    loads: tuple[float, ...]
