"""A study's plan: its cells, states, passages, job bundles, paths and each job's parameters.

Built once from a validated config (:meth:`Plan.from_config`), it is what the
Snakefile asks of a study, and it can be asked the same without Snakemake (its
:meth:`Plan.jobs` is the job list a dry run prints from empty results). Paths
carry (cell, case, severity label, role, passage label); a severity is a float
everywhere else, turned into its label by :func:`~vbishm.states.severity_label`
and back into its :class:`~vbishm.states.State` by :meth:`Plan.state_at`, each
in one place.
"""

from __future__ import annotations

import os
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

from vbishm.features.families import ARIMA, FeatureFamily, enabled
from vbishm.simulation.from_config import environment as physics_environment
from vbishm.simulation.from_config import states as physics_states
from vbishm.states import HEALTHY, HEALTHY_STATE, State, severity_label
from vbishm.study.grid import cell_physics, grid_cells
from vbishm.study.job_inputs import PlanInputs
from vbishm.study.layout import (
    NOMINAL,
    Bundle,
    Key,
    bundles,
    passage_label,
    per_passage,
)
from vbishm.study.targets import PlanOutputs

SCHEMA = Path(__file__).resolve().parents[2] / "schemas" / "config.schema.yaml"
"""The config's JSON schema (its defaults and simple ranges)."""
MEASURED_PHYSICS = ("bridge", "vehicle", "sensors")


def canonical(value: Any) -> Any:
    """Dicts with sorted keys, recursively: Snakemake compares params as text, and reordering
    keys in a config file must not rerun a study."""
    if isinstance(value, Mapping):
        return {k: canonical(value[k]) for k in sorted(value)}
    if isinstance(value, list | tuple):
        return [canonical(v) for v in value]
    return value


@dataclass(frozen=True, eq=False)
class Plan(PlanOutputs, PlanInputs):
    """What a study runs, from its validated config (``config``, the schema's defaults filled)."""

    config: Mapping[str, Any]
    states: tuple[State, ...]
    """Every tested state, the healthy one first."""
    cells: Mapping[str, Mapping[str, Any]]
    """Cell label -> the grid's overrides (one cell, ``nominal``, without a grid)."""
    records: Any = None
    """A measured study's manifest plan (:class:`vbishm.measured.manifest.RecordPlan`), else None."""

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> Plan:
        from vbishm.measured import manifest
        from vbishm.measured import study as measured_study

        if measured_study.is_measured(cfg):
            records = measured_study.plan(cfg)
            states = manifest.states(records, measured_study.state_of(cfg))
            return cls(cfg, tuple(states), grid_cells(cfg), records)
        return cls(cfg, tuple(physics_states(cfg)), grid_cells(cfg))

    @classmethod
    def from_file(cls, path: str | os.PathLike) -> Plan:
        """The plan of a config file as ``snakemake --configfile <path>`` makes it: checked by
        the schema (its defaults filled in) and by :func:`vbishm.study.checks.cross_keys.validate`."""
        import yaml

        from vbishm.study.checks.config_file import check_config_file, check_schema, prepare_config
        from vbishm.study.checks.cross_keys import validate

        check_config_file(str(path))
        cfg = yaml.safe_load(Path(path).read_text())
        prepare_config(cfg)
        check_schema(cfg, str(SCHEMA))
        validate(cfg)
        return cls.from_config(cfg)

    # -- the study ---------------------------------------------------------------------------

    @property
    def study(self) -> str:
        return self.config["study"]

    @property
    def results(self) -> str:
        return f"results/{self.study}"

    def path(self, relative: str) -> str:
        """A file of the study: ``relative`` under ``results/<study>``."""
        return f"{self.results}/{relative}"

    @property
    def measured(self) -> bool:
        return self.records is not None

    @property
    def grid(self) -> bool:
        return bool(self.config.get("grid"))

    @cached_property
    def families(self) -> tuple[FeatureFamily, ...]:
        """The feature families the study computes (:data:`vbishm.features.families.FAMILIES`)."""
        return enabled(self.config)

    @property
    def plugin_families(self) -> tuple[FeatureFamily, ...]:
        """The study's plug-in families, each detected by a job of its own."""
        return tuple(f for f in self.families if f.plugin)

    def computes(self, family: str) -> bool:
        """Whether the study computes the family of this name."""
        return any(f.name == family for f in self.families)

    @property
    def damaged(self) -> bool:
        """Whether any state is damaged (a measured study may have only healthy records)."""
        return any(not st.is_healthy for st in self.states)

    @property
    def overview_cell(self) -> str:
        return next(iter(self.cells))

    @cached_property
    def _states_by_label(self) -> dict[tuple[str, str], State]:
        found = {(st.case, severity_label(st.severity)): st for st in self.states}
        if self.measured:
            # a measured record's own state: also the monitoring records' (case unknown)
            from vbishm.measured.study import state_of

            make = state_of(self.config)
            for r in self.records.records:
                found.setdefault(Key(*r.key)[:2], make(r.case, r.severity))
        return found

    def state_at(self, case: str, severity: str) -> State:
        """The state whose paths carry ``case`` and the severity label ``severity``."""
        return self._states_by_label[(case, severity)]

    # -- passages ------------------------------------------------------------------------------

    @cached_property
    def per_job(self) -> int:
        """Passages per job of the passage stages: ``passages_per_job``, or sized from the study
        (:func:`vbishm.study.size.passages_per_job`); a measured study's records one by one."""
        from vbishm.simulation.from_config import passage_setup
        from vbishm.study.size import passage_cpu_s, passage_stages, passages_per_job

        if self.measured:
            return 1
        obs, value = self.config["observations"], self.config["passages_per_job"]
        stages = passage_stages(self.families)
        passage_s = passage_cpu_s(passage_setup(self.config), self.families)
        return passages_per_job(value, passage_s, stages, max(obs["baseline"], obs["test"]))

    def bundles(self) -> list[Bundle]:
        obs = self.config["observations"]
        return bundles(obs["baseline"], obs["test"], self.per_job)

    def baseline_keys(self) -> list[Key]:
        if self.measured:
            return [Key(*r.key) for r in self.records.of(HEALTHY, "0", "baseline")]
        n = self.config["observations"]["baseline"]
        return [Key(HEALTHY, "0", "baseline", passage_label(i)) for i in range(n)]

    def test_keys(self, state: State) -> list[Key]:
        label = severity_label(state.severity)
        if self.measured:
            return [Key(*r.key) for r in self.records.of(state.case, label, "test")]
        n = self.config["observations"]["test"]
        return [Key(state.case, label, "test", passage_label(i)) for i in range(n)]

    def unknown_keys(self) -> list[Key]:
        """A measured study's monitoring records, in order (none in a simulated study)."""
        return [Key(*r.key) for r in self.records.unknown] if self.measured else []

    def monitored_keys(self) -> list[Key]:
        """The records a control chart follows, in order: a measured study's unknown ones, or a
        simulated timeline's test passages, the healthy state's before ``monitoring.onset.day``
        and the onset state's from it (see :meth:`onset`)."""
        onset = self.onset()
        if not onset:
            return self.unknown_keys()
        case, severity = onset["state"].split("/")
        first = onset["record"]
        healthy, damaged = self.test_keys(HEALTHY_STATE), self.test_keys(self.state_at(case, severity))
        return healthy[:first] + damaged[first:]

    def monitored_records(self) -> list[dict[str, Any]]:
        """The monitored records as the monitoring file lists them: a measured study's manifest
        rows, or a simulated timeline's passage index and feature file."""
        if self.measured:
            return [r.as_dict() for r in self.records.unknown]
        keys = self.monitored_keys()
        files = self.files(per_passage(ARIMA.folder), keys, NOMINAL)
        return [{"order": int(k.seed), "path": f} for k, f in zip(keys, files, strict=True)]

    def onset(self) -> dict[str, Any]:
        """A simulated timeline's damage onset, or {}: ``monitoring.onset`` and ``record``, the
        first monitored test passage that carries the damage (a measured study has none)."""
        return self._onset

    @cached_property
    def _onset(self) -> dict[str, Any]:
        onset = self.config.get("monitoring", {}).get("onset")
        if not onset or self.measured:
            return {}
        return {**onset, "record": physics_environment(self.config).campaign.test_index_from(onset["day"])}

    def passage_keys(self) -> list[Key]:
        """Every passage of a cell: the baseline, each state's test passages, the unknown."""
        tests = [k for st in self.states for k in self.test_keys(st)]
        return self.baseline_keys() + tests + self.unknown_keys()

    def files(self, pattern: str, keys: Sequence[Key], cell: str) -> list[str]:
        """The study's files of ``keys`` in ``cell``, ``pattern`` relative to its results."""
        return [self.path(k.path(pattern, cell)) for k in keys]

    def test_files(self, pattern: str, cell: str) -> list[str]:
        return [f for st in self.states for f in self.files(pattern, self.test_keys(st), cell)]

    def all_cells(self, pattern: str) -> list[str]:
        """``pattern`` for every passage of every cell."""
        keys = self.passage_keys()
        return [f for cell in self.cells for f in self.files(pattern, keys, cell)]

    @cached_property
    def _records_by_key(self) -> dict[Key, Any]:
        return {Key(*r.key): r for r in self.records.records}

    def record(self, key: Key):
        """A measured record's manifest row, by the key of the path it is written to."""
        return self._records_by_key[key]

    def record_counts(self) -> dict[str, int]:
        """A measured study's records by role: healthy baseline, test (every state), unknown."""
        unknown, baseline = len(self.records.unknown), len(self.baseline_keys())
        return {
            "baseline": baseline,
            "test": len(self.records.records) - baseline - unknown,
            "unknown": unknown,
        }

    @staticmethod
    def key(wildcards: Any) -> Key:
        """The passage a job's wildcards name."""
        return Key(wildcards.case, wildcards.severity, wildcards.role, wildcards.seed)

    def store_groups(self) -> list[tuple[str, str, str]]:
        """(case, severity label, role) of every state's store: the healthy baseline's, then
        each state's test passages'."""
        tests = [(st.case, severity_label(st.severity), "test") for st in self.states]
        return [(HEALTHY, "0", "baseline"), *tests]

    def _group_keys(self, case: str, severity: str, role: str) -> list[Key]:
        if role == "baseline":
            return self.baseline_keys()
        return self.test_keys(self.state_at(case, severity))

    def store(self, pattern: str, cell: str, group: tuple[str, str, str]) -> str:
        """The store of ``group`` (case, severity label, role) in ``cell``, by its ``pattern``."""
        case, severity, role = group
        return self.path(pattern.format(cell=cell, case=case, severity=severity, role=role))

    def store_inputs(
        self, cell: str, case: str, severity: str, role: str, plugin: str = ""
    ) -> dict[str, list[str]]:
        """The per-passage files a state's stores gather, by family folder: the built-in
        families' (one job), or the plug-in's of folder ``plugin`` (a job of its own)."""
        keys = self._group_keys(case, severity, role)
        chosen = [f for f in self.families if (f.folder == plugin if plugin else not f.plugin)]
        return {f.folder: self.files(per_passage(f.folder), keys, cell) for f in chosen}

    def stores(self, pattern: str) -> list[str]:
        """``pattern``'s store of every state of every cell."""
        return [self.store(pattern, cell, g) for cell in self.cells for g in self.store_groups()]

    # -- parameters ------------------------------------------------------------------------------

    # params are asked for once per job: each is built once per cell or state, not 20,000 times
    def physics(self, cell: str) -> dict[str, Any]:
        """Everything a passage depends on except its damage state and index: the cell's config."""
        return self._physics[cell]

    @cached_property
    def _physics(self) -> dict[str, dict[str, Any]]:
        return {cell: canonical(cell_physics(self.config, o)) for cell, o in self.cells.items()}

    def damage(self, case: str, severity: str) -> dict[str, Any]:
        """Only the passage's own state, so adding a case or severity reruns nothing else."""
        return self._damage[(case, severity)]

    @cached_property
    def _damage(self) -> dict[tuple[str, str], dict[str, Any]]:
        return {label: canonical(st.as_dict()) for label, st in self._states_by_label.items()}

    def upstream(self, cell: str) -> dict[str, Any]:
        """The settings upstream of a cell's detection, stored in its attributes."""
        return self._upstream[cell]

    @cached_property
    def _upstream(self) -> dict[str, dict[str, Any]]:
        cfg = self.config
        if not self.measured:
            shared = {"features": cfg["features"], "observations": cfg["observations"]}
            return {cell: canonical({"physics": self._physics[cell], **shared}) for cell in self.cells}
        counts = self.record_counts()
        # a measured study's records are counted in its manifest, and the unknown records left
        # out: adding one must not rerun the detection
        observations = {"seed": cfg["observations"]["seed"], **{r: counts[r] for r in ("baseline", "test")}}
        upstream = {
            "physics": self.measured_physics(),
            "features": cfg["features"],
            "observations": observations,
        }
        return {
            cell: canonical({**upstream, "source": "measured", "measured": cfg["measured"]})
            for cell in self.cells
        }

    def measured_physics(self) -> dict[str, Any]:
        """What describes a measured bridge and its sensors (its roughness and simulation keys do not)."""
        return canonical({k: self.config[k] for k in MEASURED_PHYSICS})

    def ingest_settings(self) -> dict[str, Any]:
        """The ``measured`` section as a record's ingest uses it: not the manifest's path, nor the
        select rules (a record's row says all that applies to it)."""
        section = self.config["measured"]
        return canonical({k: v for k, v in section.items() if k not in ("manifest", "select")})

    @property
    def min_samples(self) -> int:
        """The shortest record the ARIMA order can be fitted to."""
        from vbishm.features.arima import minimum_samples

        return minimum_samples(tuple(self.config["features"]["arima"]["order"]))

    def measured_description(self) -> dict[str, Any]:
        """A measured study's records by role, its exclusions and its manifest (the report's
        description says what was measured); empty for a simulated study."""
        if not self.measured:
            return {}
        return {
            **self.record_counts(),
            "excluded": len(self.records.excluded),
            "manifest": self.records.manifest,
        }

    def jobs(self) -> Counter[str]:
        """Rule -> jobs of a run from empty results: what ``snakemake -n`` prints
        (:func:`vbishm.study.job_count.jobs`)."""
        from vbishm.study.job_count import jobs

        return jobs(self)
