"""A measured study's declaration (``measured``): its channels, their units, and the select rules."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from vbishm.errors import ParameterError
from vbishm.measured import units
from vbishm.measured.readers import channel_name


@dataclass(frozen=True)
class Channel:
    """One declared channel: a column of the record files, at a sensor position.

    Parameters
    ----------
    column : str
        Column (CSV) or variable (MATLAB) name; netCDF files name channels by
        quantity and position (``acceleration@12.5``).
    x : float
        Sensor position from the left support, m.
    quantity : str
        ``acceleration`` or ``displacement``.
    units : str
        The unit of the stored values (:data:`vbishm.measured.units.FACTORS`).
    """

    column: str
    x: float
    quantity: str
    units: str

    @property
    def factor(self) -> float:
        return units.factor(self.quantity, self.units)  # type: ignore[return-value]

    @property
    def alias(self) -> str:
        return channel_name(self.quantity, self.x)


@dataclass(frozen=True)
class MeasuredSpec:
    """The contract's ``measured`` section.

    Parameters
    ----------
    manifest : str
        Path of the manifest (CSV or YAML).
    channels : tuple of Channel
    time_column : str
        Name of the time column (s) in files that have one.
    sampling_rate : float or None
        Hz, for files without a time column; checked against files that have one.
    select : mapping
        ``speed``/``weight`` -> [min, max]: records outside are excluded and listed.
    """

    manifest: str
    channels: tuple[Channel, ...] = ()
    time_column: str = "time"
    sampling_rate: float | None = None
    select: Mapping[str, tuple[float, float]] = field(default_factory=dict)

    @property
    def sensor_x(self) -> tuple[float, ...]:
        """Positions of the acceleration channels, in increasing order: the study's sensors."""
        return tuple(sorted(c.x for c in self.channels if c.quantity == "acceleration"))

    @property
    def has_displacement(self) -> bool:
        return any(c.quantity == "displacement" for c in self.channels)

    def channel(self, quantity: str, x: float) -> Channel | None:
        return next((c for c in self.channels if c.quantity == quantity and c.x == x), None)


def spec(section: Mapping[str, Any]) -> MeasuredSpec:
    """The ``measured`` section as a :class:`MeasuredSpec`, its channels checked.

    Raises
    ------
    ParameterError
        Naming the key (``measured.channels[2].units``).
    """
    channels = []
    for i, c in enumerate(section.get("channels") or []):
        key = f"measured.channels[{i}]"
        quantity = c.get("quantity", "acceleration")
        if quantity not in units.FACTORS:
            raise ParameterError(f"{key}.quantity", quantity, f"one of {sorted(units.FACTORS)}")
        if units.factor(quantity, c.get("units", "")) is None:
            raise ParameterError(
                f"{key}.units", c.get("units"), f"a unit of {quantity}: one of {units.known(quantity)}"
            )
        channels.append(Channel(str(c["column"]), float(c["x"]), quantity, str(c["units"]).strip()))
    if not any(c.quantity == "acceleration" for c in channels):
        raise ParameterError(
            "measured.channels", section.get("channels"), "at least one acceleration channel"
        )
    seen: dict[tuple, int] = {}
    for i, c in enumerate(channels):
        for key, what in (((c.quantity, c.x), "quantity and position"), (("column", c.column), "column")):
            if key in seen:
                raise ParameterError(
                    f"measured.channels[{i}]",
                    c.column,
                    f"a channel whose {what} no other has (as [{seen[key]}])",
                )
            seen[key] = i
    disp = sorted(c.x for c in channels if c.quantity == "displacement")
    acc = sorted(c.x for c in channels if c.quantity == "acceleration")
    if disp and disp != acc:
        raise ParameterError(
            "measured.channels",
            f"displacement at {disp}, acceleration at {acc}",
            "displacement channels at the acceleration channels' positions (a passage file's sensors "
            "carry both), or none",
        )
    select = {}
    for key, bounds in (section.get("select") or {}).items():
        lo, hi = (float(b) for b in bounds)
        if not lo <= hi:
            raise ParameterError(f"measured.select.{key}", bounds, "[min, max] with min <= max")
        select[key] = (lo, hi)
    rate = section.get("sampling_rate")
    return MeasuredSpec(
        manifest=str(section["manifest"]),
        channels=tuple(channels),
        time_column=str(section.get("time_column", "time")),
        sampling_rate=None if rate is None else float(rate),
        select=select,
    )
