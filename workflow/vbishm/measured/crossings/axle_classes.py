"""A fleet's vehicle classes, and which of them a crossing's gauges saw.

Weigh-in-motion systems name a crossing's class by its axles' spacings against a
classification scheme's [1]_. A girder's gauges blur a tandem or a light front axle when the
axles are unknown (:func:`vbishm.measured.crossings.events.identify`); with the fleet's classes known,
each class's axles are fitted at the crossing's speed, and the class that fits is its axles.

References
----------
.. [1] X. Yu, C. S. Cai and L. Deng, "State-of-the-art review on bridge weigh-in-motion
   technology", *Adv. Struct. Eng.* 19(9), 1514-1530, 2016.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class AxleClass:
    """A vehicle class as a weigh-in-motion system's classification scheme knows it [1]_: its
    axles' distances behind the front axle and their nominal shares of its weight.

    Attributes
    ----------
    name : str
    offsets : tuple of float
        m behind the front axle, 0 first, increasing.
    shares : tuple of float
        Each axle's nominal share of the weight (sum 1).
    """

    name: str
    offsets: tuple[float, ...]
    shares: tuple[float, ...]

    @classmethod
    def of(cls, name: str, model) -> AxleClass:
        """A vehicle model's class (:mod:`vbishm.simulation.vehicle`, ``trucks``): its static
        axle loads and their positions.

        Parameters
        ----------
        name : str
        model : VehicleModel
            Anything with ``system()`` giving ``offsets`` (m, 0 at the front, negative behind)
            and ``static_loads`` (N).
        """
        system = model.system()
        offsets = float(system.offsets[0]) - np.asarray(system.offsets, float)
        loads = np.asarray(system.static_loads, float)
        return cls(name, tuple(map(float, offsets)), tuple(map(float, loads / loads.sum())))


def study_classes(cfg: Mapping[str, Any]) -> tuple[AxleClass, ...]:
    """The classes a study says cross its bridge: its fleet's (``traffic.classes``), or its one
    vehicle's (``vehicle``, named by its model).

    Parameters
    ----------
    cfg : Mapping
        A study config, checked by the schema (its defaults filled).
    """
    from vbishm.simulation import from_config

    fleet = from_config.traffic(cfg)
    if fleet is not None:
        return tuple(AxleClass.of(c.name, c.model) for c in fleet.classes)
    return (AxleClass.of(str(cfg["vehicle"].get("model", "vehicle")), from_config.vehicle(cfg)),)


CLASS_SHARE = 0.5
"""A class fits a crossing only where each of its axles carries at least this part of its
nominal share (a lighter axle is one the record does not have)."""
CLASS_MARGIN = 0.005
"""A class with more axles is chosen only where its residual is this much smaller: with loads
free and non-negative, more axles always fit at least as well."""
FRONT_SEARCH, FRONT_STEP = 2.0, 0.05
"""m: the front axle searched this far either side of the unknown-axle fit's, on this grid."""


def classify(fine, v: float, front: float, classes: Sequence[AxleClass]):
    """The class whose axles fit a crossing, with its front axle's offset, residual and loads;
    None where no class takes a load at all.

    Each class's axles are fitted at speed ``v`` with their front axle on a grid around
    ``front``: its best fit where every axle carries at least :data:`CLASS_SHARE` of its
    nominal share (a class no such fit exists for is left out, unless every class is). The
    class with the fewest axles is chosen unless one with more lowers the residual by
    :data:`CLASS_MARGIN`: a tandem's extra axle, free and non-negative, always fits at least as
    well.

    Parameters
    ----------
    fine : object
        The crossing's least-squares problem, ``misfit(v, offsets) -> (residual, loads)``
        (:func:`vbishm.measured.crossings.events.identify`'s).
    v : float
        Its speed, m/s.
    front : float
        The front axle's offset found with the axles unknown, m.
    classes : sequence of AxleClass
        The fleet's classes.
    """
    fronts = np.arange(front - FRONT_SEARCH, front + FRONT_SEARCH + FRONT_STEP / 2, FRONT_STEP)
    carried: dict[str, tuple] = {}
    best: dict[str, tuple] = {}
    for kind in classes:
        offsets, nominal = np.asarray(kind.offsets), np.asarray(kind.shares)
        for f in fronts:
            residual, w = fine.misfit(v, f + offsets)
            if w.sum() <= 0:
                continue
            fit = (residual, float(f), w)
            if kind.name not in best or residual < best[kind.name][0]:
                best[kind.name] = fit
            if np.all(w / w.sum() >= CLASS_SHARE * nominal) and (
                kind.name not in carried or residual < carried[kind.name][0]
            ):
                carried[kind.name] = fit
    fits = carried or best
    ranked = sorted((k for k in classes if k.name in fits), key=lambda k: len(k.offsets))
    if not ranked:
        return None
    chosen = ranked[0]
    for kind in ranked[1:]:
        if fits[kind.name][0] < fits[chosen.name][0] * (1 - CLASS_MARGIN):
            chosen = kind
    residual, f, w = fits[chosen.name]
    return chosen, f, residual, w
