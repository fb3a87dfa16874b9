"""The layout of a study's results: where each passage's files lie, and which job makes them.

Every per-passage file lies at ``results/<study>/<kind>/<cell>/<case>/<severity>/<role>/<seed>.nc``
(the contract's layout): the severity as its path label
(:func:`~vbishm.states.severity_label`), the passage index as three digits.
A passage stage's job makes one passage, or a bundle of one state's consecutive
passages (``passages_per_job``).
"""

from __future__ import annotations

from typing import NamedTuple

PASSAGE = "passages/{cell}/{case}/{severity}/{role}/{seed}.nc"
FEATURE = "features/{cell}/{case}/{severity}/{role}/{seed}.nc"
DEFLECTION = "deflection/{cell}/{case}/{severity}/{role}/{seed}.nc"
"""Per-passage files, relative to ``results/<study>``."""
FEATURE_STORE = "features/{cell}/{case}/{severity}/{role}.nc"
DEFLECTION_STORE = "deflection/{cell}/{case}/{severity}/{role}.nc"
"""A state's stores: every passage of one (cell, case, severity, role) of a family in one file
(:mod:`vbishm.files.state_store`), beside the folder of its per-passage files."""


class Key(NamedTuple):
    """A passage's place in a cell, as its paths name it."""

    case: str
    severity: str
    """The severity's path label."""
    role: str
    seed: str
    """The passage label: the passage index, three digits (``007``)."""

    def path(self, pattern: str, cell: str) -> str:
        return pattern.format(cell=cell, **self._asdict())


def passage_label(index: int) -> str:
    """The path label of passage index ``index`` (the ``seed`` wildcard): 0 -> '000'."""
    return f"{index:03d}"


class Bundle(NamedTuple):
    """The passages one job of a passage stage makes.

    ``labels`` None: one job per passage, ``seed`` a wildcard of the rule's
    paths. Otherwise the rule's paths name each passage label and keep (cell,
    case, severity, role) as wildcards, so that one job makes one state's
    consecutive passages.
    """

    suffix: str
    """The rule's name suffix (``__000_009``), empty for one job per passage."""
    labels: tuple[str, ...] | None
    roles: str
    """The roles it serves, as a regular expression (``baseline|test``)."""

    def outputs(self, pattern: str) -> list[str]:
        """``pattern`` for each passage of the bundle, or as it is (``{seed}`` a wildcard)."""
        if self.labels is None:
            return [pattern]
        return [pattern.replace("{seed}", label) for label in self.labels]

    def log(self, pattern: str) -> str:
        """A job's log or benchmark file: per passage, or per bundle (first-last label)."""
        if self.labels is None:
            return pattern
        return pattern.replace("{seed}", f"{self.labels[0]}-{self.labels[-1]}")

    def runtime(self, minutes_per_passage: float) -> float:
        """Minutes of wall time a job of the bundle asks for."""
        return minutes_per_passage * (1 if self.labels is None else len(self.labels))


def bundles(n_baseline: int, n_test: int, per_job: int) -> list[Bundle]:
    """The passage stages' rules: one job per passage (``per_job`` 1), or one rule per range of
    passage indices, so that adding a passage reruns only the last bundle of each state."""
    if per_job == 1:
        return [Bundle("", None, "baseline|test")]
    ranges: dict[tuple[int, int], list[str]] = {}
    for role, n in (("baseline", n_baseline), ("test", n_test)):
        for start in range(0, n, per_job):
            ranges.setdefault((start, min(start + per_job, n)), []).append(role)
    return [
        Bundle(
            f"__{passage_label(a)}_{passage_label(b - 1)}",
            tuple(passage_label(i) for i in range(a, b)),
            "|".join(roles),
        )
        for (a, b), roles in ranges.items()
    ]
