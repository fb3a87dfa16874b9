"""vbishm benchmark suite: medians of repeated runs, comparisons side by side in one run.

    python benchmarks/run.py                  # everything (about 15 minutes on 2 cores)
    python benchmarks/run.py --only passage arima jobs
    python benchmarks/run.py --quick          # fewer repeats, no end-to-end study

Prints a table and writes benchmarks/results/latest.json. Sections:

1. passage   simulation of one passage, warm and in a fresh process (default, 10 modes, 200 elements,
             three- and five-axle trucks beside the half car)
2. arima     ARIMA(3,0,2) fits of the same 1000-sample records, default engine vs statsmodels
3. jobs      per-job fixed cost of each rule: job wall time minus its compute, on a tiny study
4. study     the default study end to end with -j2, both engines
5. scaling   dry runs of 1k/5k/20k default and 10k tiny passages; detection over 10,000 feature files
6. location  the deflection family's location at the default study's settings (benchmarks/location.py)
7. zones     several zones over 10 study seeds: number, places, false zones, coverage, the bound, the near-
             support states again with twice the passages, and with sensors 2.5 m from the supports
             (benchmarks/zones.py)
8. bundling  the default study -j2, per passage and bundled, and 10,000 tiny passages, beside their compute
9. cluster   tiny and default study on a single-node SLURM vs locally; 20,000-passage dry run
10. measured ingest per record; ingest vs simulate job fixed cost; planning per job (benchmarks/measured.py)
11. startup  a no-op dry run with and without the SLURM plugin installed (benchmarks/startup.py)
12. seasons  config/seasons.yaml end to end: a monitored year, and its alarm against the damage's day
13. traffic  config/traffic.yaml end to end, conditioned and not: the deflection family under a fleet
14. false_alarms  the ARIMA family's false-alarm rate on healthy passages against its stated level,
             by random splits of 1,500 simulated passages (benchmarks/false_alarms.py)
15. coverage the zones' 95 % intervals end to end over simulated studies with drawn centres,
             severities, speeds and roads (benchmarks/coverage.py)
16. digest   the value digest's cost: a passage file written and read, and the default study's scrub,
             beside the digest of before (benchmarks/digest.py)
17. plugins  a plug-in family's cost per passage beside a built-in family's, and the contract's
             own checks (benchmarks/plugins.py)
18. continuous the deflection family on two continuous 25 m spans over 10 study seeds: one zone at
             interior positions of either span, located within 1.5 m (benchmarks/continuous.py)
19. driveby  the bridge's first frequency from the crossing truck over speeds and road classes
             (benchmarks/driveby.py)
20. events   crossings found in a day's continuous record, 24 h at 100 Hz on 9 gauges, and each
             one's speed and axles (benchmarks/events.py)

Timings are medians; the machine is shared, so read ratios measured in the same run.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "benchmarks" / "results"
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from timing import benchmark_tables, fresh_process, judged, median_time  # noqa: E402


def bench_passage(repeat: int) -> list[dict]:
    from vbishm.simulation.bridge.girder import Bridge
    from vbishm.simulation.passage import PassageSetup, simulate
    from vbishm.simulation.trucks import ArticulatedTruck, RigidTruck

    cases = {
        "default (half car, 50 el., 2 modes)": PassageSetup(),
        "10 modes": PassageSetup(bridge=Bridge(n_modes=10)),
        "200 elements": PassageSetup(bridge=Bridge(n_elements=200)),
    }
    rows = []
    for name, setup in cases.items():
        simulate(setup)
        warm = median_time(lambda s=setup: simulate(s), repeat)
        row = {"section": "passage", "case": name, "warm_s": warm}
        rows.append(judged(row, "< 0.1 s", warm < 0.1) if name.startswith("default") else row)
    # issue 21: trucks against the half car, timed in turns so that the machine's drift hits both
    half = PassageSetup()
    for name, truck in (
        ("three-axle rigid truck", RigidTruck()),
        ("five-axle articulated truck", ArticulatedTruck()),
    ):
        setup = PassageSetup(vehicle=truck)
        simulate(setup)
        pairs = [
            (median_time(lambda: simulate(half), 1), median_time(lambda s=setup: simulate(s), 1))
            for _ in range(repeat)
        ]
        ratio = statistics.median(t / h for h, t in pairs)
        row = {
            "section": "passage",
            "case": f"{name}, default bridge, against the half car in turns",
            "warm_s": statistics.median(t for _, t in pairs),
            "vs_half_car": ratio,
        }
        rows.append(judged(row, "<= 2x the half car", ratio <= 2.0) if "five" in name else row)
    # issue 47: two continuous 25 m spans against the single 50 m span, same elements and modes
    two = PassageSetup(bridge=Bridge(spans=(25.0, 25.0)), sensors=(12.5, 20.0, 37.5))
    one = PassageSetup(sensors=(12.5, 20.0, 37.5))
    simulate(two)
    ratio, warm = in_turns(lambda: simulate(one), lambda: simulate(two), repeat)
    row = {
        "section": "passage",
        "case": "two 25 m spans, continuous, against one 50 m span in turns",
        "warm_s": warm,
        "vs_single_span": ratio,
    }
    rows.append(judged(row, "<= 1.3x one span of the same length", ratio <= 1.3))
    rows.extend(_vehicle_records_cost(repeat))
    code = "from vbishm.simulation.passage import PassageSetup, simulate; simulate(PassageSetup())"
    empty = fresh_process("pass", max(3, repeat // 2))
    fresh = fresh_process(code, max(3, repeat // 2))
    rows.append(
        {
            "section": "passage",
            "case": "default, fresh process (imports included, interpreter start excluded)",
            "fresh_s": fresh - empty,
        }
    )
    return rows


def in_turns(reference, measured, repeat: int) -> tuple[float, float]:
    """``measured`` timed against ``reference`` in turns, ``repeat`` pairs, so that the machine's
    drift hits both: (median of the ratios, median of ``measured``'s times, s)."""
    pairs = [(median_time(reference, 1), median_time(measured, 1)) for _ in range(repeat)]
    return statistics.median(t / r for r, t in pairs), statistics.median(t for _, t in pairs)


def _vehicle_records_cost(repeat: int) -> list[dict]:
    """Issue 48: a passage keeping the vehicle's own records (every DOF of the half car
    instrumented: filtered, decimated and noised as the bridge's), and one with its front
    wheel's deflectometer too, each against one without, in turns. Warm: the FE flexibility the
    deflectometer reads is computed once per bridge state in a process, as a job's passages of
    one state share it (``state_flexibility``)."""
    from vbishm.simulation.passage import PassageSetup, Simulation, simulate

    plain = PassageSetup()
    channels = ("body_bounce", "body_pitch", "front_axle", "rear_axle")
    rows = []
    for what, sim in (
        ("the vehicle's own records kept", Simulation(vehicle_channels=channels)),
        ("those and its wheel's deflectometer", Simulation(vehicle_channels=channels, wheel_deflection=True)),
    ):
        kept = PassageSetup(simulation=sim)
        simulate(plain), simulate(kept)
        ratio, warm = in_turns(lambda: simulate(plain), lambda kept=kept: simulate(kept), repeat)
        row = {
            "section": "passage",
            "case": f"default, {what}, against none, in turns",
            "warm_s": warm,
            "vs_without": ratio,
        }
        rows.append(judged(row, "<= 1.2x a passage without them", ratio <= 1.2))
    return rows


def arima_records() -> list:
    """1000-sample records: noisy passage records (fixed road) and synthetic ARMA(3,2)."""
    import numpy as np
    from statsmodels.tsa.arima_process import arma_generate_sample

    from vbishm.simulation.passage import Operation, PassageSetup, Simulation, simulate
    from vbishm.simulation.roughness import Roughness

    setup = PassageSetup(
        roughness=Roughness(per_passage=False),
        operation=Operation(speed=10.0, speed_variation=0.05),
        simulation=Simulation(noise_ratio=0.05, free_vibration=4.6),
        sensors=(12.5, 25.0, 37.5),
    )
    records = []
    for i in range(4):
        p = simulate(setup, index=i)
        records += [("passage", a[:1000]) for a in p.acceleration]
    rng = np.random.default_rng(0)
    for _ in range(4):
        y = arma_generate_sample([1, -0.5, 0.3, -0.2], [1, 0.4, 0.25], 1000, distrvs=rng.standard_normal)
        records.append(("synthetic", 0.01 * y))
    return records


def bench_arima(repeat: int) -> list[dict]:
    """The default engine against statsmodels' own ARIMA(y, (3,0,2), trend='c').fit() on the
    record as it is (the reference of the target), and against the library's statsmodels
    engine, which fits the standardised record (so statsmodels' optimiser is better
    conditioned and reaches better optima: its loglik gap to the default engine closes)."""
    import numpy as np
    from statsmodels.tsa.arima.model import ARIMA

    from vbishm.features.arima import ArimaSpec, fit

    records = arima_records()
    fast, ref = ArimaSpec(), ArimaSpec(engine="statsmodels")

    def direct(y):
        return ARIMA(y, order=(3, 0, 2), trend="c").fit()

    fit(records[0][1], fast)  # load the kernel
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        direct(records[0][1])
        t_fast = [median_time(lambda y=y: fit(y, fast), repeat) for _, y in records]
        for name, call, loglik in (
            ("statsmodels ARIMA(y).fit() on the record", direct, lambda r: float(r.llf)),
            ("engine: statsmodels (standardised record)", lambda y: fit(y, ref), lambda r: r.loglik),
        ):
            t_ref, dll = [], []
            for _, y in records:
                t_ref.append(median_time(lambda y=y, call=call: call(y), max(1, repeat // 3)))
                dll.append(fit(y, fast).loglik - loglik(call(y)))
            ratio = [r / f for r, f in zip(t_ref, t_fast, strict=True)]
            rows.append(
                {
                    "section": "arima",
                    "case": f"{len(records)} records x 1000 samples vs {name}",
                    "kalman_ms": 1e3 * statistics.median(t_fast),
                    "reference_ms": 1e3 * statistics.median(t_ref),
                    "ratio_median": statistics.median(ratio),
                    "ratio_min": min(ratio),
                    "loglik_diff_min": float(np.min(dll)),
                    "loglik_diff_median": float(np.median(dll)),
                    "records_worse_by_0.01": int(np.sum(np.array(dll) < -0.01)),
                }
            )
            if "on the record" in name:  # the target's reference: statsmodels' own fit
                ok = statistics.median(ratio) >= 50 and not np.any(np.array(dll) < -0.01)
                rows[-1] = judged(rows[-1], ">= 50x median, never worse by 0.01", ok)
    return rows


def snakemake(workdir: Path, *args: str) -> float:
    cmd = [
        sys.executable,
        "-m",
        "snakemake",
        "--snakefile",
        str(REPO / "Snakefile"),
        "--directory",
        str(workdir),
    ]
    t = time.perf_counter()
    subprocess.run(cmd + list(args), check=True, capture_output=True)
    return time.perf_counter() - t


def study_dir(tmp: Path, cfg: dict) -> Path:
    import yaml

    (tmp / "config").mkdir(parents=True, exist_ok=True)
    (tmp / "config" / "config.yaml").write_text(yaml.safe_dump(cfg))
    return tmp


def bench_scrub(results: Path, repeat: int = 3) -> dict:
    """The scrub of a whole study (python -m vbishm.verify): every file, every variable."""
    from vbishm.pipeline import scrub

    files = sum(1 for _ in scrub.study_files(results))
    bad = scrub.scrub(results)
    t = median_time(lambda: scrub.scrub(results), repeat)
    row = {"section": "study", "case": f"scrub of the default study ({files} files, {len(bad)} bad)", "s": t}
    return judged(row, "< 10 s", t < 10 and not bad)


def bench_jobs(repeat: int) -> list[dict]:
    """Job wall time (Snakemake benchmark) minus warm in-process compute of the same work."""
    import numpy as np
    import yaml

    from vbishm.features import arima, stationarity
    from vbishm.files import io
    from vbishm.simulation.passage import simulate
    from vbishm.study.checks import cross_keys

    tiny = yaml.safe_load((REPO / "tests/data/tiny.yaml").read_text())
    tiny["observations"]["baseline"] = 8
    with tempfile.TemporaryDirectory() as tmp:
        wd = study_dir(Path(tmp), tiny)
        snakemake(wd, "-j", "1")
        walls = benchmark_tables(wd / "results")
        passage_file = next((wd / "results").rglob("passages/**/baseline/000.nc"))
        setup = cross_keys.passage_setup(tiny)
        simulate(setup)
        t_sim = median_time(lambda: simulate(setup, study_seed=tiny["observations"]["seed"]), repeat)
        sx, acc, _ = io.read_acceleration(passage_file)
        spec = arima.ArimaSpec(order=tuple(tiny["features"]["arima"]["order"]))
        arima.fit(acc[0], spec)
        t_fit = median_time(lambda: [(arima.fit(a, spec), stationarity.adf_pvalue(a)) for a in acc], repeat)
    rows = []
    for rule, compute in (("simulate", t_sim), ("features", t_fit)):
        wall = float(np.median(walls[rule]))
        row = {
            "section": "jobs",
            "case": f"{rule} job (tiny input)",
            "job_wall_s": wall,
            "compute_s": compute,
            "fixed_cost_s": wall - compute,
        }
        rows.append(judged(row, "fixed cost <= 0.5 s", wall - compute <= 0.5))
    for rule in ("detect", "plots", "order_selection"):
        if rule in walls:
            rows.append(
                {"section": "jobs", "case": f"{rule} job", "job_wall_s": float(np.median(walls[rule]))}
            )
    return rows


def bench_study() -> list[dict]:
    import yaml

    cfg = yaml.safe_load((REPO / "config/config.yaml").read_text())
    rows = []
    times = {}
    for engine in ("kalman", "statsmodels"):
        cfg["features"]["arima"]["engine"] = engine
        with tempfile.TemporaryDirectory() as tmp:
            wd = study_dir(Path(tmp), cfg)
            wall = snakemake(wd, "-j", "2")
            walls = benchmark_tables(wd / "results")
            jobs_wall = sum(sum(v) for v in walls.values())
            noop = snakemake(wd, "-j", "2")
            if engine == "kalman":
                rows.append(bench_scrub(wd / "results" / cfg["study"]))
        times[engine] = wall
        rows.append(
            {
                "section": "study",
                "case": f"default study, -j2, engine {engine}",
                "wall_s": wall,
                "sum_job_wall_s": jobs_wall,
                "noop_rerun_s": noop,
            }
        )
    rows.append(
        {
            "section": "study",
            "case": "statsmodels / kalman wall",
            "ratio": times["statsmodels"] / times["kalman"],
        }
    )
    return rows


SEASONS_TARGET_S = 900.0
"""issue 20: a year of two passages a day runs on this 2-core machine in under 15 minutes."""
ALARM_DELAY_TARGET = 10
"""issue 20: the monitoring alarm within 10 passages of the damage's day, none before it."""


def bench_seasons() -> list[dict]:
    """config/seasons.yaml end to end with -j2 (its monitored year, and each state's twins),
    and its control chart's alarm against the damage's day."""
    import csv

    import yaml

    cfg = yaml.safe_load((REPO / "config/seasons.yaml").read_text())
    with tempfile.TemporaryDirectory() as tmp:
        wd = study_dir(Path(tmp), cfg)
        wall = snakemake(wd, "-j", "2")
        text = (wd / "results" / cfg["study"] / "monitoring.csv").read_text().splitlines()
    chart = list(csv.DictReader(line for line in text if not line.startswith("#")))
    obs = cfg["observations"]
    passages = obs["baseline"] + obs["test"] * (
        1 + len(cfg["damage"]["cases"]) * len(cfg["damage"]["severities"])
    )
    rows = [
        judged(
            {
                "section": "seasons",
                "case": f"config/seasons.yaml, -j2 ({passages} passages simulated)",
                "wall_s": wall,
            },
            f"< {SEASONS_TARGET_S:g} s",
            wall < SEASONS_TARGET_S,
        )
    ]
    return rows + alarm_rows(chart)


def alarm_rows(chart: list[dict]) -> list[dict]:
    """Per family, the chart's first alarm after the damage's day (over its sensors) and the
    alarm records before it (false alarms), each beside the target."""
    rows = []
    for family in dict.fromkeys(r["family"] for r in chart):
        mine = [r for r in chart if r["family"] == family]
        delays = [int(r["alarm_delay"]) for r in mine if int(r["alarm_delay"]) >= 0]
        before = sum(int(r["alarms_before_onset"]) for r in mine)
        early = [f"{float(r['sensor_x']):g}" for r in mine if int(r["alarms_before_onset"])]
        name = "deflection family" if family == "deflection" else f"ARIMA chart ({len(mine)} sensors)"
        row = {
            "section": "seasons",
            "case": f"{name}: first alarm after the damage's day, alarm records before it",
            "delay": min(delays) if delays else -1,
            "alarms_before": before,
            **({"early_at_m": " ".join(early)} if early else {}),
        }
        ok = before == 0 and 0 <= row["delay"] <= ALARM_DELAY_TARGET
        rows.append(judged(row, f"0 before, delay <= {ALARM_DELAY_TARGET}", ok))
    return rows


def bench_scaling() -> list[dict]:
    """Dry runs (the DAG Snakemake plans) as a study grows, each study in its default layout (a
    state's passages a job: ``passages_per_job: auto``); detection over 10,000 feature files."""
    import cluster
    import measured
    import yaml

    rows = []
    default = yaml.safe_load((REPO / "config/config.yaml").read_text())
    tiny = yaml.safe_load((REPO / "tests/data/tiny.yaml").read_text())
    # (config, name, baseline, test passages per state, passages_per_job, target s): 1k, 5k and
    # 20k default passages (10 states), and the tiny physics (2 states) at 10,000: the issue's
    # "under 30 s", in the default layout (bundles of 50, aligned to the hundreds: vbishm.study.layout)
    # and beside it in bundles of 51, a size that names every passage file in a rule of its own
    sizes = [(default, "default", 20, test, "auto", 60 if test > 1000 else None) for test in (100, 500, 2000)]
    sizes += [(tiny, "tiny", 1000, 4500, "auto", 30), (tiny, "tiny", 1000, 4500, 51, None)]
    for base, name, baseline, test, per_job, limit in sizes:
        c = yaml.safe_load(yaml.safe_dump(base))
        c["observations"].update(baseline=baseline, test=test)
        c["passages_per_job"] = per_job
        states = 1 + len(c["damage"]["cases"]) * len(c["damage"]["severities"])
        with tempfile.TemporaryDirectory() as tmp:
            t, jobs = measured.dry_run(cluster.workdir(Path(tmp), c), repeat=1)
        layout = "default layout" if per_job == "auto" else f"passages_per_job {per_job}"
        case = f"dry run, {name} physics, {baseline + states * test} passages, {layout}, {jobs} jobs"
        row = {"section": "scaling", "case": case, "wall_s": t}
        rows.append(judged(row, f"< {limit} s", t < limit) if limit else row)
    rows.extend(bench_detection_at_scale(10_000))
    return rows


def bench_detection_at_scale(n: int) -> list[dict]:
    """Detection over ``n`` synthetic feature files: read one by one (as before the states'
    stores), and from the stores the fit stage's gather jobs write, side by side in one run."""
    script = str(REPO / "benchmarks" / "synthetic_features.py")

    def timed(mode: str, folder: str) -> tuple[float, float]:
        out = subprocess.run(
            [sys.executable, script, mode, folder, str(n)], check=True, capture_output=True, text=True
        )
        return tuple(float(v) for v in out.stdout.split()[-2:])

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        timed("write", tmp)
        cases = (
            ("detect", f"detection over {n:,} feature files, one by one (before the stores)"),
            ("gather", f"gathering {n:,} feature files into 10 + 1 states' stores (the fit stage)"),
            ("detect-stores", f"detection over {n:,} passages from the states' stores"),
        )
        for mode, case in cases:
            elapsed, peak_mb = timed(mode, tmp)
            row = {"section": "scaling", "case": case, "wall_s": elapsed, "peak_rss_mb": peak_mb}
            if mode == "gather":
                row["ms_per_file"] = 1e3 * elapsed / n
            rows.append(
                judged(row, "< 10 s, < 1 GB", elapsed < 10 and peak_mb < 1000)
                if mode == "detect-stores"
                else row
            )
    return rows


def bench_location() -> list[dict]:
    sys.path.insert(0, str(REPO / "benchmarks"))
    import location

    return location.run()


def bench_driveby() -> list[dict]:
    sys.path.insert(0, str(REPO / "benchmarks"))
    import driveby

    return driveby.run()


def bench_events() -> list[dict]:
    sys.path.insert(0, str(REPO / "benchmarks"))
    import events

    return events.run()


def bench_continuous() -> list[dict]:
    sys.path.insert(0, str(REPO / "benchmarks"))
    import continuous

    return continuous.run()


def bench_zones() -> list[dict]:
    sys.path.insert(0, str(REPO / "benchmarks"))
    import zones

    return zones.run() + zones.more_passages() + zones.more_sensors() + zones.noise_free_rows()


def bench_false_alarms() -> list[dict]:
    sys.path.insert(0, str(REPO / "benchmarks"))
    import false_alarms

    return false_alarms.run()


def bench_digest() -> list[dict]:
    sys.path.insert(0, str(REPO / "benchmarks"))
    import digest

    return digest.run()


def bench_coverage() -> list[dict]:
    sys.path.insert(0, str(REPO / "benchmarks"))
    import coverage

    return coverage.run()


def bench_traffic() -> list[dict]:
    sys.path.insert(0, str(REPO / "benchmarks"))
    import traffic

    return traffic.run(REPO, snakemake, study_dir, judged)


def bench_bundling() -> list[dict]:
    sys.path.insert(0, str(REPO / "benchmarks"))
    import cluster

    return cluster.bench_bundling()


def bench_cluster() -> list[dict]:
    sys.path.insert(0, str(REPO / "benchmarks"))
    import cluster

    return cluster.bench_cluster()


def bench_measured() -> list[dict]:
    sys.path.insert(0, str(REPO / "benchmarks"))
    import measured

    return measured.run_all()


def bench_startup() -> list[dict]:
    sys.path.insert(0, str(REPO / "benchmarks"))
    import startup

    return startup.run()


def bench_plugins() -> list[dict]:
    sys.path.insert(0, str(REPO / "benchmarks"))
    import plugins

    return plugins.run()


def print_table(rows: list[dict]) -> None:
    for row in rows:
        items = [
            f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
            for k, v in row.items()
            if k not in ("section", "case")
        ]
        print(f"[{row['section']:>8}] {row['case']:<62} " + "  ".join(items))


SECTIONS = [
    "passage", "arima", "jobs", "study", "scaling", "location", "zones", "bundling", "cluster", "measured",
    "startup", "seasons", "traffic", "false_alarms", "coverage", "digest", "plugins", "continuous", "driveby",
    "events",
]  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--only",
        nargs="*",
        choices=SECTIONS,
    )
    parser.add_argument("--quick", action="store_true", help="fewer repeats, skip the end-to-end study")
    args = parser.parse_args()
    repeat = 3 if args.quick else 9
    chosen = args.only or (["passage", "arima", "jobs", "scaling"] if args.quick else SECTIONS)
    rows: list[dict] = []
    for name in chosen:
        t = time.perf_counter()
        section = {
            "passage": lambda: bench_passage(repeat),
            "arima": lambda: bench_arima(repeat),
            "jobs": lambda: bench_jobs(repeat),
            "study": bench_study,
            "scaling": bench_scaling,
            "location": bench_location,
            "zones": bench_zones,
            "bundling": bench_bundling,
            "cluster": bench_cluster,
            "measured": bench_measured,
            "startup": bench_startup,
            "seasons": bench_seasons,
            "traffic": bench_traffic,
            "false_alarms": bench_false_alarms,
            "coverage": bench_coverage,
            "digest": bench_digest,
            "plugins": bench_plugins,
            "continuous": bench_continuous,
            "driveby": bench_driveby,
            "events": bench_events,
        }[name]()
        print_table(section)
        print(f"           ({name}: {time.perf_counter() - t:.0f} s)", flush=True)
        rows += section
    OUT.mkdir(parents=True, exist_ok=True)
    meta = {
        "python": platform.python_version(),
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
        "date": time.strftime("%Y-%m-%d %H:%M"),
    }
    (OUT / "latest.json").write_text(json.dumps({"meta": meta, "rows": rows}, indent=1))
    print(f"written {OUT / 'latest.json'}")


if __name__ == "__main__":
    main()
