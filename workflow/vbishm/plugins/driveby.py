"""A drive-by feature family on the plug-in contract: the bridge's first frequency seen from the truck.

One number per passage: the peak of the crossing vehicle's response spectrum in a band where
the bridge's first frequency is sought, read off its contact-point response (the vehicle's own
resonance removed, :func:`vbishm.features.driveby.contact_acceleration`; every DOF of the
vehicle instrumented) or off one instrumented DOF as it is. Each passage's resolution, 1 / T of
the crossing (v / L), is stored beside it as a note: one crossing cannot tell apart frequencies
closer than that, so a change of the bridge's frequency below it is seen, if at all, only in
the mean of many passages [1]_.

Declared in ``features.plugins``::

    features:
      plugins:
        driveby:
          family: vbishm.plugins.driveby:bridge_frequency
          params: {band: [1.0, 4.0], roughness: axles}

References
----------
.. [1] A. Malekjafarian, P. J. McGetrick and E. J. OBrien, "A review of indirect bridge
   monitoring using passing vehicles", *Shock Vib.* 2015, 286139.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vbishm.plugins.builtin import vehicle_of
from vbishm.plugins.contract import Features, Records, feature_family

DRIVEBY_VERSION = "1"


def _within_nyquist(
    sampling_rate: float, band: Sequence[float] = (1.0, 4.0), cutoff: float = 20.0, **_
) -> None:
    """The band and the contact response's roll-off below the records' Nyquist frequency."""
    nyquist = sampling_rate / 2
    lo, hi = (float(b) for b in band)
    if not 0 < lo < hi < nyquist:
        raise ValueError(
            f"band [{lo:g}, {hi:g}] Hz below {nyquist:g} Hz, the Nyquist frequency of records at "
            f"{sampling_rate:g} Hz (above 0, low end first)"
        )
    if not 0 < cutoff < nyquist:
        raise ValueError(
            f"cutoff {cutoff:g} Hz below the Nyquist frequency {nyquist:g} Hz of {sampling_rate:g} Hz"
        )


@feature_family(
    "driveby_frequency",
    DRIVEBY_VERSION,
    channels=("vehicle_acceleration",),
    per="passage",
    check=_within_nyquist,
)
def bridge_frequency(
    records: Records,
    band: Sequence[float] = (1.0, 4.0),
    response: str = "contact",
    channel: str = "",
    cutoff: float = 20.0,
    roughness: str = "axles",
) -> Features:
    """The bridge's first frequency from the crossing vehicle's records, with its resolution.

    Parameters
    ----------
    records : Records
        One passage: the vehicle's instrumented DOFs' accelerations, its speed, the span.
    band : (float, float)
        Where the first frequency is sought, Hz (above the driving frequency v / L).
    response : str
        ``contact``: the front contact's response (every DOF of the vehicle instrumented);
        ``channel``: the DOF ``channel``'s record as it is.
    channel : str
        The DOF read with ``response: channel`` (its first instrumented DOF where empty).
    cutoff : float
        The contact-point response's roll-off, Hz.
    roughness : str
        ``axles``: the front contact's response less the rear's advanced by their spacing over
        the speed, the road cancelled (:func:`vbishm.features.driveby.axle_residual`; blind at
        k v / d); ``none``: the front contact's response as it is.

    Returns
    -------
    Features
        ``first_frequency`` (Hz), one row for the passage; its ``resolution_hz`` as a note.
    """
    from vbishm.features.driveby import first_frequency

    rate = records.sampling_rate
    on = records.time <= records.span / records.speed
    signal = _truck_signal(records, response, channel, cutoff, roughness)
    if not np.all(np.isfinite(signal[on])):
        return Features(("first_frequency",), ("Hz",), np.full((1, 1), np.nan))
    est = first_frequency(signal[on], rate, (float(band[0]), float(band[1])))
    return Features(
        ("first_frequency",), ("Hz",), np.array([[est.frequency_hz]]), {"resolution_hz": est.resolution_hz}
    )


def _truck_signal(records: Records, response: str, channel: str, cutoff: float, roughness: str) -> np.ndarray:
    """The truck's record a drive-by family reads: its front contact's response (the road
    cancelled by the axles' residual where asked) or one instrumented DOF's as it is."""
    from vbishm.features.driveby import axle_residual, contact_acceleration

    rate = records.sampling_rate
    if response == "channel":
        name = channel or records.vehicle_channels[0]
        return records.vehicle_acceleration[list(records.vehicle_channels).index(name)]
    if response != "contact":
        raise ValueError(f"response {response!r}: 'contact' or 'channel'")
    system = vehicle_of(records.attrs).system()
    if tuple(records.vehicle_channels) != tuple(system.dof_names):
        raise ValueError(
            f"the contact-point response needs every DOF of the vehicle {list(system.dof_names)} "
            f"in simulation.vehicle_channels, not {list(records.vehicle_channels)}"
        )
    contacts = contact_acceleration(system, records.vehicle_acceleration, rate, cutoff)
    if roughness == "none":
        return contacts[0]
    if roughness != "axles":
        raise ValueError(f"roughness {roughness!r}: 'axles' or 'none'")
    if contacts.shape[0] < 2:
        raise ValueError("roughness: axles needs two contacts on the wheel path; the vehicle has one")
    spacing = float(system.offsets[0] - system.offsets[-1])
    return axle_residual(contacts[0], contacts[-1], spacing, records.speed, rate)


@feature_family("driveby_arima", DRIVEBY_VERSION, channels=("vehicle_acceleration",), per="passage")
def truck_arima(
    records: Records,
    order: Sequence[int] = (3, 0, 2),
    response: str = "contact",
    channel: str = "",
    cutoff: float = 20.0,
    roughness: str = "none",
) -> Features:
    """The seed paper's ARIMA coefficients on the truck's side: fitted to the crossing vehicle's
    record while it is on the bridge (its contact-point response, or one DOF's record).

    Parameters
    ----------
    records : Records
        One passage: the vehicle's instrumented DOFs' accelerations, its speed, the span.
    order : (int, int, int)
        (p, d, q) of the ARIMA model.
    response, channel, cutoff, roughness
        The truck's record, as :func:`bridge_frequency` reads it.

    Returns
    -------
    Features
        One coefficient per AR and MA term (dimensionless), one row for the passage; NaN where
        the fit did not converge or the record is not finite.
    """
    from vbishm.features.arima import ArimaSpec, fit

    spec = ArimaSpec(order=tuple(int(k) for k in order))
    on = records.time <= records.span / records.speed
    signal = _truck_signal(records, response, channel, cutoff, roughness)[on]
    values = np.full((1, len(spec.terms)), np.nan)
    if np.all(np.isfinite(signal)):
        result = fit(signal, spec)
        if result.converged:
            values[0] = result.coefficients
    return Features(tuple(spec.terms), ("1",) * len(spec.terms), values)


@feature_family("driveby_deflection", DRIVEBY_VERSION, channels=("wheel_deflection",), deterministic=False)
def wheel_flexibility(
    records: Records, cutoff: float = 0.5, position_step: float = 0.5, weight_error: float = 0.005
) -> Features:
    """The deck's flexibility under the truck's front wheel, read at each sensor's station: the
    quasi-static part of its deflectometer's record (``simulation.wheel_deflection``) [2]_ over
    the truck's weighed weight.

    The wheel's deflection at each position of the front wheel is the static deflection there
    under the truck's axles, so its quasi-static line over the truck's weight is the girder's
    flexibility where the truck stands (m per N), and a zone of lost stiffness raises it most
    where the wheel is over the zone. The line is low-passed (as the deflection family's) and
    taken at every ``position_step`` while the wheel is on the deck; each sensor's features are
    its mean and its slope (least squares) over the sensor's station, the stretch of deck nearer
    to that sensor than to any other, so the detection's location is a station's (a truck-only
    study keeps its sensors as stations). The slope is there for the location: with the mean
    alone, one number per station, each station's healthy median D^2 over ten passages is too
    uncertain for the detection's robust location (on config/driveby.yaml it put D1 at 35 m).
    Each sample stays where the front wheel is: at the axles' load centroid instead (3.4 m
    behind on the half car), every zone of config/driveby.yaml landed a station short.

    The truck is weighed before it drives (its fuel and driver vary its weight from passage to
    passage): its weight is the nominal vehicle's times the passage's mass factor, with a
    weighing error of ``weight_error`` (the std, a fraction) drawn from ``records.rng()``.
    Dividing by the line's own mean instead needs no scale, but takes the zone's rise out of the
    rest of the deck: every station away from the zone then falls, and the detection's largest
    change can be a fall far from the zone. Records without a mass factor (a measured record's
    is NaN) take the nominal weight.

    Parameters
    ----------
    records : Records
        One passage: the deflection under the front wheel (m), its speed (m/s), the span (m),
        the study's vehicle and the passage's mass factor in its attributes.
    cutoff : float
        Low-pass corner, Hz: below the truck's body bounce and the bridge's first frequency.
    position_step : float
        Spacing of the wheel positions, m.
    weight_error : float
        The weighing's std as a fraction of the weight.

    Returns
    -------
    Features
        ``flexibility`` (m N-1) and ``slope`` (N-1) per sensor's station; NaN where the record
        is not finite or the station holds fewer than two positions.

    References
    ----------
    .. [2] E. J. OBrien and J. Keenahan, "Drive-by damage detection in bridges using the
       apparent profile", *Struct. Control Health Monit.* 22, 813-825, 2015.
    """
    from vbishm.features.deflection import DeflectionSpec, quasi_static

    names, units = ("flexibility", "slope"), ("m N-1", "N-1")
    x = np.asarray(records.sensor_x, float)
    values = np.full((x.size, 2), np.nan)
    signal = np.asarray(records.wheel_deflection, float)
    weighed = 1.0 + weight_error * records.rng().standard_normal()
    if not np.all(np.isfinite(signal)):
        return Features(names, units, values)
    weight = float(vehicle_of(records.attrs).system().static_loads.sum())
    factor = float(records.attrs.get("passage_mass_factor", np.nan))  # a measured record's is NaN
    weight *= (factor if np.isfinite(factor) else 1.0) * weighed
    grid = np.arange(position_step / 2, records.span, position_step)
    spec = DeflectionSpec(cutoff=cutoff, position_step=position_step)
    line = quasi_static(signal[None, :], records.time, records.speed, grid, spec)[0] / weight
    edges = np.concatenate([[0.0], (x[1:] + x[:-1]) / 2, [records.span]])
    station = np.clip(np.searchsorted(edges, grid, side="right") - 1, 0, x.size - 1)
    for i in range(x.size):
        at, here = grid[station == i], line[station == i]
        if at.size > 1:
            values[i] = here.mean(), np.polyfit(at - at.mean(), here, 1)[0]
    return Features(names, units, values)
