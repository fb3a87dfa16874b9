"""The workflow's guards before any job: a bad config, a study that would overwrite another, stale locks.

Called from ``workflow/rules/common.smk`` while Snakemake parses the workflow;
each failure raises :class:`StudyError` with a message that names the key or
the file, so nothing has run when the user reads it.
"""

from __future__ import annotations

import json
import os
import socket
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from vbishm.errors import ParameterError, StudyError

RECORD = "study.yaml"
"""``results/<study>/study.yaml``: the config files and config that made the folder."""
LOCKS = Path(".snakemake") / "locks"
"""Snakemake's own lock files: each run writes ``<n>.input.lock`` and ``<n>.output.lock``, and
removes the whole folder when it ends (its file backend), other runs' files with it."""
RUNS = Path(".snakemake") / "vbishm-runs"
"""One file per study, ``<study>.lock``, that a run holds locked (``flock``) while it lives: the
kernel releases it when the process ends, however it ends, so a held lock is a live run."""
_HELD: dict[str, int] = {}


def use_library(path: str) -> None:
    """Make every job run like the others, with the library at ``path`` (this checkout's).

    - ``PYTHONPATH`` starts with ``path``: a job imports this checkout's library ahead of any
      installed one, so two checkouts never run each other's code;
    - one BLAS thread per job unless a step declares more threads: results must not depend on
      the thread count, and two jobs share two cores;
    - HDF5's file locks off: they fail on many network filesystems (NFS, Lustre: "unable to
      lock file"), and no file here is read while written (each is written under a temporary
      name, then renamed);
    - the code's identity (version, git commit, path) asked of git once per run, not per job.
    """
    from vbishm.provenance import ENV, code_identity

    inherited = os.environ.get("PYTHONPATH", "")
    if path not in inherited.split(os.pathsep):
        os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [path, inherited]))
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")
    os.environ[ENV] = json.dumps(code_identity())


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def check_study(cfg: Mapping[str, Any], results: str, workflow) -> Any:
    """Validate a schema-checked config and guard its results folder.

    Returns the study's predicted :class:`~vbishm.study.size.StudySize`, which is
    printed in the main Snakemake process, with the config's warnings.
    """
    from vbishm.study.checks.cross_keys import validate

    try:
        size, warnings = validate(cfg)
    except ParameterError as exc:
        raise StudyError(f"Invalid config: {exc}") from None
    main = getattr(workflow, "is_main_process", True)
    if main:
        check_report_target(cfg, sys.argv[1:])
        if runs_jobs(sys.argv[1:]):
            # a dry run (or a lint, a report) takes no lock: it holds nothing and removes nothing
            hold_study(cfg["study"])
            remove_stale_locks()
        check_results_owner(cfg, Path(results), _config_files(workflow))
        if runs_jobs(sys.argv[1:]) and not _record_reads(Path(results) / RECORD):
            # a damaged run record is written again now, not at onstart: a run with nothing
            # else to do never starts (and the scrub's identity checks read it)
            record_run(cfg, results, workflow)
        _say(size.describe(cfg["study"], _cores(workflow)))
        for text in warnings:
            _say(f"Warning: {text}")
    return size


def _cores(workflow) -> int | None:
    """How many jobs the run may run at once, as Snakemake knows it when it parses the
    workflow (Snakemake 9 holds ``-j N`` as ``_nodes``, ``--cores N`` as ``_cores``)."""
    counts = []
    for name in ("_cores", "_nodes"):
        try:
            value = workflow.global_resources[name]
        except (AttributeError, KeyError, TypeError):
            continue
        value = getattr(value, "value", value)
        if isinstance(value, int) and value > 0:
            counts.append(value)
    return max(counts) if counts else None


def _config_files(workflow) -> list[str]:
    """The config files as given, relative to the working directory where they lie inside it."""
    out = []
    for path in getattr(workflow, "configfiles", []) or []:
        p = Path(path).resolve()
        try:
            out.append(p.relative_to(Path.cwd().resolve()).as_posix())
        except ValueError:
            out.append(str(p))
    return out


def _flat(tree: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(tree, Mapping):
        out: dict[str, Any] = {}
        for k, v in tree.items():
            out.update(_flat(v, f"{prefix}{k}."))
        return out
    return {prefix[:-1]: tree}


def differing_keys(old: Mapping[str, Any], new: Mapping[str, Any]) -> list[str]:
    """Dotted keys whose values differ between two configs, as ``key: old -> new``."""
    a, b = _flat(old), _flat(new)
    return [
        f"{k}: {a.get(k, '(unset)')!r} -> {b.get(k, '(unset)')!r}"
        for k in sorted(a.keys() | b.keys())
        if a.get(k) != b.get(k)
    ]


def check_results_owner(cfg: Mapping[str, Any], results: Path, config_files: list[str]) -> None:
    """Refuse a study whose results folder was made from another config file.

    The same file edited (more seeds, another order) is the incremental rerun
    users rely on; its changed keys are listed. A *different* file with the same
    ``study:`` name, typically a copied config, would silently rewrite the other
    study's results, so it is refused.
    """
    import yaml

    record = results / RECORD
    if not record.exists() or not _record_reads(record):
        return  # a damaged record says nothing of the folder's owner: the run writes it again
    old = yaml.safe_load(record.read_text())
    changed = differing_keys(old.get("config", {}), dict(cfg))
    if old.get("config_files") != config_files:
        raise StudyError(
            f"results/{cfg['study']}/ was made by config {old.get('config_files')} and this run's config is "
            f"{config_files}: they would share and overwrite one results folder. Give this study its own "
            f"name (study: ...), or delete {record} to let this config take the folder over."
            + (f" Keys that differ: {'; '.join(changed[:12])}" if changed else "")
        )
    if changed:
        _say(
            f"Note: results/{cfg['study']}/ was made with a config that differs in: "
            + "; ".join(changed[:20])
        )


def _record_reads(record: Path) -> bool:
    """Whether a results folder's run record is absent (nothing to heal) or reads as one."""
    import yaml

    if not record.exists():
        return True
    try:
        return isinstance((yaml.safe_load(record.read_text()) or {}).get("config"), dict)
    except (OSError, UnicodeDecodeError, yaml.YAMLError, AttributeError):
        return False


def record_run(cfg: Mapping[str, Any], results: str, workflow) -> None:
    """At the start of a run (not a dry run): who owns the results folder."""
    import yaml

    from vbishm.files.store import atomic_path

    record = Path(results) / RECORD
    # in the config's own order: a grid's cells are labelled in the order of its keys, which the
    # scrub's plan of this record must give again
    text = yaml.safe_dump({"config_files": _config_files(workflow), "config": dict(cfg)}, sort_keys=False)
    if not record.exists() or record.read_text() != text:
        with atomic_path(record) as tmp:
            tmp.write_text(text)


INSPECTING = (
    "--dry-run", "--dryrun", "--lint", "--report", "--summary", "--detailed-summary", "--dag",
    "--rulegraph", "--filegraph", "--list-rules", "--list", "--list-changes", "--lc", "--unlock",
    "--cleanup-metadata", "--cm", "--list-target-rules", "--print-compilation",
)  # fmt: skip
"""Snakemake options that run no job. Snakemake parses the workflow before it knows which
executor runs it (``workflow.dryrun`` is False then), so the command line says."""


def runs_jobs(argv: list[str]) -> bool:
    """Whether Snakemake's command line ``argv`` runs jobs: not a dry run (``-n``, also among
    other one-letter flags as in ``-np``), a lint, a report or a listing."""
    for arg in argv:
        if arg == "--":
            break
        if arg.split("=")[0] in INSPECTING or _short_flags_say_dry(arg):
            return False
    return True


TAKES_VALUE = frozenset("jcsdRUCTPDS")
"""Snakemake's short options that take a value (``-j2``, ``-c 2``, ``-s FILE``, ...): in a
cluster of short flags, what follows one of them is its value, not more flags."""


def _short_flags_say_dry(arg: str) -> bool:
    """Whether a cluster of short flags (``-n``, ``-np``, ``-nj2``) holds ``-n`` before any
    option whose value the rest is (``-j2n`` is ``--jobs 2n``)."""
    if not arg.startswith("-") or arg.startswith("--") or len(arg) < 2:
        return False
    for letter in arg[1:]:
        if letter == "n":
            return True
        if letter in TAKES_VALUE or not letter.isalpha():
            return False
    return False


def hold_study(study: str) -> None:
    """Hold the study's run lock for the rest of this process, or refuse: a second run of one
    study beside the first would write the same files (different studies run side by side)."""
    if os.name == "nt":  # no flock; Snakemake's own locks still refuse overlapping runs
        return
    import fcntl

    RUNS.mkdir(parents=True, exist_ok=True)
    path = RUNS / f"{study}.lock"
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        holder = path.read_text().strip() or "unknown"
        raise StudyError(
            f"study {study} is being run by another Snakemake in this folder (host and pid: {holder}); "
            "wait for it to finish, or stop it, then run again"
        ) from None
    os.ftruncate(fd, 0)
    os.write(fd, f"{socket.gethostname()} {os.getpid()}\n".encode())
    _HELD[study] = fd


def live_runs() -> list[str]:
    """The other runs alive in this folder: the run locks some other process holds."""
    if os.name == "nt" or not RUNS.is_dir():
        return []
    import fcntl

    alive = []
    for path in sorted(RUNS.glob("*.lock")):
        if path.stem in _HELD:
            continue
        fd = os.open(path, os.O_RDONLY)
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except OSError:
            alive.append(f"{path.stem} ({path.read_text().strip()})")
        finally:
            os.close(fd)
    return alive


def remove_stale_locks() -> None:
    """Remove the locks of Snakemake runs that were killed (``kill -9``, power loss).

    Snakemake leaves its lock files behind then, and the next plain run would stop with a
    LockException. They are removed only while no other run lives in this folder (none holds
    its study's run lock), so a run still going, of any study, keeps its locks.
    """
    if not LOCKS.is_dir() or not any(LOCKS.iterdir()) or live_runs():
        return
    for lock in LOCKS.iterdir():
        lock.unlink(missing_ok=True)
    _say("Note: removed the locks of an earlier run that ended without releasing them.")


def check_report_target(cfg: Mapping[str, Any], argv: list[str]) -> None:
    """Refuse ``--report`` into another study's results folder: the report is always the
    config's own study's, so a report path inside ``results/<other>/`` would put another study's
    page (the default config's, typically, with ``--configfile`` left out) into that folder."""
    target = None
    for i, arg in enumerate(argv):
        if arg == "--":
            break
        if arg == "--report":
            following = argv[i + 1] if i + 1 < len(argv) else ""
            target = following if following and not following.startswith("-") else "report.html"
        elif arg.startswith("--report="):
            target = arg.split("=", 1)[1]
    if target is None:
        return
    root = Path("results").resolve()
    try:
        parts = Path(target).resolve().relative_to(root).parts
    except ValueError:
        return  # outside results/: the user's own place for it
    if len(parts) < 2 or parts[0] == cfg["study"]:
        return
    other = parts[0]
    made_by = _made_by(root / other / RECORD)
    hint = (
        f" results/{other}/ was made by {' '.join(made_by)}: snakemake --report {target} "
        + " ".join(f"--configfile {f}" for f in made_by)
        if made_by
        else f" Add the --configfile of study {other}."
    )
    raise StudyError(
        f"--report {target} is inside results/{other}/, but this run's config is study "
        f"{cfg['study']!r}'s: the page would be study {cfg['study']}'s report in study {other}'s "
        f"folder.{hint}"
    )


def _made_by(record: Path) -> list[str]:
    """The config files a results folder's run record names (none where it has none)."""
    import yaml

    try:
        files = (yaml.safe_load(record.read_text()) or {}).get("config_files") or []
    except (OSError, yaml.YAMLError, AttributeError):
        return []
    return [str(f) for f in files] if isinstance(files, list) else []
