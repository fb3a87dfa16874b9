"""Text outputs: CSV tables with their sidecars, and sealed reStructuredText.

A table is plain CSV (any reader reads it as it is); its sidecar ``<name>.json`` holds what made
it and the SHA-256 of the table and of itself. A reStructuredText output (the report page, a
caption) ends with a comment holding the SHA-256 of every byte before it. Every reader checks
them and raises :class:`~vbishm.files.store.CorruptFileError`, so that a job moves a bad one
aside to be made again.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from vbishm.files.store import CorruptFileError, atomic_path


@contextmanager
def writing_sealed(path: str | os.PathLike, mark: str) -> Iterator[Any]:
    """A text file at ``path``: written aside, sealed with a last line ``mark`` + the SHA-256 of
    every byte before it, then renamed in."""
    import hashlib

    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            yield fh
        digest = hashlib.sha256(tmp.read_bytes()).hexdigest()
        with open(tmp, "a", encoding="utf-8") as fh:
            fh.write(f"{mark}{digest}\n")


SIDECAR = ".json"
"""A CSV table's sidecar, ``<name>.json`` beside it: what made the table (its provenance, the
settings digest its readers check) and the SHA-256 of the table's bytes with the rest of the
sidecar, so that the table itself is plain CSV that any reader reads as it is."""


def sidecar_path(path: str | os.PathLike) -> Path:
    """Where the sidecar of the table at ``path`` lies (``summary.csv`` -> ``summary.json``)."""
    return Path(path).with_suffix(SIDECAR)


def _table_digest(data: bytes, about: Mapping[str, Any]) -> str:
    import hashlib

    canonical = json.dumps(about, sort_keys=True, ensure_ascii=True).encode()
    return hashlib.sha256(data + b"\0" + canonical).hexdigest()


@contextmanager
def writing_table(path: str | os.PathLike, about: Mapping[str, Any] | None = None) -> Iterator[Any]:
    """A text file for a plain CSV table at ``path`` (no comment lines), and its sidecar
    (:func:`sidecar_path`) with ``about`` and the digest of both, each written aside and renamed
    in: the table first, so that a crash between the two leaves a table its sidecar refuses."""
    about = dict(about or {})
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            yield fh
        data = tmp.read_bytes()
    record = {"table": Path(path).name, **about, "content_sha256": _table_digest(data, about)}
    with atomic_path(sidecar_path(path)) as tmp:
        tmp.write_text(json.dumps(record, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")


def table_about(path: str | os.PathLike, data: bytes | None = None) -> dict[str, Any]:
    """The sidecar of the table at ``path`` without its digest, checked against the table's bytes
    (``data``, read here if not given): a :class:`CorruptFileError` of the table where the
    sidecar is missing, unreadable, or its digest is not the table's and its own."""
    side = sidecar_path(path)
    data = Path(path).read_bytes() if data is None else data
    try:
        record = json.loads(side.read_text(encoding="utf-8"))
    except FileNotFoundError:
        why = f"its sidecar {side.name} is missing (written by an older vbishm?)"
        raise CorruptFileError(path, why) from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise CorruptFileError(path, f"its sidecar {side.name} does not read as JSON ({exc})") from None
    if not isinstance(record, dict) or record.get("table") != Path(path).name:
        raise CorruptFileError(path, f"its sidecar {side.name} is not this table's")
    digest = record.pop("content_sha256", None)
    about = {k: v for k, v in record.items() if k != "table"}
    if digest != _table_digest(data, about):
        why = f"its content differs from its checksum in {side.name} (edited or damaged)"
        raise CorruptFileError(path, why)
    return about


def _utf8(path: str | os.PathLike) -> str:
    try:
        return Path(path).read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise CorruptFileError(path, f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None


def _sealed_text(path: str | os.PathLike, mark: str) -> str:
    """The text of a sealed output before its digest line (``mark``), checked against it."""
    import hashlib

    text = _utf8(path)
    at = text.rfind(mark)
    last = text[at:].rstrip("\n") if at >= 0 else ""
    if at < 0 or (at and text[at - 1] != "\n") or "\n" in last:
        raise CorruptFileError(path, f"no '{mark.strip()}' last line (cut short, or not written by vbishm)")
    if hashlib.sha256(text[:at].encode("utf-8")).hexdigest() != last.removeprefix(mark).strip():
        raise CorruptFileError(path, "its content differs from its checksum (edited or damaged)")
    return text[:at]


RST_DIGEST = ".. content_sha256: "
"""The last line of a reStructuredText output (the report page, a caption): a comment the
report does not show, the SHA-256 of every byte before it."""


def write_rst(path: str | os.PathLike, text: str) -> None:
    """A reStructuredText output, written safely and sealed with its digest comment (after a
    blank line, so that it ends whatever block the text ends with)."""
    with writing_sealed(path, RST_DIGEST) as fh:
        fh.write(text.rstrip("\n") + "\n\n")


def check_rst(path: str | os.PathLike) -> None:
    """Raise :class:`CorruptFileError` unless the file is a sealed reStructuredText output."""
    _sealed_text(path, RST_DIGEST)


def read_table(
    path: str | os.PathLike, columns: tuple[str, ...] = (), sealed: bool = True
) -> list[dict[str, str]]:
    """The rows of a CSV table a job wrote, checked.

    A table that is not text, fails its sidecar's digest (``sealed``; tables kept under
    ``docs/`` have none), has no header, lacks one of ``columns``, has no rows or ragged ones is a
    :class:`CorruptFileError`, so that the job reading it moves it aside to be made again.
    """
    return read_table_and_about(path, columns, sealed)[0]


def read_table_and_about(
    path: str | os.PathLike, columns: tuple[str, ...] = (), sealed: bool = True
) -> tuple[list[dict[str, str]], dict[str, Any]]:
    """:func:`read_table`'s rows and the sidecar they were checked against (:func:`table_about`;
    ``{}`` for a table read unsealed), the table and the sidecar each read once."""
    import csv

    text = _utf8(path)
    about = table_about(path, text.encode("utf-8")) if sealed else {}
    lines = text.splitlines()
    rows = list(csv.reader(line for line in lines if not line.startswith("#")))

    def bad(what: str) -> CorruptFileError:
        return CorruptFileError(path, f"not a complete table: {what}")

    if not rows:
        raise bad("no header row")
    header, body = rows[0], rows[1:]
    if missing := [c for c in columns if c not in header]:
        raise bad(f"columns {missing} missing from the header")
    if ragged := [i + 2 for i, r in enumerate(body) if len(r) != len(header)]:
        raise bad(f"rows {ragged[:5]} do not have the header's {len(header)} fields")
    if not body:
        raise bad("a header and no rows")
    return [dict(zip(header, r, strict=True)) for r in body], about
