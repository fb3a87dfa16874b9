"""Every random stream the study seed spawns, in one table: one function per stream.

Every random draw of a study comes from ``numpy.random.SeedSequence(seed, spawn_key=key)``
with ``seed`` the study's ``observations.seed`` and ``key`` one of the rows below (never
global state), so a study is reproducible to the bit and adding passages, states or
sensors leaves every existing draw alone [1]_:

=========================  ===================================  ============================
spawn key                  stream                               used by
=========================  ===================================  ============================
``(role, index, purpose)`` one passage's draws for one purpose  :func:`passage`
                           (role 0 baseline, 1 test;
                           :data:`PURPOSES`)
``(2,)``, ``(2, lane)``    the study's one road (a lane's)      :func:`road`
``(3,)``                   the study's weather                  :func:`weather`
``(4,)``                   the deflection threshold's           :func:`deflection_null`
                           synthetic healthy draws
``(5, crc32(label))``      a state's zone tests and bootstrap   :func:`deflection_zones`
``(6, sensor)``            the latent compensation's threshold  :func:`latent`
``(7, role, index, k)``    a plug-in family's draws for one     :func:`plugin`
                           passage (``Records.rng(k)``)
``(8, crc32(label))``      a state's bearing-or-zone bootstrap  :func:`deflection_bearing`
=========================  ===================================  ============================

Every state crossed with the same test index sees the same road, speed, mass and noise
draws (common random numbers), which is what makes two states' distances comparable.

:func:`coverage_study` is the one stream of another root: the coverage benchmark's
studies, drawn from their own entropy, none of them a shipped study.

References
----------
.. [1] NumPy, "Parallel random number generation": ``SeedSequence`` and ``spawn_key``,
   https://numpy.org/doc/stable/reference/random/parallel.html
"""

from __future__ import annotations

import zlib

import numpy as np

from vbishm.errors import ParameterError

ROLES = {"baseline": 0, "test": 1}
"""A passage's role as the first entry of its spawn key."""
PURPOSES = {
    "roughness": 0,
    "operation": 1,
    "noise": 2,
    "speed_measurement": 3,
    "time": 4,
    "temperature": 5,
    "traffic": 6,
    "weigh_in_motion": 7,
    "company": 8,
    "company_measurement": 9,
}
"""A passage's streams by purpose: the last entry of its spawn key (append new ones only)."""
ROAD, WEATHER, DEFLECTION_NULL, DEFLECTION_ZONES, LATENT, PLUGIN, DEFLECTION_BEARING = 2, 3, 4, 5, 6, 7, 8
FAMILY_ZONES = 9
"""The study-wide streams' first spawn-key entries."""


def _sequence(seed: int, *key: int) -> np.random.SeedSequence:
    return np.random.SeedSequence(int(seed), spawn_key=tuple(int(k) for k in key))


def _role(role: str) -> int:
    """A passage role's spawn-key entry."""
    if role not in ROLES:
        raise ParameterError("role", role, f"one of {sorted(ROLES)}")
    return ROLES[role]


def passage(study_seed: int, role: str, index: int, purpose: str) -> np.random.SeedSequence:
    """One passage's stream for one purpose (``roughness``, ``operation``, ``noise``, ...)."""
    return _sequence(study_seed, _role(role), int(index), PURPOSES[purpose])


def road(study_seed: int, lane: int = 0) -> np.random.SeedSequence:
    """The study's single road (``roughness.per_passage: false``); lane 1 is the other lane's."""
    return _sequence(study_seed, ROAD) if lane == 0 else _sequence(study_seed, ROAD, lane)


def weather(study_seed: int) -> np.random.SeedSequence:
    """The study's weather noise on its hourly grid."""
    return _sequence(study_seed, WEATHER)


def deflection_null(study_seed: int) -> np.random.SeedSequence:
    """The deflection family's synthetic healthy draws for its existence threshold (detection
    and the monitoring chart draw the same)."""
    return _sequence(study_seed, DEFLECTION_NULL)


def deflection_zones(study_seed: int, label: str) -> np.random.SeedSequence:
    """A state's zone tests and bootstrap, keyed by its label (``case/severity``), so that
    adding a state leaves the others' draws alone."""
    return _sequence(study_seed, DEFLECTION_ZONES, zlib.crc32(label.encode()))


def deflection_bearing(study_seed: int, label: str) -> np.random.SeedSequence:
    """A state's bootstrap of whether a bearing or a zone explains its change, keyed by its
    label as :func:`deflection_zones` is (its own stream: studies that fit no bearing keep every
    zone draw they had)."""
    return _sequence(study_seed, DEFLECTION_BEARING, zlib.crc32(label.encode()))


def family_zones(study_seed: int, family: str, label: str) -> np.random.SeedSequence:
    """A family's locator's draws for one state (:attr:`vbishm.plugins.contract.FamilyInfo.locate`),
    keyed by the family's folder name and the state's label as :func:`deflection_zones` is."""
    return _sequence(study_seed, FAMILY_ZONES, zlib.crc32(family.encode()), zlib.crc32(label.encode()))


def latent(study_seed: int, sensor: int) -> np.random.SeedSequence:
    """The latent weather compensation's threshold draws for one sensor."""
    return _sequence(study_seed, LATENT, sensor)


def plugin(study_seed: int, role: str, index: int, key: int = 0) -> np.random.SeedSequence:
    """A plug-in family's stream for one passage (its ``key``-th), the only randomness the
    family contract allows (:meth:`vbishm.plugins.contract.Records.rng`)."""
    return _sequence(study_seed, PLUGIN, _role(role), int(index), int(key))


def coverage_study(entropy: int, index: int) -> np.random.SeedSequence:
    """The conditions of the coverage benchmark's study ``index`` (its own root entropy)."""
    return _sequence(entropy, index)
