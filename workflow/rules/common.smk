# Config validation, paths and input functions shared by every stage.

import os

from snakemake.utils import validate

# one BLAS thread per job unless a step declares more threads: results must not
# depend on the thread count, and two jobs share two cores
for _var in (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
):
    os.environ.setdefault(_var, "1")


validate(config, "../schemas/config.schema.yaml", set_default=True)


def _check_config():
    # cross-key checks (sensors inside the span, zones on elements, enough
    # baseline passages, ...) before any job starts; the library names the key
    from vbishm.config import check_duplicate_keys, validate as validate_study
    from vbishm.errors import ParameterError

    for path in getattr(workflow, "configfiles", []) or []:
        check_duplicate_keys(path)
    try:
        validate_study(config)
    except ParameterError as exc:
        raise ValueError(f"Invalid config: {exc}") from None


_check_config()

STUDY = config["study"]
RESULTS = f"results/{STUDY}"
HEALTHY = "healthy"
N_BASELINE = config["observations"]["baseline"]
N_TEST = config["observations"]["test"]


def fmt_severity(s):
    """Severity as it appears in paths: 0.4 -> '0.4', 0 -> '0'."""
    return f"{float(s):g}"


SEVERITIES = [fmt_severity(s) for s in config["damage"]["severities"]]
CASES = list(config["damage"]["cases"])
# (case, severity) of every tested state, the healthy test set first
STATES = [(HEALTHY, "0")] + [(c, s) for c in CASES for s in SEVERITIES]
# grid studies (issue: detectability map) fan out over cells; a plain study is one cell
from vbishm.config import apply_overrides, case_geometry, grid_cells

CELLS = grid_cells(config)
GRID = bool(config.get("grid"))


PASSAGE = f"{RESULTS}/passages/{{cell}}/{{case}}/{{severity}}/{{role}}/{{seed}}.nc"
FEATURE = f"{RESULTS}/features/{{cell}}/{{case}}/{{severity}}/{{role}}/{{seed}}.nc"
CELL_DETECTION = f"{RESULTS}/cells/{{cell}}/detection.nc"
CELL_SUMMARY = f"{RESULTS}/cells/{{cell}}/summary.csv"
DETECTION = f"{RESULTS}/detection.nc"
SUMMARY = f"{RESULTS}/summary.csv"
LOGS = f"{RESULTS}/logs"
BENCH = f"{RESULTS}/benchmarks"
NOMINAL = "nominal"


def seed_label(i):
    return f"{i:03d}"


def baseline_keys():
    return [(HEALTHY, "0", "baseline", seed_label(i)) for i in range(N_BASELINE)]


def test_keys(case, severity):
    return [(case, severity, "test", seed_label(i)) for i in range(N_TEST)]


def passage_keys():
    """(case, severity, role, seed) of every passage of a cell."""
    return baseline_keys() + [k for c, s in STATES for k in test_keys(c, s)]


def expand_keys(pattern, keys, cell):
    return [
        pattern.format(cell=cell, case=c, severity=s, role=r, seed=i)
        for c, s, r, i in keys
    ]


def all_cells(pattern):
    """``pattern`` for every passage of every cell."""
    return [f for cell in CELLS for f in expand_keys(pattern, passage_keys(), cell)]


def cell_of(wildcards):
    return getattr(wildcards, "cell", NOMINAL)


def canonical(value):
    """Dicts with sorted keys, recursively: Snakemake compares params as text, and
    reordering keys in a config file must not rerun a study."""
    if isinstance(value, dict):
        return {k: canonical(value[k]) for k in sorted(value)}
    if isinstance(value, list):
        return [canonical(v) for v in value]
    return value


def physics_params(wildcards):
    """Everything a passage depends on except its damage state and seed: the cell's config."""
    cfg = apply_overrides(config, CELLS[cell_of(wildcards)])
    return canonical(
        {k: cfg[k] for k in ("bridge", "vehicle", "roughness", "simulation", "sensors")}
    )


def damage_state(case, severity):
    """The damage state of a passage as plain data (case, severity, centres, length)."""
    if case == HEALTHY:
        if float(severity) != 0:
            raise ValueError(f"the healthy state has severity 0, not {severity}")
        return {"case": HEALTHY, "severity": 0.0, "centres": [], "length": 0.0}
    centres, length = case_geometry(config, case)
    return {
        "case": case,
        "severity": float(severity),
        "centres": centres,
        "length": length,
    }


def damage_params(wildcards):
    """Only the passage's own case, so adding a case or severity reruns nothing else."""
    return damage_state(wildcards.case, wildcards.severity)


def detect_input(wildcards):
    cell = cell_of(wildcards)
    return {
        "baseline": expand_keys(FEATURE, baseline_keys(), cell),
        "test": [
            f for c, s in STATES for f in expand_keys(FEATURE, test_keys(c, s), cell)
        ],
    }


OVERVIEW_CELL = next(iter(CELLS))
DETECTION_FIGURES = (
    ["pod", "auc_map"] if GRID else ["existence", "location", "severity"]
)
FIGURES = [
    f"{RESULTS}/figures/{name}.png"
    for name in [*DETECTION_FIGURES, "passage_overview", "order_selection"]
]
# the paper's in-sample protocol beside the held-out one (plain studies only)
IN_SAMPLE = bool(config["detection"]["also_in_sample"]) and not GRID
IN_SAMPLE_OUTPUTS = (
    [
        f"{RESULTS}/in_sample/detection.nc",
        f"{RESULTS}/in_sample/summary.csv",
        *[f"{RESULTS}/figures/in_sample/{name}.png" for name in DETECTION_FIGURES],
    ]
    if IN_SAMPLE
    else []
)


def in_sample_detection():
    """The detection section with the in-sample reference (the paper's protocol)."""
    return canonical({**config["detection"], "reference": "in_sample"})
