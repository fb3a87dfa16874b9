"""The bridge's first natural frequencies from one passage's free vibration, by peak picking.

After the vehicle's last axle has left the span, the deck vibrates freely in its own modes.
Each sensor's record from then on is transformed (zero-padded ``pad`` times, no window: the
free vibration decays within the record, which acts as an exponential window), and in each
frequency band the highest peak of the magnitude is refined by fitting a parabola to the
log magnitude at the peak bin and its two neighbours [1]_ [2]_. The features per sensor are
one frequency per band (Hz); beside them each passage notes the record's resolution, 1 / T Hz
for T seconds of free vibration (the spacing at which two frequencies could still be told
apart), which is what a shorter record allows.

References
----------
.. [1] R. Brincker and C. E. Ventura, *Introduction to Operational Modal Analysis*, Wiley,
   2015, ch. 10: frequency-domain identification by peak picking.
.. [2] T. Grandke, "Interpolation algorithms for discrete Fourier transforms of weighted
   signals", *IEEE Trans. Instrum. Meas.* 32(2), 350-355, 1983.
"""

from __future__ import annotations

import numpy as np

from vbishm.plugins.contract import Features, Records, feature_family

VERSION = "0.1.0"


def free_vibration(records: Records, margin_s: float, vehicle_m: float) -> np.ndarray:
    """The samples after the last axle has left the span (``vehicle_m`` behind the front one),
    plus ``margin_s`` seconds: a boolean mask over ``records.time``."""
    leaves = (records.span + vehicle_m) / records.speed + margin_s
    return records.time >= leaves


def peak_frequency(x: np.ndarray, rate: float, band: tuple[float, float], pad: int) -> float:
    """The frequency (Hz) of the highest spectral peak of ``x`` in ``band``, interpolated; NaN
    when the record is not finite or the band holds no interior peak."""
    if x.size < 8 or not np.all(np.isfinite(x)):
        return float("nan")
    n = pad * x.size
    magnitude = np.abs(np.fft.rfft(x - x.mean(), n))
    freqs = np.fft.rfftfreq(n, 1.0 / rate)
    inside = np.flatnonzero((freqs >= band[0]) & (freqs <= band[1]))
    if inside.size < 3:
        return float("nan")
    k = int(inside[np.argmax(magnitude[inside])])
    if k in (inside[0], inside[-1]) or magnitude[k] <= 0:
        return float("nan")  # the band's edge: no peak inside it
    a, b, c = np.log(magnitude[k - 1 : k + 2])
    shift = 0.5 * (a - c) / (a - 2 * b + c)
    return float((k + shift) * rate / n)


@feature_family("modal", VERSION, channels=("acceleration",))
def modal_frequencies(
    records: Records,
    bands: tuple[tuple[float, float], ...] = ((1.0, 3.5),),
    margin_s: float = 0.5,
    vehicle_m: float = 10.0,
    pad: int = 16,
    min_seconds: float = 2.0,
) -> Features:
    """The first natural frequencies seen by each sensor after the vehicle has left.

    Parameters
    ----------
    records : Records
        One passage's accelerations (m s^-2).
    bands : sequence of (float, float)
        Frequency bands (Hz), one frequency identified in each.
    margin_s : float
        Seconds after the last axle leaves before the free vibration is taken, s.
    vehicle_m : float
        The longest vehicle's length from front to last axle, m.
    pad : int
        Zero-padding factor of the transform.
    min_seconds : float
        The shortest free vibration (s) identified at all; shorter gives NaN frequencies.

    Returns
    -------
    Features
        ``f1 ... fk`` (Hz) per sensor, NaN where the free vibration is shorter than
        ``min_seconds``; notes ``free_vibration_s`` (s) and ``resolution_hz`` (1 / T, Hz).
    """
    mask = free_vibration(records, margin_s, vehicle_m)
    seconds = float(mask.sum()) / records.sampling_rate
    names = tuple(f"f{i + 1}" for i in range(len(bands)))
    values = np.full((len(records.sensor_x), len(names)), np.nan)
    if seconds >= min_seconds:
        for s, record in enumerate(records.acceleration):
            for i, band in enumerate(bands):
                values[s, i] = peak_frequency(record[mask], records.sampling_rate, tuple(band), pad)
    notes = {"free_vibration_s": seconds, "resolution_hz": 1.0 / seconds if seconds > 0 else float("inf")}
    return Features(names, ("Hz",) * len(names), values, notes)
