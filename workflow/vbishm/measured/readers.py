"""One reader per file format a measured record may come in, each a small function.

A reader returns a :class:`Raw` record: the file's columns as stored (name ->
values), the units the file itself states (if it states any), and its time
axis or sampling rate (if it carries one). Mapping columns to sensors, checking
and converting is :mod:`.manifest`'s and :mod:`.ingest`'s work, the same for
every format; so a new format (TDMS, UFF) is one function here and one entry in
:data:`READERS`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass(frozen=True, eq=False)
class Raw:
    """A record as its file holds it.

    Attributes
    ----------
    columns : dict of str -> ndarray (n_time,)
        Values per column, in the file's units.
    time : ndarray (n_time,) or None
        s, where the file has a time column.
    sampling_rate : float or None
        Hz, where the file states one.
    units : dict of str -> str
        Units the file states, per column (a CSV header's ``name [unit]``, netCDF).
    start : str or None
        ISO 8601 time of the first sample, where the file's time column gives it.
    encoding : str or None
        The text encoding a CSV file was read in.
    lines : ndarray (n_time,) of int or None
        Each sample's line in a text file (for messages).
    """

    columns: dict[str, np.ndarray]
    time: np.ndarray | None = None
    sampling_rate: float | None = None
    units: dict[str, str] = field(default_factory=dict)
    start: str | None = None
    encoding: str | None = None
    lines: np.ndarray | None = None


class FormatError(ValueError):
    """A file that its format's reader cannot read as a record."""


def channel_name(quantity: str, x: float) -> str:
    """The column name under which a file that names sensors by position (netCDF) is read:
    ``acceleration@12.5``."""
    return f"{quantity}@{float(x):g}"


ENCODINGS = ("auto", "utf-8", "utf-8-sig", "cp1252", "latin-1")
"""``measured.encoding``: ``auto`` reads UTF-8 (a byte-order mark read past) and, where a file is
not UTF-8, Windows-1252 (what spreadsheet programs and most Windows loggers write)."""

DELIMITERS = (",", ";", "\t")
"""Column separators a CSV header may use; the one it uses most is the file's."""


def _decoded(path: str | Path, encoding: str) -> tuple[str, str]:
    """The file's text and the encoding it was read in."""
    data = Path(path).read_bytes()
    tried = ("utf-8-sig", "cp1252") if encoding == "auto" else (encoding,)
    for name in tried:
        try:
            return data.decode("utf-8-sig" if name == "utf-8" else name), name
        except UnicodeDecodeError as exc:
            error = exc
    raise FormatError(
        f"not a {' or '.join(tried)} text CSV file ({error.reason} at byte {error.start}); "
        "set measured.encoding to the file's encoding"
    ) from None


def header_unit(name: str) -> tuple[str, str | None]:
    """A header cell's name and the unit it states: ``Acc1 [g]`` and ``Acc1 (g)`` are ``Acc1`` in g;
    ``Time (-)`` states none.

    Parameters
    ----------
    name : str
        The header cell.
    """
    import re

    m = re.fullmatch(r"\s*(.*?)\s*[\[(]\s*([^\])]*?)\s*[\])]\s*", name)
    if not m or not m.group(1):
        return name.strip(), None
    unit = m.group(2)
    return m.group(1), None if unit in ("", "-") else unit


def read_csv(path: str | Path, time_column: str | None, encoding: str = "auto") -> Raw:
    """A CSV file with a header row, one column per channel, and optionally a time column.

    Lines starting with ``#`` are comments; the separator is the header's (``,``, ``;`` or a
    tab); a header cell ``name [unit]`` or ``name (unit)`` states its column's unit. The time
    column holds seconds, or ISO 8601 timestamps (any precision, with or without a zone: the
    record's time then counts from its first, which is kept as its start); ``time_column``
    None reads none (the sampling rate gives the time). Values are parsed with correct
    rounding (numpy's parser): a value written with 17 significant digits reads back to the
    same double. numpy, not pandas: an ingest job is a fresh process, and pandas' import
    alone costs a quarter of a second.
    """
    text, used = _decoded(path, encoding)
    numbered = [
        (i, line)
        for i, line in enumerate(text.splitlines(), 1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not numbered:
        raise FormatError("an empty CSV file (no header row)")
    (_, header), data = numbered[0], numbered[1:]
    delimiter = max(DELIMITERS, key=header.count)
    cells = [header_unit(n) for n in header.split(delimiter)]
    names = [n for n, _ in cells]
    if not data:
        raise FormatError(f"a header of {len(names)} names and no rows of values")
    wanted = header_unit(time_column)[0] if time_column else None
    at = names.index(wanted) if wanted in names else None
    first = [v.strip() for k, v in enumerate(data[0][1].split(delimiter)) if k != at]
    if not any(_is_number(v) for v in first):
        raise FormatError(
            f"line {data[0][0]} is a row of units or names ({', '.join(first[:4])}...), not values: "
            "state units in measured.channels and remove the row, or start it with '#'"
        )
    lines = [line for _, line in data]
    keep = [k for k in range(len(names)) if k != at]
    try:
        table = np.loadtxt(lines, delimiter=delimiter, ndmin=2, usecols=keep, encoding=None)
    except ValueError as exc:
        raise FormatError(_loadtxt_message(str(exc), [i for i, _ in data])) from None
    width = len(lines[0].split(delimiter))
    if width != len(names):
        raise FormatError(f"{width} columns of values under a header of {len(names)} names {names}")
    columns = {names[k]: table[:, j].copy() for j, k in enumerate(keep)}
    units = {n: u for n, u in cells if u is not None}
    time, start = None, None
    if at is not None:
        stamps = [line.split(delimiter)[at].strip() for line in lines]
        time, start = time_axis(stamps, [i for i, _ in data])
    return Raw(
        columns, time=time, units=units, start=start, encoding=used, lines=np.array([i for i, _ in data])
    )


def time_axis(stamps: list[str], lines: list[int]) -> tuple[np.ndarray, str | None]:
    """Seconds from a time column's text: numbers as they are, or ISO 8601 timestamps counted
    from the first (returned as the record's start); mixed or unreadable stamps refused by line.

    Parameters
    ----------
    stamps : list of str
        The column's cells, one per data row.
    lines : list of int
        Each row's line in the file.
    """
    from datetime import datetime

    if _is_number(stamps[0]):
        try:
            return np.array([float(v) for v in stamps]), None
        except ValueError:
            k = next(k for k, v in enumerate(stamps) if not _is_number(v))
            raise FormatError(
                f"time {stamps[k]!r} at line {lines[k]} is not a number like the first"
            ) from None
    parsed = []
    for k, v in enumerate(stamps):
        try:
            parsed.append(datetime.fromisoformat(v.replace("Z", "+00:00")))
        except ValueError:
            raise FormatError(
                f"time {v!r} at line {lines[k]} is neither seconds nor an ISO 8601 timestamp "
                "(2022-11-04T08:36:24.897 or with a space, a zone optional)"
            ) from None
    zoned = {t.tzinfo is not None for t in parsed}
    if len(zoned) > 1:
        k = next(k for k, t in enumerate(parsed) if (t.tzinfo is not None) != (parsed[0].tzinfo is not None))
        raise FormatError(f"timestamp {stamps[k]!r} at line {lines[k]} mixes zoned and unzoned times")
    t0 = parsed[0]
    return np.array([(t - t0).total_seconds() for t in parsed]), t0.isoformat()


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _loadtxt_message(text: str, lines: list[int]) -> str:
    """numpy's complaint with its data-row index turned into the file's own line number."""
    import re

    text = text.replace("string ''", "an empty field (a missing value)")
    m = re.search(r"at row (\d+), column (\d+)", text)
    if m and int(m.group(1)) < len(lines):
        where = f"at line {lines[int(m.group(1))]}, column {m.group(2)}"
        return "unreadable value: " + text[: m.start()].rstrip() + f" {where} of the file"
    return f"unreadable values: {text}"


def read_netcdf(path: str | Path, time_column: str | None, encoding: str = "auto") -> Raw:
    """A netCDF file in the project's passage schema: ``time``, ``sensor_x``, and
    ``acceleration`` and/or ``displacement`` (sensor, time) with their ``units``.

    Columns are named by quantity and position (:func:`channel_name`).
    """
    import netCDF4

    try:
        ds = netCDF4.Dataset(path)
    except OSError as exc:
        raise FormatError(f"not a readable netCDF file ({exc})") from None
    with ds:
        ds.set_auto_mask(False)
        if "sensor_x" not in ds.variables:
            raise FormatError("no sensor_x variable: not in the passage schema (see the contract)")
        x = np.asarray(ds["sensor_x"][:], dtype=float)
        columns, units = {}, {}
        for quantity in ("acceleration", "displacement", "strain"):
            if quantity not in ds.variables:
                continue
            var = ds[quantity]
            values = np.asarray(var[:], dtype=float)
            if values.size and np.all(np.isnan(values)):
                continue  # the schema stores a quantity no sensor measured as NaN
            for i, xi in enumerate(x):
                name = channel_name(quantity, xi)
                columns[name] = values[i]
                if "units" in var.ncattrs():
                    units[name] = str(var.getncattr("units"))
        time = (
            np.asarray(ds[time_column][:], dtype=float)
            if time_column and time_column in ds.variables
            else None
        )
        rate = float(ds.getncattr("sampling_rate")) if "sampling_rate" in ds.ncattrs() else None
    return Raw(columns, time=time, sampling_rate=rate, units=units)


def read_mat(path: str | Path, time_column: str | None, encoding: str = "auto") -> Raw:
    """A MATLAB file (v4 to v7.2, through scipy): one vector per channel, optionally a
    time vector (s) and a scalar ``fs`` or ``sampling_rate`` (Hz).

    v7.3 files are HDF5: save with ``-v7`` or read them with the netCDF reader's
    schema instead.
    """
    from scipy.io import loadmat
    from scipy.io.matlab import MatReadError

    try:
        data = loadmat(path, squeeze_me=True)
    except (MatReadError, ValueError, NotImplementedError) as exc:
        raise FormatError(f"not a MATLAB file scipy can read ({exc}; v7.3 files are HDF5)") from None
    rate = None
    for key in ("fs", "sampling_rate"):
        if key in data:
            rate = float(np.asarray(data.pop(key)).item())
    columns = {
        k: np.atleast_1d(np.asarray(v, dtype=float))
        for k, v in data.items()
        if not k.startswith("__") and np.asarray(v).dtype.kind in "fiu"
    }
    time = columns.pop(time_column, None)
    return Raw(columns, time=time, sampling_rate=rate)


def read_tdms(path: str | Path, time_column: str | None, encoding: str = "auto") -> Raw:
    """A TDMS file (National Instruments loggers, through npTDMS): every channel of every group,
    named by its channel name (``group/channel`` where two groups share a name); its
    ``unit_string`` property as its unit, ``wf_increment`` as the sampling step and
    ``wf_start_time`` as the record's start; a channel named ``time_column`` as the time axis.
    """
    try:
        from nptdms import TdmsFile
    except ImportError:
        raise FormatError("reading .tdms files needs npTDMS: pip install 'vbishm[tdms]'") from None
    try:
        tdms = TdmsFile.read(path)
    except Exception as exc:  # npTDMS raises several types for a file it cannot parse
        raise FormatError(f"not a TDMS file npTDMS can read ({type(exc).__name__}: {exc})") from None
    found = [(g.name, c) for g in tdms.groups() for c in g.channels()]
    names = [c.name for _, c in found]
    columns, units, steps, starts = {}, {}, set(), set()
    for group, c in found:
        name = c.name if names.count(c.name) == 1 else f"{group}/{c.name}"
        columns[name] = np.asarray(c[:], dtype=float)
        props = c.properties
        if props.get("unit_string"):
            units[name] = str(props["unit_string"])
        if "wf_increment" in props:
            steps.add(float(props["wf_increment"]))
        if "wf_start_time" in props:
            starts.add(str(np.datetime64(props["wf_start_time"], "us")))
    time = columns.pop(time_column, None) if time_column else None
    units.pop(time_column or "", None)
    if len(steps) > 1:
        raise FormatError(f"channels sampled at different steps {sorted(steps)} s")
    rate = 1.0 / steps.pop() if steps else None
    return Raw(
        columns, time=time, sampling_rate=rate, units=units, start=starts.pop() if len(starts) == 1 else None
    )


READERS = {".csv": read_csv, ".txt": read_csv, ".nc": read_netcdf, ".mat": read_mat, ".tdms": read_tdms}
"""File suffix -> reader. A new format is a function of (path, time column, encoding) -> :class:`Raw`."""


def read(path: str | Path, time_column: str | None = "time", encoding: str = "auto") -> Raw:
    """Read a record with the reader for its suffix.

    Raises
    ------
    FormatError
        No reader for the suffix, or the file does not read as one.
    """
    suffix = Path(path).suffix.lower()
    if suffix not in READERS:
        raise FormatError(
            f"no reader for {suffix or 'files without a suffix'!r} files (readers: {sorted(READERS)})"
        )
    return READERS[suffix](path, time_column, encoding)
