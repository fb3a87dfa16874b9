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
