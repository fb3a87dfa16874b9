"""Family locators: each state's zone from a family's features (``FamilyInfo.locate``).

A family that knows what a zone does to its features may declare a locator beside them. The
workflow calls it in the family's detection job with the baseline's and every state's features
and a :class:`LocateContext`, and its answers join the family's summary.csv. The strain family's
(:func:`strain_zones`) fits the FE statics' templates of its gauges' line areas
(:mod:`vbishm.detection.strain`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vbishm.detection.strain.zone import StrainZone
from vbishm.simulation.bridge.girder import Bridge

ZONE_LENGTH_M = 1.0
"""The candidate zones' length where a study states none (``damage.length``), m."""


@dataclass(frozen=True, eq=False)
class LocateContext:
    """What a locator knows of the study beside the features.

    Attributes
    ----------
    sensor_x : ndarray (sensor,)
        The sensors' positions, m from the first support.
    feature_names : tuple of str
        The features' names, in the order of the matrices' last axis.
    labels : tuple of str
        Each state's label (``case/severity``), in the order of the test matrix's first axis.
    bridge : Bridge
        The study's girder (``bridge``).
    zone_length : float
        The candidate zones' length, m (``damage.length``, else :data:`ZONE_LENGTH_M`).
    confidence : float
        Coverage of each interval (``detection.zones.confidence``).
    false_zone_rate : float
        Probability that a healthy state is given a zone (``detection.zones.false_zone_rate``).
    seed : int
        The study's seed (``observations.seed``): each state draws from
        :func:`vbishm.streams.family_zones`.
    family : str
        The family's folder name (the stream's key).
    """

    sensor_x: np.ndarray
    feature_names: tuple[str, ...]
    labels: tuple[str, ...]
    bridge: Bridge
    zone_length: float
    confidence: float
    false_zone_rate: float
    seed: int
    family: str

    @classmethod
    def of(cls, cfg: Mapping[str, Any], sensor_x, feature_names, labels, family: str) -> LocateContext:
        """The context of a study config (checked, its defaults filled).

        Parameters
        ----------
        cfg : Mapping
            The study config.
        sensor_x : array_like
            The sensors' positions, m.
        feature_names : sequence of str
            The features' names.
        labels : sequence of str
            The states' labels.
        family : str
            The family's folder name.
        """
        from vbishm.detection.deflection.zone_settings import ZoneSettings
        from vbishm.simulation.from_config import bridge

        zones = ZoneSettings.from_config(cfg.get("detection", {}))
        length = float((cfg.get("damage") or {}).get("length", ZONE_LENGTH_M))
        seed = int(cfg["observations"]["seed"])
        return cls(
            np.asarray(sensor_x, float), tuple(feature_names), tuple(labels), bridge(cfg), length,
            zones.confidence, zones.false_zone_rate, seed, family,
        )  # fmt: skip


def strain_zones(baseline: np.ndarray, test: np.ndarray, context: LocateContext) -> list[StrainZone]:
    """Each state's zone from the gauges' strain-line areas (:func:`vbishm.detection.strain.zone.locate`).

    Parameters
    ----------
    baseline : ndarray (passage, gauge, feature)
        The healthy baseline's features, NaN where a passage gave none.
    test : ndarray (state, passage, gauge, feature)
        Every state's test features, NaN-padded.
    context : LocateContext
        The study's girder, gauges, zone length and interval settings.
    """
    from vbishm import streams
    from vbishm.detection.strain.templates import area_templates
    from vbishm.detection.strain.zone import locate

    area = context.feature_names.index("area")
    templates = area_templates(context.bridge, context.sensor_x, context.zone_length)
    out = []
    for k, label in enumerate(context.labels):
        rng = np.random.default_rng(streams.family_zones(context.seed, context.family, label))
        out.append(locate(baseline[:, :, area], test[k, :, :, area], templates, context.confidence,
                          context.false_zone_rate, rng))  # fmt: skip
    return out


def as_variables(zones: Sequence[StrainZone]) -> dict[str, tuple[str, np.ndarray]]:
    """The answers as a detection dataset's variables over ``state`` (``located_<field>``).

    Parameters
    ----------
    zones : sequence of StrainZone
        One per state.
    """
    from dataclasses import fields

    return {
        f"located_{f.name}": ("state", np.array([getattr(z, f.name) for z in zones]))
        for f in fields(StrainZone)
    }
