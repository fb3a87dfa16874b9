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
        ``acceleration``, ``displacement`` or ``strain`` (at an accelerometer's position: a passage
        file's sensors carry each), ``force`` or ``inclination`` (anywhere: carried, not read),
        ``vehicle_acceleration`` (the crossing vehicle's accelerometer on DOF ``dof``) or
        ``wheel_deflection`` (its deflectometer under the front wheel; one, no position).
    units : str or None
        The unit of the stored values (:data:`vbishm.measured.units.FACTORS`); None: the unit each
        file's header states for the column (``name [unit]``), required there.
    """

    column: str
    x: float
    quantity: str
    units: str | None
    dof: str | None = None
    """The vehicle's degree of freedom of a ``vehicle_acceleration`` channel (its ``x`` is NaN)."""

    @property
    def factor(self) -> float:
        return units.factor(self.quantity, self.units)  # type: ignore[return-value,arg-type]

    @property
    def alias(self) -> str:
        if self.quantity == "wheel_deflection":
            return self.quantity
        return f"{self.quantity}@{self.dof}" if self.dof else channel_name(self.quantity, self.x)


@dataclass(frozen=True)
class MeasuredSpec:
    """The contract's ``measured`` section.

    Parameters
    ----------
    manifest : str
        Path of the manifest (CSV or YAML).
    channels : tuple of Channel
    time_column : str or None
        Name of the time column (s, or ISO 8601 timestamps) in files that have one; None: none,
        the sampling rate gives the time.
    sampling_rate : float or None
        Hz, for files without a time column; checked against files that have one.
    select : mapping
        ``speed``/``weight`` -> [min, max]: records outside are excluded and listed.
    encoding : str
        Text encoding of CSV records (:data:`vbishm.measured.readers.ENCODINGS`).
    ignore : tuple of str
        Columns the records carry that the study does not use (each must be in every record).
    """

    manifest: str
    channels: tuple[Channel, ...] = ()
    time_column: str | None = "time"
    sampling_rate: float | None = None
    select: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    encoding: str = "auto"
    ignore: tuple[str, ...] = ()

    @property
    def sensor_x(self) -> tuple[float, ...]:
        """Positions of the acceleration channels, in increasing order: the study's sensors."""
        return tuple(sorted(c.x for c in self.channels if c.quantity == "acceleration"))

    @property
    def has_displacement(self) -> bool:
        return any(c.quantity == "displacement" for c in self.channels)

    @property
    def has_strain(self) -> bool:
        return any(c.quantity == "strain" for c in self.channels)

    @property
    def carried(self) -> tuple[Channel, ...]:
        """The force and inclination channels: carried into the passage file, read by no family."""
        return tuple(c for c in self.channels if c.quantity in units.CARRIED)

    @property
    def vehicle_channels(self) -> tuple[Channel, ...]:
        """The crossing vehicle's accelerometers (drive-by records), in the declaration's order."""
        return tuple(c for c in self.channels if c.quantity == "vehicle_acceleration")

    @property
    def wheel_channel(self) -> Channel | None:
        """The crossing vehicle's deflectometer under its front wheel (a drive-by record), if any."""
        return next((c for c in self.channels if c.quantity == "wheel_deflection"), None)

    def channel(self, quantity: str, x: float) -> Channel | None:
        return next((c for c in self.channels if c.quantity == quantity and c.x == x), None)


def _channels(section: list) -> list[Channel]:
    """``measured.channels`` as :class:`Channel` s, each one's quantity and unit checked."""
    channels = []
    for i, c in enumerate(section):
        key = f"measured.channels[{i}]"
        quantity = c.get("quantity", "acceleration")
        if quantity not in units.FACTORS:
            raise ParameterError(f"{key}.quantity", quantity, f"one of {sorted(units.FACTORS)}")
        unit = c.get("units")
        if unit is not None and units.factor(quantity, unit) is None:
            raise ParameterError(
                f"{key}.units", unit, f"a unit of {quantity}: one of {units.known(quantity)}"
            )
        unit = None if unit is None else str(unit).strip()
        if quantity == "vehicle_acceleration":
            if not c.get("dof"):
                raise ParameterError(
                    f"{key}.dof", c.get("dof"), "the vehicle's DOF it records (front_axle ...)"
                )
            channels.append(Channel(str(c["column"]), float("nan"), quantity, unit, str(c["dof"])))
            continue
        if quantity == "wheel_deflection":
            if any(d.quantity == quantity for d in channels):
                raise ParameterError(
                    f"{key}.quantity", quantity, "one wheel_deflection channel (the front wheel's)"
                )
            channels.append(Channel(str(c["column"]), float("nan"), quantity, unit))
            continue
        if "x" not in c:
            raise ParameterError(f"{key}.x", None, "the sensor's position, m from the first support")
        channels.append(Channel(str(c["column"]), float(c["x"]), quantity, unit))
    return channels


def spec(section: Mapping[str, Any]) -> MeasuredSpec:
    """The ``measured`` section as a :class:`MeasuredSpec`, its channels checked.

    Raises
    ------
    ParameterError
        Naming the key (``measured.channels[2].units``).
    """
    channels = _channels(section.get("channels") or [])
    if not any(c.quantity == "acceleration" for c in channels):
        raise ParameterError(
            "measured.channels", section.get("channels"), "at least one acceleration channel"
        )
    seen: dict[tuple, int] = {}
    for i, c in enumerate(channels):
        place = c.dof if c.dof else c.x
        for key, what in (((c.quantity, place), "quantity and position"), (("column", c.column), "column")):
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
    strain = sorted(c.x for c in channels if c.quantity == "strain")
    if not set(strain) <= set(acc):
        raise ParameterError(
            "measured.channels",
            f"strain at {strain}, acceleration at {acc}",
            "strain gauges at acceleration channels' positions (a passage file's sensors carry each "
            "quantity; NaN where a sensor has no gauge), or none",
        )
    select = {}
    for key, bounds in (section.get("select") or {}).items():
        lo, hi = (float(b) for b in bounds)
        if not lo <= hi:
            raise ParameterError(f"measured.select.{key}", bounds, "[min, max] with min <= max")
        select[key] = (lo, hi)
    rate = section.get("sampling_rate")
    time_column = section.get("time_column", "time")
    ignore = tuple(str(c) for c in section.get("ignore") or ())
    clash = sorted(set(ignore) & {c.column for c in channels})
    if clash:
        raise ParameterError("measured.ignore", list(ignore), f"no declared channel's column (not {clash})")
    return MeasuredSpec(
        manifest=str(section["manifest"]),
        channels=tuple(channels),
        time_column=None if time_column is None else str(time_column),
        sampling_rate=None if rate is None else float(rate),
        select=select,
        encoding=str(section.get("encoding", "auto")),
        ignore=ignore,
    )
