"""What a study will cost, predicted from its config before any job runs: jobs, memory, disk, time."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from vbishm.features.families import FeatureFamily
from vbishm.simulation.passage import PassageSetup
from vbishm.simulation.sampling import filter_half_length
from vbishm.study.layout import ALIGNED

MAX_JOBS = 200_000
"""Jobs a study may plan: Snakemake's DAG of 20,000 jobs takes about 30 s to build."""
MAX_PASSAGES = 200_000
"""Passages a study may plan, however they are bundled into jobs: Snakemake plans every file
(three a passage): a 20,000-passage study in bundles took 1-1.5 min to plan (docs/speed.md)."""
MAX_JOB_MEMORY_MB = 16_000
"""Predicted peak memory of one simulation job."""


@dataclass(frozen=True)
class StudySize:
    """What a study will cost, predicted from its config before any job runs."""

    cells: int
    states: int
    passages: int
    jobs: int
    samples: int
    """Samples of the shortest record (the fastest passage)."""
    job_memory_mb: float
    """Peak memory of the largest simulation job."""
    disk_mb: float
    """The study's passage and feature files when it is complete (without the passage files
    with ``keep_records: false``); figures, logs and the report add a few MB."""
    cpu_s: float = 0.0
    """CPU time of all its jobs on this project's reference machine (0: not predicted)."""
    keeps_records: bool = True

    def describe(self, name: str, cores: int | None = None) -> str:
        """The study-size line printed before any job; with ``cores``, the wall time at -j cores."""
        records = "" if self.keeps_records else " (records dropped once fitted)"
        text = (
            f"study {name}: {self.cells} cell(s) x {self.states} states, {self.passages} passages, "
            f"{self.jobs} jobs; records of >= {self.samples} samples; "
            f"passage jobs need <= {self.job_memory_mb:.0f} MB; about {self.disk_mb:.0f} MB on disk"
            f"{records}"
        )
        if self.cpu_s > 0:
            text += f"; about {_duration(self.cpu_s)} of CPU"
            if cores:
                text += f", {_duration(self.cpu_s / cores)} at -j{cores}"
        return text


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.0f} min" if seconds < 5400 else f"{seconds / 3600:.1f} h"


def simulation_memory_mb(setup: PassageSetup) -> float:
    """Predicted peak memory of one simulation job, MB.

    Calibrated on this project's simulator (measured peak RSS, 4-10 modes, 100-800
    elements, 1-10 m/s): the batched step operators cost about 20 (3n)^2/9
    doubles per step for n coupled DOFs, the dense eigen-solution about 3.5
    (2N + 2)^2 doubles, on top of 60 MB of interpreter and libraries; 25 % margin.
    """
    n = setup.bridge.n_modes + setup.vehicle_dofs * (1 + setup.lanes_with_flow)
    steps = _record_seconds(setup, slowest=True) / setup.simulation.time_step
    dofs = 2 * setup.bridge.n_elements + 2
    return 1.25 * (60.0 + 8e-6 * (20 * n * n * steps + 3.5 * dofs * dofs)) + road_memory_mb(setup, steps)


def road_memory_mb(setup: PassageSetup, steps: float) -> float:
    """The road profile's share of a simulation job's memory, MB: one component per 1 / length
    cycles/m of the band, summed at every step by a chirp transform of the next power of two
    above components + steps, complex, for each wheel's elevation and slope, with its
    temporaries (about four arrays): what grows with ``roughness.spatial_frequency``."""
    low, high = setup.roughness.spatial_frequency
    components = (high - low) * setup.road_length()
    rows = 2 * max(len(setup.vehicle.system().offsets), 1)
    size = 2.0 ** math.ceil(math.log2(components + steps + 1))
    return 4 * 16 * rows * size / 1e6


def _record_seconds(setup: PassageSetup, slowest: bool) -> float:
    op = setup.operation
    v = op.min_speed if slowest else op.max_speed
    wheelbase = setup.vehicle_lengths[1 if slowest else 0]
    pad = (filter_half_length(setup.simulation.decimation) + 2) * setup.simulation.time_step
    approach = setup.roughness.approach_length / v if slowest else 0.0
    # with traffic.flow a slow companion may keep the record going (only the longest counts)
    company = setup.companion_seconds() if slowest else 0.0
    return approach + (setup.bridge.span + wheelbase) / v + setup.simulation.free_vibration + pad + company


def record_samples(setup: PassageSetup) -> int:
    """Samples of the shortest record of a study (its fastest passage)."""
    op, sim = setup.operation, setup.simulation
    seconds = (setup.bridge.span + setup.vehicle_lengths[0]) / op.max_speed + sim.free_vibration
    return int(seconds * sim.sampling_rate) + 1


PASSAGE_FILE_OVERHEAD_BYTES = 31_000
"""A passage file's fixed size (metadata, coordinates, modes)."""
RECORD_BYTES_PER_SAMPLE = 7.0
"""Stored bytes per float64 sample of a noisy record: zlib with shuffle keeps about 87 %."""
ROAD_BYTES_PER_M = 800.0
"""The stored road profile: a random float64 elevation every ``passage.ROAD_GRID`` (0.01 m),
which zlib cannot shrink. These three fit the passage files of six shipped studies (3-9
sensors, 219-561 samples, 64-96 m of road) within 1.5 %."""
AGGREGATE_JOBS = 5
"""Jobs beyond the passage stages and a cell's two: order selection and its figure, the
passage overview, the detection figures (one job), the report's front page."""
STORE_FILE_BYTES = 21_000
STORE_BYTES_PER_PASSAGE = 2_200
"""A state's store of one family: its fixed part, and each passage's share (the tiny study's
stores: 21-22 kB fixed, 2.2 kB a passage of ARIMA features, 4.2 kB of deflection; counted
once per family, the deflection's a little low)."""


def store_jobs(cells: int, states: int) -> int:
    """The gather jobs of a study: one per cell, state and role (the healthy baseline, each
    state's test passages), each writing a store per family."""
    return cells * (1 + states)


def passage_stages(families: Sequence[FeatureFamily]) -> int:
    """Per-passage stages: simulate (or ingest), and one per feature family."""
    return 1 + len(families)


def records_mb(samples: int, n_sensor: int) -> float:
    """Stored size of one passage's records, MB: acceleration and displacement, float64, compressed."""
    return RECORD_BYTES_PER_SAMPLE * 2 * n_sensor * samples / 1e6


def passage_file_mb(samples: int, n_sensor: int, road_m: float = 0.0) -> float:
    """Stored size of one passage file, MB: its records, its road profile (``road_m`` long, m)
    and its fixed part."""
    return records_mb(samples, n_sensor) + (ROAD_BYTES_PER_M * road_m + PASSAGE_FILE_OVERHEAD_BYTES) / 1e6


def study_disk_mb(
    passages: int,
    records_total_mb: float,
    keep_records: bool,
    groups: int = 0,
    families: Sequence[FeatureFamily] = (),
) -> float:
    """A complete study's stored files, MB: every passage's feature files (one per family),
    the passage files (``records_total_mb`` in all) if kept, and the stores of ``groups``
    (cell, state, role), one per family."""
    n = len(families)
    per_passage = sum(f.file_bytes for f in families) + (n * STORE_BYTES_PER_PASSAGE if groups else 0)
    stored = passages * per_passage + groups * n * STORE_FILE_BYTES
    return (records_total_mb if keep_records else 0.0) + stored / 1e6


JOB_START_S = 0.25
"""CPU time of one job before and after its work: a fresh Python with numpy, netCDF4 and the
script's preamble (``benchmarks/run.py --only jobs``: 0.23-0.24 s a job on the reference
machine, the 2-core one these numbers were measured on)."""
SIMULATION_S_PER_DOF_STEP = 1.3e-6
"""The integrator's CPU time per time step and coupled DOF (the default passage: 0.078 s for
7,400 steps of 8 DOFs; the five-axle truck's 12 DOFs take 1.65x, this model says 1.5x)."""
SIMULATION_PASSAGE_S = 0.12
"""A simulation's work besides the integrator: the modes, the road, the file written."""
GATHER_S_PER_FILE = 0.006
"""A feature file read and checked into its state's store (``benchmarks/run.py --only
scaling``: 12.9 ms a file on a day the reference machine ran pure Python 3x slower than usual,
so about 5 ms on its usual days)."""
AGGREGATE_S = 30.0
"""Order selection, detection, figures and the report of a one-cell study.

The per-passage numbers are the jobs' own wall times (``results/<study>/benchmarks/``) of
the default, seasons, traffic and detectability studies, less :data:`JOB_START_S` a job."""


def passage_cpu_s(setup: PassageSetup, families: Sequence[FeatureFamily]) -> float:
    """CPU time of one passage's work at the study's nominal speed, job start-ups left out."""
    # the integrator runs over the approach too
    seconds = _nominal_seconds(setup) + setup.roughness.approach_length / setup.operation.speed
    dofs = setup.bridge.n_modes + setup.vehicle_dofs * (1 + setup.lanes_with_flow)
    simulate = SIMULATION_PASSAGE_S + SIMULATION_S_PER_DOF_STEP * dofs * seconds / setup.simulation.time_step
    features = sum(f.cpu_s(len(setup.sensors)) + GATHER_S_PER_FILE for f in families)
    return simulate + features


JOB_TARGET_S = 5.0
"""The compute a job of a passage stage aims at under ``passages_per_job: auto``: its start-up
(:data:`JOB_START_S`) is then about 5 % of it, where one passage a job spends more time
starting than computing (the default study's stages compute 0.06-0.2 s a passage)."""


def passages_per_job(value: int | str, passage_s: float, stages: int, most: int) -> int:
    """The passages of a passage stage's job: ``value`` (the ``passages_per_job`` key), or for
    ``auto`` enough that the job computes about :data:`JOB_TARGET_S` (``passage_s``: one
    passage's work over its ``stages``), rounded down to a divisor of
    :data:`~vbishm.study.layout.ALIGNED` (so that big states plan fast), at most ``most`` (a state's
    passages), at least one."""
    if value != "auto":
        return int(value)
    wanted = -(-JOB_TARGET_S * stages // passage_s)
    aligned = max(d for d in range(1, ALIGNED + 1) if ALIGNED % d == 0 and d <= max(1, wanted))
    return int(min(most, aligned))


def study_cpu_s(passages: int, jobs: int, cells: int, passage_s: float) -> float:
    """CPU time of a whole study: every passage's work, every job's start-up, the aggregates."""
    return passages * passage_s + jobs * JOB_START_S + cells * AGGREGATE_S


def _nominal_seconds(setup: PassageSetup) -> float:
    """A record's length at the study's nominal speed and mean wheelbase, s (the typical
    passage, where :func:`_record_seconds` gives the extremes)."""
    wheelbase = sum(setup.vehicle_lengths) / 2
    return (setup.bridge.span + wheelbase) / setup.operation.speed + setup.simulation.free_vibration


def typical_samples(setup: PassageSetup) -> int:
    """Samples of a record at the study's nominal speed and mean wheelbase (for disk)."""
    return int(_nominal_seconds(setup) * setup.simulation.sampling_rate) + 1
