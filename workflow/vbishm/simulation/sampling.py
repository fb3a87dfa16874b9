"""From the integration grid to the stored record: anti-alias decimation, sensor noise.

The low-pass is a linear-phase Kaiser-window FIR applied centred (zero phase):
pass band up to 0.8 of the output Nyquist frequency, at least
``STOPBAND_ATTENUATION`` dB from the output Nyquist frequency up, so nothing
above Nyquist folds back. The caller provides ``half_length`` samples of
history on both sides of the record, so no filter transient reaches it.
"""

from __future__ import annotations

import numpy as np

STOPBAND_ATTENUATION = 80.0
"""dB."""
PASSBAND_EDGE = 0.8
"""Fraction of the output Nyquist frequency passed flat."""


def decimation_factor(time_step: float, sampling_rate: float) -> int:
    """The integer ratio (1 / time_step) / sampling_rate; the caller validated it.

    Parameters
    ----------
    time_step : float
        The integration step, s.
    sampling_rate : float
        The records' sampling rate, Hz.
    """
    return int(round(1.0 / (time_step * sampling_rate)))


def antialias_filter(factor: int) -> np.ndarray:
    """Odd-length, unit-DC-gain low-pass taps for decimation by ``factor`` (1: no filter).

    Parameters
    ----------
    factor : int
        The decimation factor (integration steps per stored sample).
    """
    if factor == 1:
        return np.ones(1)
    width = 2 * np.pi * (1 - PASSBAND_EDGE) * 0.5 / factor  # transition, rad/sample
    a = STOPBAND_ATTENUATION
    numtaps = int(np.ceil((a - 7.95) / (2.285 * width))) + 1
    numtaps += 1 - numtaps % 2
    beta = 0.1102 * (a - 8.7)
    cutoff = 0.5 * (1 + PASSBAND_EDGE) * 0.5 / factor  # cycles/sample, mid transition
    m = np.arange(numtaps) - (numtaps - 1) / 2
    taps = 2 * cutoff * np.sinc(2 * cutoff * m) * np.kaiser(numtaps, beta)
    return taps / taps.sum()


def filter_half_length(factor: int) -> int:
    """Samples of history the filter needs on each side of an output sample.

    Parameters
    ----------
    factor : int
        The decimation factor.
    """
    return (antialias_filter(factor).size - 1) // 2


def decimate(history: np.ndarray, first: int, count: int, factor: int) -> np.ndarray:
    """Low-pass ``history`` along axis 0 and pick ``count`` samples every ``factor``.

    Output sample m is the filtered value at input index ``first + m * factor``.
    The history must extend ``filter_half_length(factor)`` samples beyond the
    first and the last output sample.

    Parameters
    ----------
    history : ndarray
        The signal on the integration grid, time along axis 0.
    first : int
        The step of the first stored sample.
    count : int
        Samples kept.
    factor : int
        The decimation factor.
    """
    taps = antialias_filter(factor)
    half = (taps.size - 1) // 2
    idx = first + factor * np.arange(count)
    if idx[0] - half < 0 or idx[-1] + half >= history.shape[0]:
        raise ValueError("history too short for the anti-alias filter")
    windows = np.lib.stride_tricks.sliding_window_view(history, taps.size, axis=0)
    # windows[i] covers history[i : i + numtaps]; centred on idx means start idx - half
    picked = windows[idx - half]  # (count, ..., numtaps)
    return picked @ taps[::-1]


def add_noise(record: np.ndarray, ratio: float, rng: np.random.Generator) -> np.ndarray:
    """Add white Gaussian noise of std ``ratio`` x RMS of each row of ``record``.

    Parameters
    ----------
    record : ndarray
        Records, one per row (m s^-2 or m).
    ratio : float
        Noise std as a fraction of each row's RMS.
    rng : numpy.random.Generator
        The stream it draws from (:mod:`vbishm.streams`).
    """
    if ratio == 0:
        return record
    rms = np.sqrt(np.mean(record**2, axis=-1, keepdims=True))
    return record + ratio * rms * rng.standard_normal(record.shape)
