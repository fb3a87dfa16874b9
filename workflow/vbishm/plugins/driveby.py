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
    from vbishm.features.driveby import axle_residual, contact_acceleration, first_frequency

    rate = records.sampling_rate
    on = records.time <= records.span / records.speed
    if response == "contact":
        system = vehicle_of(records.attrs).system()
        if tuple(records.vehicle_channels) != tuple(system.dof_names):
            raise ValueError(
                f"the contact-point response needs every DOF of the vehicle {list(system.dof_names)} "
                f"in simulation.vehicle_channels, not {list(records.vehicle_channels)}"
            )
        contacts = contact_acceleration(system, records.vehicle_acceleration, rate, cutoff)
        signal = contacts[0]
        if roughness == "axles":
            if contacts.shape[0] < 2:
                raise ValueError("roughness: axles needs two contacts on the wheel path; the vehicle has one")
            spacing = float(system.offsets[0] - system.offsets[-1])
            signal = axle_residual(contacts[0], contacts[-1], spacing, records.speed, rate)
        elif roughness != "none":
            raise ValueError(f"roughness {roughness!r}: 'axles' or 'none'")
    elif response == "channel":
        name = channel or records.vehicle_channels[0]
        signal = records.vehicle_acceleration[list(records.vehicle_channels).index(name)]
    else:
        raise ValueError(f"response {response!r}: 'contact' or 'channel'")
    if not np.all(np.isfinite(signal[on])):
        return Features(("first_frequency",), ("Hz",), np.full((1, 1), np.nan))
    est = first_frequency(signal[on], rate, (float(band[0]), float(band[1])))
    return Features(
        ("first_frequency",), ("Hz",), np.array([[est.frequency_hz]]), {"resolution_hz": est.resolution_hz}
    )
