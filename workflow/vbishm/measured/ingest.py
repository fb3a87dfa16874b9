"""One measured record -> the arrays and attributes of a passage file (the contract's schema).

Values are converted to the passage file's units (m s-2, m, m/m, N, rad); a factor of 1 leaves
every bit as read. A record keeps its own time axis when it has one (so a record
that starts when the front axle reaches the bridge, as an axle-detector trigger
gives it, maps time to position as the deflection family assumes); otherwise
time is sample / rate from 0. What the record cannot say (the road profile, the
bridge's natural frequencies) is stored as empty variables, and displacement as
NaN where no displacement channel is declared.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from vbishm.measured import units
from vbishm.measured.checks import check_record, file_sha256, unit_of
from vbishm.measured.declaration import MeasuredSpec
from vbishm.measured.readers import read
from vbishm.records import CarriedChannels, Passage, PassageVehicle, PassageWeather, VehicleRecords


def passage(
    path: str, s: MeasuredSpec, record: Mapping[str, Any], need: int, span: float = math.inf
) -> tuple[Passage, dict[str, Any]]:
    """Read, check and convert one record.

    Parameters
    ----------
    path : str
        The record file.
    s : MeasuredSpec
    record : mapping
        :meth:`Record.as_dict` of the manifest row.
    need : int
        Samples the ARIMA order needs.
    span : float
        The bridge's span, m: no displacement may reach it.

    Returns
    -------
    passage : Passage
    attrs : dict
        The record's provenance: ``source_file``, ``source_sha256``,
        ``source_format`` and the manifest's ``order``, ``speed`` and ``weight``.
    """
    raw = read(path, s.time_column, s.encoding)
    values, checked = check_record(raw, s, need, span)
    x = np.array(s.sensor_x)
    time = raw.time if raw.time is not None else np.arange(checked.samples) / checked.sampling_rate
    speed = record.get("speed")
    p = Passage(
        time=np.asarray(time, dtype=float),
        sensor_x=x,
        acceleration=_stack(values, s, "acceleration", checked.samples),
        displacement=_stack(values, s, "displacement", checked.samples),
        x_road=np.zeros(0),
        roughness=np.zeros(0),
        natural_frequency=np.zeros(0),
        speed=math.nan if speed is None else float(speed),
        mass_factor=math.nan,
        weather=_weather(record),
        vehicle=_vehicle(record),
        strain=_stack(values, s, "strain", checked.samples) if s.has_strain else None,
        carried=_carried(values, s),
        vehicle_records=_vehicle_records(values, s),
        wheel_deflection=None if s.wheel_channel is None else np.asarray(values[s.wheel_channel], float),
    )
    attrs = {
        "source_file": str(path),
        "source_sha256": file_sha256(path),
        "source_format": path.rsplit(".", 1)[-1].lower(),
        "sampling_rate": checked.sampling_rate,
        "measured": {
            "manifest_file": str(record["file"]),
            "order": str(record["order"]),
            "speed": speed,
            "weight": record.get("weight"),
            "channels": json.dumps({c.alias: f"{c.column} [{unit_of(c, raw)}]" for c in s.channels}),
            **({"ignored": json.dumps(list(s.ignore))} if s.ignore else {}),
            **({"start": raw.start} if raw.start is not None else {}),
            **({"encoding": raw.encoding} if raw.encoding not in (None, "utf-8-sig") else {}),
        },
    }
    return p, attrs


def _stack(values: Mapping, s: MeasuredSpec, quantity: str, n: int) -> np.ndarray:
    """(sensor, time) of one quantity, its values already in SI units (:func:`check_record`);
    NaN at sensors without such a channel."""
    out = np.full((len(s.sensor_x), n), np.nan)
    for i, xi in enumerate(s.sensor_x):
        c = s.channel(quantity, float(xi))
        if c is not None:
            out[i] = values[c]
    return out


def _carried(values: Mapping, s: MeasuredSpec) -> CarriedChannels | None:
    """The record's force and inclination channels in SI units, as the passage file carries them."""
    if not s.carried:
        return None
    return CarriedChannels(
        names=tuple(c.alias for c in s.carried),
        quantities=tuple(c.quantity for c in s.carried),
        units=tuple(units.SI[c.quantity] for c in s.carried),
        x=np.array([c.x for c in s.carried]),
        values=np.stack([values[c] for c in s.carried]),
    )


def _vehicle_records(values: Mapping, s: MeasuredSpec) -> VehicleRecords | None:
    """A measured drive-by record's vehicle channels (m s-2), as the passage file stores a
    simulation's: only the instrumented DOFs, no noise-free states, no contact positions."""
    if not s.vehicle_channels:
        return None
    measured = np.stack([values[c] for c in s.vehicle_channels])
    dofs = tuple(c.dof for c in s.vehicle_channels)
    empty = np.zeros((0, measured.shape[1]))
    return VehicleRecords(dofs, empty, empty, empty, channels=dofs, measured=measured)


def _vehicle(record: Mapping) -> PassageVehicle | None:
    """The record's vehicle as its weigh-in-motion measured it (kN to N), where the manifest has axles."""
    if record.get("axle_loads") is None:
        return None
    loads = tuple(1e3 * float(w) for w in record["axle_loads"])
    return PassageVehicle(
        str(record.get("vehicle_class") or ""),
        float(sum(loads)),
        tuple(float(s) for s in record["axle_spacings"]),
        loads,
    )


def _weather(record: Mapping) -> PassageWeather | None:
    """The record's measured deck temperature, where its manifest has one (the true one, and
    the stiffness it implies, are not known)."""
    if record.get("temperature") is None:
        return None
    return PassageWeather(
        time=str(record["order"]),
        days=math.nan,
        temperature=math.nan,
        temperature_measured=float(record["temperature"]),
        stiffness_factor=math.nan,
    )
