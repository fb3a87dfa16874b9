"""A scrub of a study's stored files: every file checked as its readers check it, and every variable.

    python -m vbishm.verify results/<study>               # list every bad file, exit 1 if any
    python -m vbishm.verify results/<study> --quarantine  # and move each aside (<name>.corrupt)

A plain run reads a file only when a job needs it, so bit rot in a file no job
reads again (a finished study's passages, a variable no stage reads) stays
unnoticed, and Snakemake trusts modification times, which bit rot keeps. The
scrub reads everything: netCDF files through their content digest and every
variable's Fletcher-32 checksum, the per-passage files and the states' stores also through
their readers' range and identity checks; CSV tables and reStructuredText outputs
through their digest line; PNG figures through every chunk's CRC; and the aggregates
(``detection.nc``, ``summary.csv``, ``detectability.nc``) through the settings digest the
study's plan gives them, rebuilt from its run record (``study.yaml``). After
``--quarantine`` a plain ``snakemake -j2`` makes the moved files again.
"""

from __future__ import annotations

import struct
import sys
import zlib
from collections.abc import Callable, Iterator
from functools import partial
from pathlib import Path

from vbishm.features.families import FAMILIES, by_folder
from vbishm.files.passage_file import read_passage
from vbishm.files.state_store import read_store
from vbishm.files.store import CorruptFileError, checked, open_dataset, quarantine
from vbishm.files.text import check_rst, read_table

SKIPPED = ("logs", "benchmarks")
"""Folders of a study that hold no results (a job's log and its timing)."""
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _every_variable(path: Path) -> None:
    with checked(path) as ds:
        for var in ds.variables.values():
            var[:]  # reading verifies every chunk's Fletcher-32


def _passage(path: Path) -> dict:
    """A passage file read as the stages read it (ranges and identity), every variable checked,
    and a measured passage's source unchanged since its ingest."""
    import numpy as np

    # an acceleration-only record stores its displacement as NaN throughout (config/README.md),
    # which is what it is, not damage
    with checked(path) as ds:
        recorded = "displacement" in ds.variables and bool(np.isfinite(ds["displacement"][:]).any())
    out = read_passage(path, ("acceleration", "displacement") if recorded else ("acceleration",))
    _every_variable(path)
    _source_unchanged(path, out["attrs"])
    return out


def _source_unchanged(path: Path, attrs: dict) -> None:
    """A measured passage's source record is the one it was ingested from: its SHA-256 is the
    one the passage stored (``attrs``; an edit that keeps the file's size and modification time
    is invisible to Snakemake). A source no longer there is not checked (it may have been
    archived)."""
    from vbishm.measured.checks import file_sha256

    source, stored = str(attrs.get("source_file", "")), str(attrs.get("source_sha256", ""))
    if not (source and stored and Path(source).is_file()):
        return
    if file_sha256(source) != stored:
        raise CorruptFileError(
            path,
            f"its source {source} has changed since it was ingested (sha256 {stored[:12]}...); "
            "--quarantine moves the passage aside and a plain run ingests the record again",
        )


def check_png(path: Path) -> None:
    """Raise :class:`CorruptFileError` unless every chunk of the PNG has its CRC, up to IEND."""
    data = path.read_bytes()
    if not data.startswith(PNG_SIGNATURE):
        raise CorruptFileError(path, "not a PNG file (its signature)")
    at = len(PNG_SIGNATURE)
    while at + 12 <= len(data):
        (length,) = struct.unpack(">I", data[at : at + 4])
        kind, body = data[at + 4 : at + 8], data[at + 8 : at + 8 + length]
        crc = data[at + 8 + length : at + 12 + length]
        if len(body) != length or len(crc) != 4 or zlib.crc32(kind + body) != struct.unpack(">I", crc)[0]:
            raise CorruptFileError(path, f"PNG chunk {kind!r} at byte {at} fails its CRC")
        if kind == b"IEND":
            return
        at += 12 + length
    raise CorruptFileError(path, "PNG cut short (no IEND chunk)")


def checker(path: Path, seed: int | None = None) -> Callable[[Path], object] | None:
    """How a file of a study is checked, from where it lies and what it is (None: not a result);
    a per-passage file or store also for its identity and, with ``seed``, its study seed."""
    parts = path.parts
    if path.suffix == ".nc":
        kinds = {"passages": _passage, **{f.folder: f.read for f in FAMILIES}}
        per_passage = next((kinds[p] for p in parts if p in kinds), None) or next(
            (by_folder(p).read for p in parts if p.startswith("plugin_")), None
        )
        if per_passage is None:
            return _every_variable
        if per_passage is not _passage and not path.stem.isdigit():
            per_passage = read_store  # a state's store, beside its per-passage files' folder
        # a passage file's reader and a store's check their files' identity against the path
        own = per_passage in (_passage, read_store)
        return lambda p: (_identity(p, per_passage(p), seed, path_checked=own), _every_variable(p))
    return {".csv": read_table, ".rst": check_rst, ".png": check_png}.get(path.suffix)


def _identity(path: Path, read: dict | list[dict], seed: int | None, path_checked: bool) -> None:
    """A per-passage file or a state's store is the one its path names and of this study, from
    what its reader gave (``read``: one passage, or a store's entries): a passage's case,
    severity, role and index against its path (unless its reader did: ``path_checked``), and
    every passage's study seed against the run record's (another study's file at the same path
    passes every checksum). Raises :class:`CorruptFileError` naming the file."""
    from vbishm.files.identity import identity_mismatch

    entries = [e["attrs"] for e in read] if isinstance(read, list) else [read["attrs"]]
    if not path_checked and (why := identity_mismatch(path, entries[0])):
        raise CorruptFileError(path, why)
    for attrs in entries if seed is not None else []:
        own = attrs.get("observations.seed")
        if own is not None and int(own) != seed:
            raise CorruptFileError(
                path,
                f"not this study's file: made with study seed {int(own)}, this study's is {seed} "
                "(another study's file, or one copied in from elsewhere)",
            )


AGGREGATES = ("detection.nc", "summary.csv", "detectability.nc")
"""The files whose settings must be the study's (a cell's, the in-sample pair, the map)."""


def run_record(results: Path) -> dict:
    """The config the study's run record (``study.yaml``) gives.

    Raises
    ------
    CorruptFileError
        Naming the run record where it is missing or does not parse: the aggregates' identity
        cannot be checked then, which the scrub says rather than skipping it silently (a plain
        run writes the record again).
    """
    import yaml

    from vbishm.pipeline.guards import RECORD

    record = results / RECORD
    try:
        return yaml.safe_load(record.read_text())["config"]
    except (OSError, KeyError, TypeError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise CorruptFileError(
            record,
            f"the run record does not read ({type(exc).__name__}), so the aggregates' settings are not "
            "checked; a plain run writes it again",
        ) from None


def expected_settings(config: dict) -> Callable[[str], str] | None:
    """The settings digest of each aggregate (by its path under the study's folder), from the
    study's plan as its run record's ``config`` gives it; None where it no longer plans (a
    measured study's manifest moved away)."""
    from vbishm.errors import ParameterError
    from vbishm.study.identity import expected_settings as of
    from vbishm.study.plan import Plan

    try:
        plan = Plan.from_config(config)
    except (KeyError, TypeError, ValueError, ParameterError):
        return None
    return lambda relative: of(plan, relative)


def _check_settings(path: Path, relative: str, settings: Callable[[str], str]) -> None:
    from vbishm.detection.dataset.summary import read_summary

    if path.suffix == ".nc":
        open_dataset(path, settings=settings(relative))
    else:
        read_summary(path, settings=settings(relative))


def study_files(results: Path) -> Iterator[Path]:
    """Every stored result of a study, in path order."""
    for path in sorted(results.rglob("*")):
        rel = path.relative_to(results).parts
        if path.is_file() and not path.name.startswith(".") and rel[0] not in SKIPPED:
            yield path


def scrub(results: str | Path) -> dict[str, str]:
    """Every bad file of a study (path -> why): corrupt, not the file its path names, or moved
    aside by an earlier check (``.corrupt``) and not made again yet."""
    bad, results = {}, Path(results)
    try:
        config = run_record(results)
    except CorruptFileError as exc:
        bad.update(exc.found)
        config = None
    settings = expected_settings(config) if config is not None else None
    try:
        seed = int(config["observations"]["seed"]) if config is not None else None
    except (KeyError, TypeError, ValueError):
        seed = None
    for path in study_files(results):
        if path.suffix == ".corrupt":  # moved aside earlier: bad until a run makes the file again
            if not path.with_suffix("").exists():
                bad[str(path.with_suffix(""))] = f"missing: moved aside to {path.name}; a run makes it again"
            continue
        check = checker(path, seed)
        if check is None:
            continue
        if settings is not None and path.name in AGGREGATES:
            # its reader with the settings check: checksums as the plain check, and the identity
            check = partial(_check_settings, relative=path.relative_to(results).as_posix(), settings=settings)
        try:
            check(path)
        except CorruptFileError as exc:
            bad.update(exc.found)
    return bad


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="python -m vbishm.verify", description=__doc__.splitlines()[0])
    parser.add_argument("results", help="a study's folder, results/<study>")
    parser.add_argument("--quarantine", action="store_true", help="move every bad file aside")
    args = parser.parse_args(argv)
    results = Path(args.results)
    if not results.is_dir():
        parser.error(f"{results} is not a folder (a study's results/<study>)")
    bad = scrub(results)
    for path, why in bad.items():
        moved = args.quarantine and Path(path).exists()
        print(f"{path}: {why}" + (f"; moved to {quarantine(path).name}" if moved else ""))
    checked_files = sum(1 for _ in study_files(results))
    print(f"{len(bad)} bad of {checked_files} files in {results}" + ("" if bad else ": all good"))
    if bad and args.quarantine:
        print("a plain `snakemake -j2` (with the study's --configfile) makes them again")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
