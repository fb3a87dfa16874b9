"""What a study will cost, predicted from its config before any job runs: jobs, memory, disk."""

from __future__ import annotations

from dataclasses import dataclass

from .passage import PassageSetup
from .sampling import filter_half_length

MAX_JOBS = 200_000
"""Jobs a study may plan: Snakemake's DAG of 20,000 jobs takes about 30 s to build."""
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

    def describe(self, name: str) -> str:
        return (
            f"study {name}: {self.cells} cell(s) x {self.states} states, {self.passages} passages, "
            f"{self.jobs} jobs; records of >= {self.samples} samples; "
            f"passage jobs need <= {self.job_memory_mb:.0f} MB; about {self.disk_mb:.0f} MB on disk"
        )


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
    return 1.25 * (60.0 + 8e-6 * (20 * n * n * steps + 3.5 * dofs * dofs))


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


PASSAGE_FILE_OVERHEAD_BYTES = 40_000
"""A passage file's fixed size (metadata, coordinates, road profile), measured on the default study."""
COMPRESSION_RATIO = 2.0
"""zlib level 4 with shuffle on the records: about 2x."""
AGGREGATE_JOBS = 10
"""Jobs beyond the passage stages: order selection, detection, figures, the report."""


def passage_stages(deflection: bool) -> int:
    """Per-passage stages: simulate (or ingest) and fit, and the deflection feature when enabled."""
    return 3 if deflection else 2


def records_mb(samples: int, n_sensor: int) -> float:
    """Stored size of one passage's records, MB: acceleration and displacement, float64, compressed."""
    return 8 * 2 * n_sensor * samples / COMPRESSION_RATIO / 1e6


def passage_file_mb(samples: int, n_sensor: int) -> float:
    """Stored size of one passage file, MB."""
    return records_mb(samples, n_sensor) + PASSAGE_FILE_OVERHEAD_BYTES / 1e6
