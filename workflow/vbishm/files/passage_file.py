"""The passage file (the contract's passage schema): one vehicle passage's records, checked on reading."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from vbishm.files.identity import identity_mismatch
from vbishm.files.store import checked, flatten, require, set_attrs, variable, writing

if TYPE_CHECKING:
    from vbishm.records import Passage

PASSAGE_VARIABLES = (
    # name, dims, units, long_name, extra attributes
    ("time", ("time",), "s", "time since the front axle reached the bridge", {"axis": "T"}),
    ("sensor_x", ("sensor",), "m", "sensor position from the left support", {}),
    ("x_road", ("x_road",), "m", "position along the road, 0 at the bridge entrance", {}),
    ("acceleration", ("sensor", "time"), "m s-2",
     "vertical bridge acceleration at the sensor (upward positive)", {"coordinates": "sensor_x"}),
    ("displacement", ("sensor", "time"), "m",
     "vertical bridge displacement at the sensor from static equilibrium (upward positive)",
     {"coordinates": "sensor_x"}),
    ("roughness", ("x_road",), "m", "road profile elevation under the wheels", {}),
    ("natural_frequency", ("mode",), "Hz", "natural frequency of the bridge in this damage state", {}),
)  # fmt: skip
"""The passage file's float variables (the contract's passage schema), from :class:`Passage` fields."""


def write_passage(path: str | os.PathLike, passage: Passage, attrs: Mapping[str, Any]) -> None:
    """Store one passage as the contract's passage file.

    Parameters
    ----------
    path : path-like
    passage : Passage
    attrs : mapping
        Global attributes: ``case``, ``severity``, ``role``, ``seed`` and every
        parameter used (nested mappings are flattened to dotted names).
    """
    with writing(path) as ds:
        ds.createDimension("time", passage.time.size)
        ds.createDimension("sensor", passage.sensor_x.size)
        ds.createDimension("x_road", passage.x_road.size)
        ds.createDimension("mode", passage.natural_frequency.size)
        modes = np.arange(1, passage.natural_frequency.size + 1)
        variable(ds, "mode", "i4", ("mode",), modes, None, "mode number")
        for name, dims, units, long_name, extra in PASSAGE_VARIABLES:
            variable(ds, name, "f8", dims, getattr(passage, name), units, long_name, **extra)
        _optional_records(ds, passage)
        set_attrs(ds, flatten(attrs))
        ds.passage_speed = passage.speed
        ds.passage_mass_factor = passage.mass_factor
        if passage.weather is not None:
            # the weather: what a feature file carries on for detection's compensation
            w = passage.weather
            ds.passage_time = w.time
            ds.passage_days = w.days
            ds.passage_temperature = w.temperature
            ds.passage_temperature_measured = w.temperature_measured
            ds.passage_stiffness_factor = w.stiffness_factor
        if passage.vehicle is not None:
            # which vehicle of the fleet crossed, truly (a deployment's measurement of it is the
            # deflection feature's, with its errors)
            v = passage.vehicle
            ds.passage_vehicle_class = v.vehicle_class
            ds.passage_gross_weight = v.gross_weight
            ds.passage_axle_spacings = np.asarray(v.axle_spacings, float)
            ds.passage_axle_loads = np.asarray(v.axle_loads, float)
        if passage.companions is not None:
            ds.passage_vehicles = 1 + len(passage.companions)
        for c in passage.companions or ():
            # one vehicle at most per lane besides the passage's (simulation.traffic.Traffic.companions)
            for key, value in companion_attrs(c).items():
                ds.setncattr(key, value)
        ds.Conventions = "CF-1.8"
        label = " ".join(f"{k} {attrs.get(k)}" for k in ("case", "severity", "role", "seed"))
        ds.title = f"vbishm passage: {label}"


def _optional_records(ds, passage: Passage) -> None:
    """The records a passage has only where its study asks: the vehicle's, the gauges', the
    wheel's deflectometer's, a measured record's carried channels."""
    own = passage.vehicle_records
    if own is not None and own.channels:
        # drive-by records: the crossing vehicle's instrumented DOFs (simulation.vehicle_channels)
        ds.createDimension("vehicle_channel", len(own.channels))
        variable(ds, "vehicle_acceleration", "f8", ("vehicle_channel", "time"), own.measured, "m s-2",
                 "the crossing vehicle's acceleration at each instrumented DOF (upward positive; "
                 "rad s-2 for a pitch), noise included", channels=" ".join(own.channels))  # fmt: skip
    if passage.strain is not None:
        # strain gauges at the sensors (simulation.strain_gauge_depth, or a measured record's)
        variable(ds, "strain", "f8", ("sensor", "time"), passage.strain, "1",
                 "bending strain at the sensor's gauge (tension positive), noise included",
                 coordinates="sensor_x")  # fmt: skip
    if passage.wheel_deflection is not None:
        # the crossing vehicle's deflectometer at its front wheel (simulation.wheel_deflection)
        variable(ds, "wheel_deflection", "f8", ("time",), passage.wheel_deflection, "m",
                 "the deck's deflection under the crossing vehicle's front wheel (upward positive; "
                 "0 off the deck), noise included")  # fmt: skip
    carried = passage.carried
    if carried is not None:
        # a measured record's force and inclination channels, which no family reads yet
        ds.createDimension("carried_channel", len(carried.names))
        variable(ds, "carried", "f8", ("carried_channel", "time"), carried.values, None,
                 "a measured channel no family reads (force N, inclination rad)",
                 channels=" ".join(carried.names), quantities=" ".join(carried.quantities),
                 channel_units=" ".join(carried.units),
                 positions=np.asarray(carried.x, float))  # fmt: skip


def companion_attrs(c) -> dict[str, Any]:
    """A companion's attributes, ``passage_<lane>_*``: what a passage file says of it."""
    return {
        f"passage_{c.lane}_vehicle_class": c.vehicle.vehicle_class,
        f"passage_{c.lane}_gross_weight": c.vehicle.gross_weight,
        f"passage_{c.lane}_axle_spacings": np.asarray(c.vehicle.axle_spacings, float),
        f"passage_{c.lane}_axle_loads": np.asarray(c.vehicle.axle_loads, float),
        f"passage_{c.lane}_speed": c.speed,
        f"passage_{c.lane}_entry_time": c.entry_time,
    }


MAX_ACCELERATION = 1e3
"""m s-2: no bridge deck under traffic comes near it; a larger stored value is corruption."""


MAX_STRAIN = 0.05
"""m/m: steel yields near 0.002 and concrete crushes near 0.0035; a larger stored value is corruption."""


def read_passage(path: str | os.PathLike, variables=("acceleration",)) -> dict[str, Any]:
    """Arrays and global attributes of a passage file, checked.

    Returns ``{"sensor_x", "time", <each of variables>, "attrs"}``.

    Raises
    ------
    CorruptFileError
        Unreadable, a checksum that does not match, or a value out of its range.
    """
    with checked(path) as ds:
        attrs = {k: ds.getncattr(k) for k in ds.ncattrs()}
        out = {name: ds[name][:].copy() for name in ("sensor_x", "time", *variables)}
        if "vehicle_acceleration" in variables:
            out["vehicle_channels"] = str(ds["vehicle_acceleration"].getncattr("channels")).split()
    mismatch = identity_mismatch(path, attrs)
    require(path, not mismatch, mismatch)
    span = float(attrs.get("bridge.span", np.inf))
    x, t = out["sensor_x"], out["time"]
    require(path, bool(np.all((x > 0) & (x < span))), f"sensor_x {x} outside the span (0, {span}) m")
    require(path, t.size > 1 and bool(np.all(np.diff(t) > 0)), "time is not increasing")
    for name in variables:
        v = out[name]
        if name == "strain":  # a measured record's sensor without a gauge: its whole row NaN
            v = v[~np.all(np.isnan(v), axis=-1)]
        require(path, bool(np.all(np.isfinite(v))), f"{name} has non-finite values")
    if "strain" in out:
        peak = float(np.nanmax(np.abs(out["strain"]), initial=0.0))
        require(path, peak < MAX_STRAIN, f"|strain| {peak:.3g} >= {MAX_STRAIN:g}")
    if "vehicle_acceleration" in out:
        peak = float(np.abs(out["vehicle_acceleration"]).max())
        require(path, peak < MAX_ACCELERATION, f"|vehicle_acceleration| {peak:.3g} >= {MAX_ACCELERATION:g}")
    if "acceleration" in out:
        peak = float(np.abs(out["acceleration"]).max())
        require(path, peak < MAX_ACCELERATION, f"|acceleration| {peak:.3g} m s-2 >= {MAX_ACCELERATION:g}")
    for name in ("displacement", "wheel_deflection"):
        if name in out:
            peak = float(np.abs(out[name]).max())
            require(path, peak < span, f"|{name}| {peak:.3g} m exceeds the span")
    out["attrs"] = attrs
    return out


def read_acceleration(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
    """(sensor_x, acceleration (sensor, time), global attributes) of a passage file, checked."""
    out = read_passage(path)
    return out["sensor_x"], out["acceleration"], out["attrs"]
