"""What every benchmark section shares: medians of repeated calls, a row judged against its
target, and Snakemake's per-job wall times."""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from pathlib import Path


def judged(row: dict, target: str, ok: bool) -> dict:
    """``row`` with its target beside it and whether this run met it."""
    return {**row, "target": target, "status": "met" if ok else "missed"}


def median_time(fn, repeat: int) -> float:
    """The median wall time (s) of ``repeat`` calls of ``fn``."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def fresh_process(code: str, repeat: int) -> float:
    """The median wall time (s) of ``code`` run in a fresh Python process."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def benchmark_tables(results: Path) -> dict[str, list[float]]:
    """Rule -> job wall times (s) from Snakemake's benchmark files."""
    out: dict[str, list[float]] = {}
    for f in results.rglob("benchmarks/**/*.tsv"):
        rel = f.relative_to(next(results.glob("*/benchmarks")))
        rule = rel.parts[0].split(".")[0]
        wall = float(f.read_text().splitlines()[1].split("\t")[0])
        out.setdefault(rule, []).append(wall)
    return out
