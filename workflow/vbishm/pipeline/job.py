"""Support for the workflow's thin scripts: logging, warnings and metadata of a job."""

from __future__ import annotations

import logging
import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

STUDY_FOLDER: list[Any] = []
"""The running job's study folder (``results/<study>``, resolved), set by :func:`job_log`: a
job moves aside only files inside it."""


@contextmanager
def job_log(smk: Any) -> Iterator[logging.Logger]:
    """Send logging and every Python warning of a Snakemake job to its ``log:`` file.

    On an exception the traceback is logged before it propagates, so the job's
    log says why it failed.
    """
    from pathlib import Path

    study = (getattr(smk, "config", None) or {}).get("study")
    STUDY_FOLDER[:] = [Path("results", str(study)).resolve()] if study else []
    logger = logging.getLogger("vbishm")
    # the log file only: Snakemake shows it when a job fails (show-failed-logs)
    handlers: list[logging.Handler] = []
    if getattr(smk, "log", None):
        handlers.append(logging.FileHandler(smk.log[0], mode="w"))
    else:
        handlers.append(logging.StreamHandler(sys.stderr))
    fmt = logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s")
    root = logging.getLogger()
    for h in handlers:
        h.setFormatter(fmt)
        root.addHandler(h)
    root.setLevel(logging.INFO)
    logging.captureWarnings(True)
    warnings.simplefilter("always")
    try:
        yield logger
    except Exception:
        logger.exception("job failed")
        raise
    finally:
        for h in handlers:
            root.removeHandler(h)
            h.close()
        logging.captureWarnings(False)


BUNDLE_MARK = "__"
"""A bundled rule is named ``<stage rule>__<first>_<last>``; files record the stage rule."""


def _inside_study(path: Any) -> bool:
    from pathlib import Path

    if not STUDY_FOLDER:
        return True
    return Path(path).resolve().is_relative_to(STUDY_FOLDER[0])


def job_metadata(smk: Any, passage: str | None = None) -> dict[str, Any]:
    """Wildcards, rule name, the code's identity and the stage's code digest, for a file's attributes.

    ``passage`` is the passage label of one file of a bundled job, whose rule has no
    ``seed`` wildcard: the metadata is then what a one-passage job would have written.
    """
    from vbishm.provenance import code_identity
    from vbishm.study.layout import HUNDREDS

    meta = {f"wildcards.{k}": str(v) for k, v in dict(smk.wildcards.items()).items()}
    if passage is not None:
        # an aligned bundle's hundreds are the passage label's head, which "seed" holds whole
        meta.pop(f"wildcards.{HUNDREDS}", None)
        meta["wildcards.seed"] = passage
    meta["rule"] = str(getattr(smk, "rule", "")).split(BUNDLE_MARK)[0]
    meta.update(code_identity())
    code = getattr(smk.params, "code", None) if hasattr(smk, "params") else None
    if code:
        meta["vbishm.stage_digest"] = str(code)
    return meta


def passages(smk: Any) -> Iterator[tuple[str | None, str, dict[str, Any]]]:
    """The passages of a job: ``(input file or None, output file, metadata)`` for each.

    A job makes one passage's file, or ``passages_per_job`` of them (a
    bundle). A bundle's files differ only in the passage label, which is the file's
    name (``.../<role>/<label>.nc``), and each gets the metadata a one-passage job
    would give it: bundling changes no stored byte.
    """
    from pathlib import Path

    inputs = list(smk.input) if len(smk.input) else [None] * len(smk.output)
    if len(inputs) != len(smk.output):
        raise ValueError(f"rule {smk.rule}: {len(inputs)} inputs for {len(smk.output)} passage files")
    bundled = "seed" not in dict(smk.wildcards.items())
    for source, output in zip(inputs, smk.output, strict=True):
        yield source, output, job_metadata(smk, Path(output).stem if bundled else None)


@contextmanager
def regenerate_if_corrupt(log: logging.Logger) -> Iterator[None]:
    """A corrupt input is moved aside (``<name>.corrupt``) and the job fails naming it, so that
    the next run regenerates the input instead of failing on it forever."""
    from vbishm.files.store import CorruptFileError, quarantine

    try:
        yield
    except CorruptFileError as exc:
        # every bad input found is moved aside at once, so that one rerun heals them all; a file
        # outside the running study's folder (another study's, which a foreign file copied in
        # names) is named and left alone: a study touches only its own folder
        moved = {}
        for path, reason in exc.found.items():
            if not _inside_study(path):
                log.error("input %s (%s) is outside this study's folder: left where it is", path, reason)
                moved[path] = f"{reason}; outside this study's folder, left where it is"
                continue
            target = quarantine(path)
            log.error(
                "input %s is corrupt (%s); moved to %s. Run the study again to regenerate it.",
                path,
                reason,
                target,
            )
            moved[path] = f"{reason}; moved to {target}: rerun to regenerate it"
        raise CorruptFileError.of(moved) from None
