"""Each manifest record read and checked before any job: its channels, its sampling, its length.

What a check found is kept in a cache by file digest, so a rerun rereads only new or changed records.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vbishm.measured import units
from vbishm.measured.declaration import Channel, MeasuredSpec
from vbishm.measured.manifest import ManifestError, Record, RecordPlan
from vbishm.measured.readers import FormatError, Raw, header_unit, read

GAP = 1.5
"""A time step longer than GAP x the record's median step is a gap (a lost sample or more)."""
IRREGULAR = 1e-3
"""Relative deviation of a time step from the median beyond which sampling is irregular."""
RATE_TOLERANCE = 1e-6
"""Relative difference of two sampling rates below which they are one rate (time columns
written with a few digits give rates that differ in the last ones)."""


@dataclass(frozen=True)
class Checked:
    """What reading a record found: its samples and sampling rate."""

    samples: int
    sampling_rate: float


def _where(plan: RecordPlan, r: Record) -> str:
    return f"{plan.manifest} row {r.row} ({r.file})"


def columns(raw: Raw, s: MeasuredSpec) -> dict[Channel, np.ndarray]:
    """Each declared channel's values, found by column name (its header's name with or without
    the ``[unit]``), or by quantity and position.

    Raises
    ------
    ValueError
        A declared channel the file lacks, or a channel the file has and the study neither
        declares nor ignores (``measured.ignore``), or an ignored column the file lacks.
    """
    out, used = {}, set()
    for c in s.channels:
        bare = header_unit(c.column)[0]
        name = next((n for n in (c.column, bare, c.alias) if n in raw.columns), None)
        if name is None:
            continue
        out[c] = raw.columns[name]
        used.add(name)
    ignored = {header_unit(n)[0] for n in s.ignore}
    missing = [c.column for c in s.channels if c not in out]
    extra = sorted(set(raw.columns) - used - ignored)
    absent = sorted(ignored - set(raw.columns))
    if missing or extra:
        raise ValueError(
            f"{len(raw.columns)} channels {sorted(raw.columns)} where measured.channels declares "
            f"{len(s.channels)} {[c.column for c in s.channels]}"
            + (f"; missing {missing}" if missing else "")
            + (f"; not declared {extra} (declare them, or list them in measured.ignore)" if extra else "")
        )
    if absent:
        raise ValueError(f"measured.ignore names {absent}, which this record does not have")
    return out


def unit_of(c: Channel, raw: Raw) -> str:
    """The unit of a channel's values in this record: the one declared, the header's where none
    is; both must agree.

    Raises
    ------
    ValueError
        Naming the column and both units where they contradict, an unknown unit, or no unit.
    """
    stated = raw.units.get(c.alias) or raw.units.get(header_unit(c.column)[0]) or raw.units.get(c.column)
    unit = c.units if c.units is not None else stated
    if unit is None:
        raise ValueError(
            f"channel {c.column}: no unit, neither in measured.channels nor in the file's header "
            "(name [unit])"
        )
    if units.factor(c.quantity, unit) is None:
        raise ValueError(
            f"channel {c.column}: unit {unit!r} of {c.quantity} cannot be converted to "
            f"{units.SI[c.quantity]} (known: {units.known(c.quantity)})"
        )
    if stated is not None and c.units is not None and units.factor(c.quantity, stated) != c.factor:
        raise ValueError(
            f"channel {c.column}: the file states {stated!r}, measured.channels {c.units!r}: "
            "which is it? (remove one, or make them agree)"
        )
    return unit


def sampling(raw: Raw, s: MeasuredSpec, n: int) -> float:
    """The record's sampling rate (Hz), from its time column, its own statement or the study's.

    Raises
    ------
    ValueError
        A time column that is not increasing, has a gap or is irregular; rates that
        disagree; or no rate at all.
    """
    rates = {}
    if raw.time is not None:
        t = raw.time
        if t.size != n or not np.all(np.isfinite(t)):
            raise ValueError(
                f"time column {s.time_column!r} has {t.size} finite-checked values for {n} samples"
            )
        dt = np.diff(t)
        if not np.all(dt > 0):
            i = int(np.flatnonzero(dt <= 0)[0])
            what = "repeats" if dt[i] == 0 else "goes backwards"
            where = f"line {raw.lines[i + 1]} of the file" if raw.lines is not None else f"sample {i + 1}"
            raise ValueError(f"time {what} at {where} (t = {t[i + 1]!r} s after {t[i]!r} s)")
        step = float(np.median(dt))
        gaps = np.flatnonzero(dt > GAP * step)
        if gaps.size:
            i = int(gaps[0])
            where = f"line {raw.lines[i]}" if raw.lines is not None else f"sample {i}"
            raise ValueError(
                f"a gap of {dt[i]:.6g} s after t = {t[i]:.6g} s ({where}) in a record sampled every "
                f"{step:.6g} s: {gaps.size} gap(s); split the record or fill it before ingest"
            )
        if np.max(np.abs(dt - step)) > IRREGULAR * step:
            i = int(np.argmax(np.abs(dt - step)))
            raise ValueError(f"irregular sampling: step {dt[i]:.6g} s at sample {i} against {step:.6g} s")
        rates["its time column"] = (n - 1) / float(t[-1] - t[0])
    if raw.sampling_rate is not None:
        rates["the file"] = raw.sampling_rate
    if s.sampling_rate is not None:
        rates["measured.sampling_rate"] = s.sampling_rate
    if not rates:
        raise ValueError(
            "no sampling rate: "
            + (f"no time column {s.time_column!r}" if s.time_column else "measured.time_column is null")
            + ", the file states none, and measured.sampling_rate is not set"
        )
    values = list(rates.values())
    if max(values) - min(values) > RATE_TOLERANCE * max(values):
        raise ValueError(
            "unequal sampling rates: " + ", ".join(f"{v:.9g} Hz from {k}" for k, v in rates.items())
        )
    return values[0]


def check_record(
    raw: Raw, s: MeasuredSpec, need: int, span: float = float("inf")
) -> tuple[dict[Channel, np.ndarray], Checked]:
    """Check a record as read: channels, units, lengths, finite values in the range the passage
    file's readers accept (``span``, m: the bridge's, which bounds a displacement), and sampling.

    Returns each declared channel's values in SI units (m s-2, m; as read where the unit is
    already SI, to the bit) and what was found.

    Raises
    ------
    ValueError
        Saying what is wrong (the caller names the row).
    """
    values = columns(raw, s)
    found_units = {c: unit_of(c, raw) for c in values}
    lengths = {c.column: v.size for c, v in values.items()}
    n = next(iter(lengths.values()))
    if len(set(lengths.values())) > 1:
        raise ValueError(f"channels of unequal length: {lengths}")
    for c, v in values.items():
        bad = np.flatnonzero(~np.isfinite(v))
        if bad.size:
            raise ValueError(
                f"channel {c.column}: {bad.size} NaN or missing value(s), the first at sample {bad[0]}; "
                "fill or split the record before ingest"
            )
    si = {
        c: v if (f := units.factor(c.quantity, found_units[c])) == 1.0 else v * f for c, v in values.items()
    }
    _check_ranges(values, si, found_units, span)
    if n < need:
        raise ValueError(f"too short: {n} samples, where the ARIMA order needs at least {need}")
    return si, Checked(n, sampling(raw, s, n))


def _check_ranges(
    values: dict[Channel, np.ndarray], si: dict[Channel, np.ndarray], found: dict[Channel, str], span: float
) -> None:
    """Refuse a value the passage file's readers would refuse as corruption once ingested (a
    logger's overflow, a unit that is not the column's): refused here, where it can be named
    by its column and sample, instead of failing every later run with a passage that ingest
    makes again the same."""
    from vbishm.files.passage_file import MAX_ACCELERATION, MAX_STRAIN

    limits = {
        "acceleration": (MAX_ACCELERATION, "m s-2"),
        "vehicle_acceleration": (MAX_ACCELERATION, "m s-2"),
        "displacement": (span, "m (the span)"),
        "wheel_deflection": (span, "m (the span)"),
        "strain": (MAX_STRAIN, "m/m"),
    }
    for c, v in values.items():
        if c.quantity not in limits:
            continue
        limit, unit = limits[c.quantity]
        size = np.abs(si[c])
        over = np.flatnonzero(size >= limit)
        if over.size:
            raise ValueError(
                f"channel {c.column}: {float(v[over[0]]):.6g} {found[c]} at sample {over[0]} (data row "
                f"{over[0] + 1}) is {float(size[over[0]]):.3g} {unit.split()[0]}, at or beyond the {limit:g} "
                f"{unit} a stored passage may hold; {over.size} such value(s): fix or drop the record"
            )


CHECKS_VERSION = 4
"""Raised when the checks grow stricter (2: the values' ranges; 3: header units; 4: the ranges of
the vehicle's channels), so that cached passes expire."""
CACHE = Path(".snakemake") / "vbishm-measured-checks.json"
"""Checks of records already read, by file identity (size, mtime) and declaration: a run's
planning reads only new or changed records."""


def check_all(
    plan: RecordPlan, s: MeasuredSpec, need: int, cache: Path | None = CACHE, span: float = float("inf")
) -> dict[str, Checked]:
    """Read and check every record; every record's rate must be the study's (the first's).

    Returns record path -> :class:`Checked`.

    Raises
    ------
    ManifestError
        Naming the row and file.
    """
    # the checks' own version too: a record passed by an earlier, laxer check is read again
    declared = hashlib.sha256(
        json.dumps(
            [s.channels, s.time_column, s.sampling_rate, s.encoding, s.ignore, need, span, CHECKS_VERSION],
            default=str,
        ).encode()
    )
    tag = declared.hexdigest()[:16]
    stored = _load(cache)
    fresh, out = {}, {}
    first: tuple[Record, float] | None = None
    for r in plan.records:
        st = os.stat(r.path)
        ident = f"{os.path.abspath(r.path)}|{st.st_size}|{st.st_mtime_ns}|{tag}"
        if ident in stored:
            checked = Checked(*stored[ident])
        else:
            try:
                _, checked = check_record(read(r.path, s.time_column, s.encoding), s, need, span)
            except (FormatError, ValueError) as exc:
                raise ManifestError(_where(plan, r), str(exc)) from None
        fresh[ident] = [checked.samples, checked.sampling_rate]
        if first is None:
            first = (r, checked.sampling_rate)
        elif abs(checked.sampling_rate - first[1]) > RATE_TOLERANCE * first[1]:
            raise ManifestError(
                _where(plan, r),
                f"unequal sampling rates: {checked.sampling_rate:.9g} Hz, where row {first[0].row} "
                f"({first[0].file}) has {first[1]:.9g} Hz; resample to one rate (the ARIMA "
                "coefficients depend on it)",
            )
        out[r.path] = checked
    if cache is not None and fresh != stored:
        _store(cache, fresh)
    return out


def _load(cache: Path | None) -> dict[str, list]:
    if cache is None or not cache.is_file():
        return {}
    try:
        return json.loads(cache.read_text())
    except (OSError, ValueError):
        return {}


def _store(cache: Path, data: dict[str, list]) -> None:
    from vbishm.files.store import atomic_path

    try:
        with atomic_path(cache) as tmp:
            tmp.write_text(json.dumps(data))
    except OSError:  # a read-only checkout: checks are redone next time, nothing is lost
        pass


def file_sha256(path: str | os.PathLike) -> str:
    """SHA-256 of a record file's bytes, stored with its passage file."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()
