"""The layout of a study's results: where each passage's files lie, and which job makes them.

Every per-passage file lies at ``results/<study>/<kind>/<cell>/<case>/<severity>/<role>/<seed>.nc``
(the contract's layout): the severity as its path label
(:func:`~vbishm.states.severity_label`), the passage index as three digits.
A passage stage's job makes one passage, or a bundle of one state's consecutive
passages (``passages_per_job``).
"""

from __future__ import annotations

from typing import NamedTuple

STATE = "{cell}/{case}/{severity}/{role}"
"""One state's passages of one role in one cell: the folder of their per-passage files."""
NOMINAL = "nominal"
"""The one cell of a study without a grid."""


def per_passage(folder: str, suffix: str = ".nc") -> str:
    """The pattern of a per-passage file under ``folder`` (a kind, or ``logs/<stage>``)."""
    return f"{folder}/{STATE}/{{seed}}{suffix}"


def per_state(folder: str, suffix: str = ".nc") -> str:
    """The pattern of a state's file under ``folder`` (a family's store, or its log)."""
    return f"{folder}/{STATE}{suffix}"


PASSAGE = per_passage("passages")
FEATURE = per_passage("features")
DEFLECTION = per_passage("deflection")
"""Per-passage files, relative to ``results/<study>``."""
FEATURE_STORE = per_state("features")
DEFLECTION_STORE = per_state("deflection")
"""A state's stores: every passage of one (cell, case, severity, role) of a family in one file
(:mod:`vbishm.files.state_store`), beside the folder of its per-passage files."""


def stage_log(stage: str) -> str:
    """A per-passage job's log (``logs/<stage>/...``)."""
    return per_passage(f"logs/{stage}", ".log")


def stage_benchmark(stage: str) -> str:
    """A per-passage job's Snakemake benchmark (``benchmarks/<stage>/...``)."""
    return per_passage(f"benchmarks/{stage}", ".tsv")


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


ALIGNED = 100
"""Bundles whose size divides ``ALIGNED`` are aligned to the hundreds of the passage index: one
rule makes such a bundle in every hundred (the ``{hundreds}`` wildcard, the label less its last
two digits). Snakemake finds a file's rule by walking every output pattern that shares its
prefix, so a rule per bundle, naming each of its files, puts about one pattern per passage of a
state in every lookup (4,500 in a state of 4,500 passages), aligned rules at most ``ALIGNED``."""
HUNDREDS = "hundreds"
"""The aligned rules' wildcard: a passage label less its last two digits. It is the label's
head, not a key of the passage, so no file's metadata records it
(:func:`vbishm.pipeline.job.job_metadata`)."""


class Bundle(NamedTuple):
    """The passages one job of a passage stage makes.

    ``labels`` None: one job per passage, ``seed`` a wildcard of the rule's
    paths. Otherwise the rule's paths name each passage label and keep (cell,
    case, severity, role) as wildcards, so that one job makes one state's
    consecutive passages; in an aligned bundle (``hundreds`` not empty) the labels
    are the last two digits, after the ``{hundreds}`` wildcard.
    """

    suffix: str
    """The rule's name suffix (``__000_009``, ``__each_hundred_00_24_test``), empty for one job
    per passage."""
    labels: tuple[str, ...] | None
    roles: str
    """The roles it serves, as a regular expression (``baseline|test``)."""
    hundreds: tuple[str, ...] = ()
    """An aligned bundle's hundreds, one job each (``0``, ``1``, ... ``44``)."""

    def outputs(self, pattern: str) -> list[str]:
        """``pattern`` for each passage of the bundle, or as it is (``{seed}`` a wildcard)."""
        if self.labels is None:
            return [pattern]
        head = "{" + HUNDREDS + "}" if self.hundreds else ""
        return [pattern.replace("{seed}", head + label) for label in self.labels]

    def log(self, pattern: str) -> str:
        """A job's log or benchmark file: per passage, or per bundle (first-last label)."""
        if self.labels is None:
            return pattern
        names = self.outputs("{seed}")
        return pattern.replace("{seed}", f"{names[0]}-{names[-1]}")

    def constraints(self) -> dict[str, str]:
        """The rule's wildcard constraints: its roles, and an aligned bundle's hundreds."""
        hundreds = {HUNDREDS: "|".join(self.hundreds)} if self.hundreds else {}
        return {"role": self.roles, **hundreds}

    def jobs(self) -> list[tuple[str, ...]]:
        """The passage labels of each job the rule makes in a state of its roles."""
        if self.labels is None:
            return []
        return [tuple(h + label for label in self.labels) for h in self.hundreds or [""]]

    def runtime(self, minutes_per_passage: float) -> float:
        """Minutes of wall time a job of the bundle asks for."""
        return minutes_per_passage * (1 if self.labels is None else len(self.labels))


def bundles(n_baseline: int, n_test: int, per_job: int) -> list[Bundle]:
    """The passage stages' rules: one job per passage (``per_job`` 1), or rules for ranges of
    passage indices, so that adding a passage reruns only the last bundle of each state. A size
    that divides :data:`ALIGNED` makes every full bundle of a role with more than
    :data:`ALIGNED` passages a job of an aligned rule, the last partial bundle a rule of its own;
    other sizes, and smaller roles, a rule per range."""
    if per_job == 1:
        return [Bundle("", None, "baseline|test")]
    ranges: dict[tuple[int, int], list[str]] = {}
    full: dict[tuple[int, str], list[str]] = {}  # (offset in the hundred, role) -> hundreds
    for role, n in (("baseline", n_baseline), ("test", n_test)):
        for start in range(0, n, per_job):
            stop = min(start + per_job, n)
            if ALIGNED % per_job == 0 and stop - start == per_job and n > ALIGNED:
                full.setdefault((start % ALIGNED, role), []).append(str(start // ALIGNED))
            else:
                ranges.setdefault((start, stop), []).append(role)
    aligned: dict[tuple[int, tuple[str, ...]], list[str]] = {}
    for (offset, role), hundreds in full.items():
        aligned.setdefault((offset, tuple(hundreds)), []).append(role)
    return [
        Bundle(
            f"__each_hundred_{a:02d}_{a + per_job - 1:02d}_{'_'.join(roles)}",
            tuple(f"{i:02d}" for i in range(a, a + per_job)),
            "|".join(roles),
            hundreds,
        )
        for (a, hundreds), roles in aligned.items()
    ] + [
        Bundle(
            f"__{passage_label(a)}_{passage_label(b - 1)}",
            tuple(passage_label(i) for i in range(a, b)),
            "|".join(roles),
        )
        for (a, b), roles in ranges.items()
    ]
