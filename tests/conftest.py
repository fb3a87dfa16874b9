import json
import math
import os
import shutil
import sys
from pathlib import Path

import pytest
from helpers.workflow import PER_PASSAGE, REPO, make_workdir, snakemake

# one BLAS thread per test process: results must not depend on thread count
for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")


@pytest.fixture(scope="session")
def cluster_env(tmp_path_factory) -> dict[str, str]:
    """The environment of a Snakemake run meant for a cluster: the SLURM executor plugin on
    PYTHONPATH (tests/cluster/plugin.py says why it is not in the [test] extra)."""
    sys.path.insert(0, str(Path(__file__).parent / "cluster"))
    import plugin

    try:
        return plugin.install(tmp_path_factory.getbasetemp() / "slurm-plugin")
    except RuntimeError as exc:
        pytest.fail(f"the SLURM executor plugin could not be installed for the cluster tests: {exc}")


# -- the tiny study, run once per test process, and a fresh copy of it per test -----------------
IMPORT_LOG = str(REPO / "tests/import_log")


IMPORT_LOG = str(REPO / "tests/import_log")


@pytest.fixture(scope="session")
def studies(tmp_path_factory):
    """The tiny study run twice from empty results/, with -j1 and with -j2."""
    runs = {}
    for jobs in ("1", "2"):
        wd = make_workdir(tmp_path_factory.mktemp(f"j{jobs}"), PER_PASSAGE)
        # the -j1 run's jobs say which library modules they imported (tests/import_log)
        env = {**os.environ, "VBISHM_IMPORT_LOG": str(wd / "imports.jsonl"), "PYTHONPATH": IMPORT_LOG}
        snakemake(wd, "-j", jobs, env=env if jobs == "1" else None)
        runs[jobs] = wd
    return runs


@pytest.fixture
def copy_of(studies, tmp_path):
    def copy():
        wd = tmp_path / "study"
        shutil.copytree(studies["2"], wd, symlinks=True)
        return wd

    return copy


@pytest.fixture(scope="session")
def modal_site(tmp_path_factory) -> Path:
    """The example plug-in package (examples/vbishm-modal) installed with pip as a user installs
    one, into a folder of its own for PYTHONPATH, so that the test environment stays as it was."""
    import subprocess

    target = tmp_path_factory.mktemp("site")
    pip = [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(target)]
    subprocess.run(
        [*pip, str(REPO / "examples" / "vbishm-modal")], check=True, timeout=600, capture_output=True
    )
    assert (target / "vbishm_modal" / "family.py").is_file()
    return target


# -- the order test files are handed to the workers in ------------------------------------------
# pytest-xdist gives each worker whole files (`--dist loadfile`) in the collection's order
# (`--no-loadscope-reorder`): the longest first, so that no long file starts last and keeps one
# worker busy while the other idles. Each file's seconds are those of a measured run
# (`pytest --store-durations` rewrites those of the files it ran); a file not measured yet goes first.
DURATIONS = Path(__file__).with_name("durations.json")


def stored_durations() -> dict[str, float]:
    """Seconds per test file, as DURATIONS holds them ({} where it does not exist)."""
    return json.loads(DURATIONS.read_text()) if DURATIONS.exists() else {}


def pytest_addoption(parser):
    parser.addoption(
        "--store-durations",
        action="store_true",
        help=f"write each test file's summed time (setup, call, teardown) to {DURATIONS.name}",
    )


def pytest_collection_modifyitems(config, items):
    seconds = stored_durations()
    first_seen = {name: i for i, name in enumerate(dict.fromkeys(item.path.name for item in items))}
    items.sort(key=lambda item: (-seconds.get(item.path.name, math.inf), first_seen[item.path.name]))


_measured: dict[str, float] = {}


def pytest_runtest_logreport(report):
    name = Path(report.nodeid.split("::")[0]).name
    _measured[name] = _measured.get(name, 0.0) + report.duration


def pytest_sessionfinish(session):
    # the controller, which sees every worker's reports; not a worker, which sees its own
    if session.config.getoption("--store-durations") and not hasattr(session.config, "workerinput"):
        # the files that ran replace their entries; the others keep theirs
        seconds = stored_durations()
        seconds.update({name: round(s, 1) for name, s in _measured.items()})
        longest_first = dict(sorted(seconds.items(), key=lambda kv: -kv[1]))
        DURATIONS.write_text(json.dumps(longest_first, indent=1) + "\n")
