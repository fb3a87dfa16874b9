"""Bundling and cluster targets (issue 10), side by side in one run, each beside its target.

    python benchmarks/run.py --only bundling cluster

bundling  the default study with `snakemake -j2`, one job per passage (passages_per_job 1)
          and bundled (auto, the default), beside its compute floor measured in one process;
          10,000 passages of the tiny physics in the default layout beside theirs
cluster   on the single-node SLURM of tests/cluster/slurm.sh: the tiny and the default study
          through `--profile profiles/slurm` against the same study run locally
          (`-j2`), the scheduler and plugin cost per passage, and a dry run of a
          20,000-passage study with the profile
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
SLURM = REPO / "tests/cluster/slurm.sh"
PROFILE = ("--profile", "profiles/slurm")
PASSAGE_STAGES = ("simulate", "features", "deflection")
PASSAGE_RULES = ("simulate_passage", "fit_features", "deflection_features")


def workdir(tmp: Path, cfg: dict) -> Path:
    """A copy of the checkout with ``cfg`` as its config, run as a user runs it."""
    shutil.copy2(REPO / "Snakefile", tmp / "Snakefile")
    ignore = shutil.ignore_patterns("__pycache__")
    for folder in ("profiles", "workflow"):
        shutil.copytree(REPO / folder, tmp / folder, ignore=ignore)
    (tmp / "config").mkdir()
    (tmp / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return tmp


def _cluster_env() -> dict[str, str]:
    """The SLURM plugin beside the environment (tests/cluster/plugin.py: not in the test extra)."""
    sys.path.insert(0, str(REPO / "tests" / "cluster"))
    import plugin

    return plugin.install(REPO / "benchmarks" / "results" / "slurm-plugin")


def run(wd: Path, *args: str) -> tuple[float, str]:
    exe = str(Path(sys.executable).with_name("snakemake"))
    env = _cluster_env() if "--profile" in args else None
    t = time.perf_counter()
    out = subprocess.run([exe, *args], cwd=wd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t
    if out.returncode:
        raise RuntimeError(f"snakemake {' '.join(args)} failed:\n{out.stderr[-3000:]}")
    return wall, out.stdout + out.stderr


def in_job_seconds(results: Path, stages=None) -> float:
    """Summed wall time of the jobs' own work (Snakemake's benchmark files), s."""
    total = 0.0
    for f in results.rglob("benchmarks/**/*.tsv"):
        stage = f.relative_to(next(results.glob("*/benchmarks"))).parts[0].split(".")[0]
        if stages is None or stage in stages:
            total += float(f.read_text().splitlines()[1].split("\t")[0])
    return total


def status(ok: bool) -> str:
    return "met" if ok else "missed"


def study(name: str, **changes) -> dict:
    cfg = yaml.safe_load((REPO / name).read_text())
    cfg.update(changes)
    return cfg


def compute_floor_s(cfg: dict, sample: int = 6) -> float:
    """CPU time of one passage's work in one warm process, median over ``sample`` passages:
    the simulation, every sensor's ARIMA fit and ADF test, and the deflection feature (what
    the passage stages' jobs compute, without their start-up)."""
    import numpy as np

    from vbishm.features import arima, stationarity
    from vbishm.features.deflection import DeflectionSpec, position_grid, quasi_static
    from vbishm.simulation.from_config import passage_setup
    from vbishm.simulation.passage import simulate

    setup = passage_setup(cfg)
    spec = arima.ArimaSpec.from_config(cfg["features"]["arima"])
    dspec = DeflectionSpec.from_config(cfg["features"]["deflection"])
    positions = position_grid(setup.bridge.span, setup.vehicle_lengths[1], dspec.position_step)
    seed = cfg["observations"]["seed"]
    simulate(setup, study_seed=seed, index=0)  # warm: imports and caches outside the timing
    times = []
    for index in range(sample):
        t = time.process_time()
        passage = simulate(setup, study_seed=seed, role="baseline", index=index)
        for record in passage.acceleration:
            arima.fit(record, spec)
            stationarity.adf_pvalue(record)
        quasi_static(getattr(passage, dspec.source), passage.time, setup.operation.speed, positions, dspec)
        times.append(time.process_time() - t)
    return float(np.median(times))


def bench_bundling() -> list[dict]:
    """The default study from empty, -j2: one job a passage and ``passages_per_job: auto`` (the
    default), each against its compute floor (passages x a passage's in-process CPU time / 2
    cores), side by side in one run."""
    cfg = study("config/config.yaml")
    obs = cfg["observations"]
    states = 1 + len(cfg["damage"]["cases"]) * len(cfg["damage"]["severities"])
    passages = obs["baseline"] + states * obs["test"]
    per_passage_s = compute_floor_s(cfg)
    floor = passages * per_passage_s / 2
    rows = [
        {
            "section": "bundling",
            "case": f"default study compute floor: {passages} passages x {per_passage_s:.3f} CPU-s / 2",
            "floor_s": floor,
        }
    ]
    for per_job in (1, "auto"):
        with tempfile.TemporaryDirectory() as tmp:
            wd = workdir(Path(tmp), study("config/config.yaml", passages_per_job=per_job))
            wall, _ = run(wd, "-j2")
            compute = in_job_seconds(wd / "results") / 2
        row = {
            "section": "bundling",
            "case": f"default study -j2 from empty, passages_per_job {per_job}",
            "wall_s": wall,
            "job_wall_per_core_s": compute,
            "ratio_to_floor": wall / floor,
        }
        if per_job == "auto":
            row.update(target="<= 2x the compute floor", status=status(wall <= 2 * floor))
        rows.append(row)
    return rows + tiny_at_scale()


def tiny_at_scale(baseline: int = 1000, test: int = 4500) -> list[dict]:
    """10,000 passages of the tiny physics (2 states) from empty, -j2, in the default layout,
    against their compute floor measured the same way as the default study's."""
    from vbishm.study.plan import Plan

    cfg = study("tests/data/tiny.yaml")
    cfg["observations"] = {**cfg["observations"], "baseline": baseline, "test": test}
    with tempfile.TemporaryDirectory() as tmp:
        wd = workdir(Path(tmp), cfg)
        plan = Plan.from_file(wd / "config" / "config.yaml")  # the schema's defaults filled in
        passages = len(plan.passage_keys())
        per_passage_s = compute_floor_s(plan.config)
        floor = passages * per_passage_s / 2
        wall, _ = run(wd, "-j2")
        compute = in_job_seconds(wd / "results") / 2
    return [
        {
            "section": "bundling",
            "case": f"tiny physics, {passages} passages, -j2 from empty (bundles of {plan.per_job}), "
            f"floor {passages} x {per_passage_s:.4f} CPU-s / 2",
            "floor_s": floor,
            "wall_s": wall,
            "job_wall_per_core_s": compute,
            "ratio_to_floor": wall / floor,
            "target": "<= 1.5x the compute floor",
            "status": status(wall <= 1.5 * floor),
        }
    ]


def slurm_up() -> str:
    up = subprocess.run(["bash", str(SLURM), "up"], capture_output=True, text=True)
    if up.returncode:
        raise RuntimeError(f"no SLURM: {up.stderr.strip()}")
    return up.stdout.strip()


def job_overhead(text: str, results: Path, passages: int) -> float:
    """Core-seconds per passage that the passage stages' cluster jobs spent outside their
    scripts: each job's run time (scontrol, which keeps a job MinJobAge s) times its cores,
    minus its jobs' work. A bundle's stages are one cluster job (group "passages"), whose
    comment names them all."""
    ids = re.findall(r"submitted with SLURM jobid (\d+)", text)
    run_time = 0.0
    for job in ids:
        info = subprocess.run(["scontrol", "show", "job", job], capture_output=True, text=True).stdout
        comment = re.search(r"Comment=(\S+)", info)
        if comment is None or not any(s in comment.group(1) for s in PASSAGE_RULES):
            continue
        cores = int(re.search(r"NumCPUs=(\d+)", info).group(1))
        h, m, s = (int(v) for v in re.search(r"RunTime=(\d+):(\d+):(\d+)", info).groups())
        run_time += (3600 * h + 60 * m + s) * cores
    return (run_time - in_job_seconds(results, PASSAGE_STAGES)) / passages


def bench_cluster() -> list[dict]:
    """The cluster section (see the module's docstring); starts SLURM if it does not answer."""
    started = slurm_up()
    rows = []
    try:
        full = {**study("tests/data/tiny.yaml"), "observations": {"baseline": 50, "test": 50, "seed": 7}}
        for name, cfg, target in (
            ("tiny", study("tests/data/tiny.yaml"), 3),
            ("default", study("config/config.yaml"), 2),
            # bundles of 25 filled (50 passages per state and role): the regime of big studies
            ("tiny physics, 50 passages per state", full, None),
        ):
            passages = cfg["observations"]["baseline"] + cfg["observations"]["test"] * (
                1 + len(cfg["damage"]["cases"]) * len(cfg["damage"]["severities"])
            )
            with tempfile.TemporaryDirectory() as a, tempfile.TemporaryDirectory() as b:
                local, _ = run(workdir(Path(a), cfg), "-j2")
                wd = workdir(Path(b), cfg)
                cluster, text = run(wd, *PROFILE)
                overhead = job_overhead(text, wd / "results", passages)
            rows.append(
                {
                    "section": "cluster",
                    "case": f"{name} study: SLURM profile vs local -j2",
                    "local_s": local,
                    "slurm_s": cluster,
                    "ratio": cluster / local,
                    **(
                        {"target": f"<= {target}x", "status": status(cluster <= target * local)}
                        if target
                        else {}
                    ),
                }
            )
            rows.append(
                {
                    "section": "cluster",
                    "case": f"{name} study: scheduler + plugin core-s per passage",
                    "core_s": overhead,
                    "target": "<= 0.5 core-s",
                    "status": status(overhead <= 0.5),
                }
            )
        big = study("config/config.yaml")
        big["observations"] = {**big["observations"], "baseline": 100, "test": 1990}  # 20,000 passages
        with tempfile.TemporaryDirectory() as tmp:
            dry, _ = run(workdir(Path(tmp), big), *PROFILE, "-n")
        rows.append(
            {
                "section": "cluster",
                "case": "dry run, 20,000 passages, SLURM profile",
                "wall_s": dry,
                "target": "< 60 s",
                "status": status(dry < 60),
            }
        )
    finally:
        if started == "started":
            subprocess.run(["bash", str(SLURM), "down"], check=False)
    return rows
