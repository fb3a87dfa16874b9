"""Where is the damage? Location rules on per-sensor damage indices."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def argmax_location(sensor_x: np.ndarray, index: np.ndarray, centres: Sequence[float]) -> tuple[float, float]:
    """(sensor with the largest index, its distance to the nearest true centre), m.

    NaN for a state without a centre (healthy) or without a finite index.
    """
    if not centres or not np.any(np.isfinite(index)):
        return float("nan"), float("nan")
    est = float(sensor_x[int(np.nanargmax(index))])
    return est, float(min(abs(est - c) for c in centres))


def locate_states(
    sensor_x: np.ndarray, index: np.ndarray, centres: Sequence[Sequence[float]]
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`argmax_location` for every state: (estimate, error), each of shape (state,)."""
    out = np.array([argmax_location(sensor_x, index[k], c) for k, c in enumerate(centres)], dtype=float)
    out = out.reshape(len(centres), 2)
    return out[:, 0], out[:, 1]


def relative_index(index: np.ndarray, healthy: int) -> np.ndarray:
    """Each sensor's index divided by its own healthy-test index (sensors differ in scatter)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return index / index[healthy]
