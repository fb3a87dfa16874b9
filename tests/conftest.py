import os
import sys
from pathlib import Path

import pytest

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
