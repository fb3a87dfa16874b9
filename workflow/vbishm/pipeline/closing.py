"""What a finished run tells the user: where the results are, this study's report command, the answer.

The report command carries the run's own config options (``--configfile``, ``--config``): typed
without them, ``snakemake --report`` would make the default config's report.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping
from pathlib import Path

CONFIG_OPTIONS = ("--configfile", "--configfiles", "--config", "-C")
"""Snakemake's options that choose the config: a report made without the run's own is another
study's (the default config's, or the run's without its ``--config`` edits)."""


def config_arguments(argv: list[str]) -> list[str]:
    """The config options of Snakemake's command line ``argv`` with their values, as typed."""
    out: list[str] = []
    taking = False
    for arg in argv:
        if arg == "--":
            break
        if arg.split("=")[0] in CONFIG_OPTIONS:
            out.append(arg)
            taking = arg in CONFIG_OPTIONS  # "--config=k=v" carries its one value
        elif arg.startswith("-"):
            taking = False
        elif taking:
            out.append(arg)
    return out


def report_command(results: str, argv: list[str]) -> str:
    """The command that writes the report of the study a run with command line ``argv`` made:
    ``snakemake --report <results>/report.html`` with that run's config options."""
    import shlex

    return shlex.join(["snakemake", "--report", f"{results}/report.html", *config_arguments(argv)])


def headline(results: str, argv: list[str] | None = None) -> str:
    """What a finished run tells the user: where the results are, the command that writes this
    study's report (with the run's own config options, ``argv`` its command line), and the
    answer per state."""
    summary = Path(results) / "summary.csv"
    if (Path(results) / "detectability.nc").exists():  # a grid study: its maps, a summary a cell
        maps = [
            "detectability.nc",
            *sorted(str(p.relative_to(results)) for p in Path(results).glob("plugins/*/detectability.nc")),
        ]
        lines = [f"Results in {results}/: {', '.join(maps)}, cells/<cell>/summary.csv, figures/*.png"]
    else:
        lines = [f"Results in {results}/: summary.csv, detection.nc, figures/*.png"]
    lines.append(f"  report: {report_command(results, sys.argv[1:] if argv is None else argv)}")
    if not summary.exists():
        return "\n".join(lines)
    rows = _checked_rows(summary, lines)
    if rows is None:
        return "\n".join(lines)
    lines.append(
        "  state        ARIMA rate/AUC   deflection rate/AUC   location (m): deflection / ARIMA robust"
    )
    try:
        lines += [_headline_row(r) for r in rows]
    except (KeyError, ValueError):  # a summary written by an older version
        lines.append("  (summary.csv has no per-method columns: rerun the detection)")
    for plugin in sorted(Path(results).glob("plugins/*/summary.csv")):  # each plug-in family's own
        lines.append(f"  plug-in {plugin.parent.name} ({plugin.relative_to(results)}), rate/AUC per state:")
        lines.append("    " + "   ".join(_plugin_cell(r) for r in _checked_rows(plugin, lines) or []))
    from vbishm.detection.dataset.monitoring import chart_name

    # a measured study's unknown records: the built-in families' chart, then each plug-in's
    for monitoring in [
        Path(results) / "monitoring.csv",
        *sorted(Path(results).glob("plugins/*/monitoring.csv")),
    ]:
        if not monitoring.exists():
            continue
        chart = monitoring.with_name("figures") / "monitoring.png"
        lines.append(f"  monitoring ({monitoring.relative_to(results)}, {chart.relative_to(results)}):")
        for r in _checked_rows(monitoring, lines) or []:
            lines.append(f"    {chart_name(r['family'], r['sensor_x']):<32} {r['verdict']}")
    return "\n".join(lines)


def _checked_rows(path: Path, lines: list[str]) -> list[dict[str, str]] | None:
    """A table's rows for the headline; a table that fails its check is moved aside instead (a
    plain rerun makes it again) and the headline says so."""
    from vbishm.detection.dataset.summary import read_summary
    from vbishm.files.store import CorruptFileError, quarantine

    try:
        return read_summary(path)
    except CorruptFileError as exc:
        moved = quarantine(path)
        lines.append(f"  {path.name} is corrupt ({exc.reason}): moved to {moved.name}; run again to make it")
        return None


def _plugin_cell(r: Mapping[str, str]) -> str:
    from vbishm.outputs.verdict import state_name

    return f"{state_name(r)} {float(r['detection_rate']):.2f} / {float(r['auc']):.2f}"


def _metres(r: Mapping[str, str], column: str) -> str:
    """A location column as the headline prints it: ``-`` where the family gives none."""
    value = float(r[column])
    return f"{'-':>6}" if math.isnan(value) else f"{value:6.2f}"


def _headline_row(r: Mapping[str, str]) -> str:
    from vbishm.outputs.verdict import state_name

    state = state_name(r)
    where = _metres(r, "location_deflection_m")
    if r.get("bearing_or_zone_deflection") == "bearing":  # a bearing's change, not a zone's
        where = f"support {r['bearing_deflection'].rsplit(' ', 1)[-1]} ({r['bearing_deflection'].split()[0]})"
    return (
        f"  {state:<12} {float(r['detection_rate']):4.2f} / {float(r['auc']):4.2f}      "
        f"{float(r['detection_rate_deflection']):4.2f} / {float(r['auc_deflection']):4.2f}           "
        f"{where} / {_metres(r, 'location_arima_robust_m')}"
    )
