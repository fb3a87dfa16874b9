"""What verifying every stored number costs: the value digest on writing a file and in the scrub.

Side by side in one process: a default passage file written (and its digest read back) with the
content digest over every variable's decoded values, and with the digest of before (attributes,
dimensions and strings only, the values left to Fletcher-32); and the scrub of the default
study (``results/default``, when it is there) both ways.
"""

from __future__ import annotations

import statistics
import tempfile
import time
import timeit
from contextlib import contextmanager
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


@contextmanager
def _without_values():
    """As before the values digest: none written, none checked (for the comparison only)."""
    from vbishm.files import store

    stamp, read = store._stamp, store.CheckedVariable._read

    def plain(self):
        if self._values is None:
            self._values = self._var[...]
        return self._values

    store._stamp = lambda var, data=None: None
    store.CheckedVariable._read = plain
    try:
        yield
    finally:
        store._stamp, store.CheckedVariable._read = stamp, read


def _passage():
    from vbishm.simulation import from_config
    from vbishm.simulation.passage import simulate
    from vbishm.states import HEALTHY_STATE
    from vbishm.study.plan import Plan

    cfg = Plan.from_file(REPO / "config/config.yaml").config
    setup = from_config.passage_setup(cfg)
    return simulate(setup, from_config.zones(HEALTHY_STATE), study_seed=1, role="baseline", index=0), cfg


def _median(fn, repeat: int) -> float:
    return statistics.median(timeit.repeat(fn, number=1, repeat=repeat))


def run(repeat: int = 15) -> list[dict]:
    from vbishm.files.passage_file import read_passage, write_passage
    from vbishm.pipeline.scrub import scrub

    passage, cfg = _passage()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "000.nc"
        attrs = {"case": "healthy", "severity": 0.0, "role": "baseline", "seed": 0}

        def write():
            write_passage(path, passage, attrs)

        def read():
            read_passage(path, ("acceleration", "displacement"))

        timing = {}
        for label in ("values", "before"):
            for _ in range(2):  # alternate, so that the machine's drift falls on both alike
                if label == "before":
                    with _without_values():
                        timing.setdefault(label, []).append((_median(write, repeat), _median(read, repeat)))
                else:
                    timing.setdefault(label, []).append((_median(write, repeat), _median(read, repeat)))
        w_new = min(t[0] for t in timing["values"])
        w_old = min(t[0] for t in timing["before"])
        r_new = min(t[1] for t in timing["values"])
        r_old = min(t[1] for t in timing["before"])
    rows.append(
        {
            "section": "digest",
            "case": "a default passage file written with its value digest, against the digest of before",
            "ms": 1e3 * w_new,
            "before_ms": 1e3 * w_old,
            "ratio": w_new / w_old,
            "target": "<= 1.10x",
            "status": "met" if w_new <= 1.10 * w_old else "missed",
        }
    )
    rows.append(
        {
            "section": "digest",
            "case": "the same file read and checked, against the digest of before",
            "ms": 1e3 * r_new,
            "before_ms": 1e3 * r_old,
            "ratio": r_new / r_old,
        }
    )
    results = REPO / "results" / "default"
    if results.is_dir():
        t = time.perf_counter()
        bad = scrub(results)
        s_new = time.perf_counter() - t
        with _without_values():
            t = time.perf_counter()
            scrub(results)
            s_old = time.perf_counter() - t
        rows.append(
            {
                "section": "digest",
                "case": "the scrub of the default study (python -m vbishm.verify results/default), "
                "its values checked or not",
                "s": s_new,
                "unchecked_s": s_old,
                "bad": len(bad),
                "target": "< 10 s",
                "status": "met" if s_new < 10 else "missed",
            }
        )
    return rows


if __name__ == "__main__":
    import sys

    sys.path.insert(0, str(REPO / "workflow"))
    for row in run():
        print(row)
