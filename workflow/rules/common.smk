# Config validation, paths and input functions shared by every stage.

import os

from snakemake.utils import validate

# one BLAS/numba thread per job unless a rule asks for more: results must not
# depend on the thread count, and two jobs share two cores
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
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


wildcard_constraints:
    case=r"[A-Za-z][A-Za-z0-9_-]*",
    severity=r"[0-9.]+",
    role="baseline|test",
    seed=r"[0-9]+",


PASSAGE = RESULTS + "/passages/{case}/{severity}/{role}/{seed}.nc"
FEATURE = RESULTS + "/features/{case}/{severity}/{role}/{seed}.nc"
DETECTION = RESULTS + "/detection.nc"
SUMMARY = RESULTS + "/summary.csv"
LOGS = RESULTS + "/logs"
BENCH = RESULTS + "/benchmarks"


def seed_label(i):
    return f"{i:03d}"


def passage_keys():
    """(case, severity, role, seed) of every passage of the study."""
    keys = [(HEALTHY, "0", "baseline", seed_label(i)) for i in range(N_BASELINE)]
    keys += [(c, s, "test", seed_label(i)) for c, s in STATES for i in range(N_TEST)]
    return keys


def expand_keys(pattern, keys):
    return [pattern.format(case=c, severity=s, role=r, seed=i) for c, s, r, i in keys]


def baseline_keys():
    return [k for k in passage_keys() if k[2] == "baseline"]


def test_keys(case, severity):
    return [(case, severity, "test", seed_label(i)) for i in range(N_TEST)]


def physics_params():
    """Everything a passage depends on except its damage state and seed."""
    return {k: config[k] for k in ("bridge", "vehicle", "roughness", "simulation", "sensors")}


def damage_state(case, severity):
    """The damage state of a passage as plain data (case, severity, centres, length)."""
    if case == HEALTHY:
        if float(severity) != 0:
            raise ValueError(f"the healthy state has severity 0, not {severity}")
        return {"case": HEALTHY, "severity": 0.0, "centres": [], "length": config["damage"]["length"]}
    centres = config["damage"]["cases"][case]
    return {
        "case": case,
        "severity": float(severity),
        "centres": centres if isinstance(centres, list) else [centres],
        "length": config["damage"]["length"],
    }


def damage_params(wildcards):
    """Only the passage's own case, so adding a case or severity reruns nothing else."""
    return damage_state(wildcards.case, wildcards.severity)
