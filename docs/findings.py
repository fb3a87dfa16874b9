"""The README's and docs' findings, generated from the shipped studies' summaries, so they cannot drift.

    python docs/findings.py                 # rewrite every page's generated blocks from docs/summaries/
    python docs/findings.py --check         # exit 1 where a page differs from what they give
    python docs/findings.py --copy paper    # first keep results/paper/'s summaries under docs/summaries/

``docs/summaries/<study>/`` holds the data rows of the study's ``summary.csv`` files (and a
measured study's ``monitoring.csv``) as the shipped study wrote them, at the same paths under
``results/<study>/``, without their sidecars (``summary.json``: the provenance). Each block of
a page (:data:`PAGES`) between ``<!-- findings:<name> ... -->`` and ``<!-- /findings:<name> -->``
is written here from them and from the study's config; the prose around a block carries no
number of its own.
``tests/test_readme.py`` reruns the rendering against README.md, and against a fresh run's files
where they are present.
"""

from __future__ import annotations

import argparse
import math
import sys
import textwrap
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
PAGES = (README, *(REPO / "docs" / page for page in ("findings.md", "measured.md", "validation.md")))
"""The pages that carry generated blocks; each block is on exactly one of them."""
SHIPPED = REPO / "docs" / "summaries"
sys.path.insert(0, str(REPO / "workflow"))

from vbishm.detection.dataset.summary import read_summary  # noqa: E402
from vbishm.outputs import front, verdict  # noqa: E402
from vbishm.simulation.from_config import passage_setup  # noqa: E402
from vbishm.states import HEALTHY  # noqa: E402
from vbishm.study.checks.cross_keys import case_geometry, grid_cells  # noqa: E402

Rows = list[dict[str, str]]


@dataclass(frozen=True)
class Study:
    """A shipped study: its config, and the files of ``results/<name>/`` kept for the README."""

    name: str
    config: Path
    files: tuple[str, ...]
    overrides: str = ""
    """What the README's command gives ``--config`` (YAML), merged into the config as Snakemake does."""

    def cfg(self) -> dict:
        """The study's config with the schema's defaults filled in, as the workflow reads it."""
        import yaml
        from snakemake.utils import update_config, validate

        cfg = yaml.safe_load(self.config.read_text())
        update_config(cfg, yaml.safe_load(self.overrides) or {})
        validate(cfg, str(REPO / "workflow" / "schemas" / "config.schema.yaml"), set_default=True)
        return cfg

    def rows(self, file: str = "summary.csv") -> Rows:
        return read_summary(SHIPPED / self.name / file, sealed=False)


def _cells(config: Path, plugins: tuple[str, ...] = ()) -> tuple[str, ...]:
    """A grid study's summaries: each cell's, and each plug-in family's in each cell."""
    import yaml

    folders = ("", *(f"plugins/{name}/" for name in plugins))
    cells = grid_cells(yaml.safe_load(config.read_text()))
    return tuple(f"cells/{c}/{f}summary.csv" for f in folders for c in cells)


DRIVEBY_PLUGINS = ("driveby", "truck_arima", "wheel")
"""config/driveby.yaml's and driveby_map.yaml's plug-in families: the truck's three."""


CAMPAIGN_MONITOR = (("healthy", 0.0, 6), ("D1", 0.4, 6))
"""The worked example's export: the last 6 test records of each state are written as ``unknown``."""
MONITOR = " ".join(
    f"{case}/{severity:g}:{k}" if severity else f"{case}/0:{k}" for case, severity, k in CAMPAIGN_MONITOR
)

STUDIES = {
    s.name: s
    for s in (
        Study("default", REPO / "config" / "config.yaml", ("summary.csv",)),
        Study("multiple", REPO / "config" / "multiple.yaml", ("summary.csv",)),
        Study(
            "continuous", REPO / "config" / "continuous.yaml", ("summary.csv", "plugins/strain/summary.csv")
        ),
        Study(
            "driveby",
            REPO / "config" / "driveby.yaml",
            (
                "summary.csv",
                "plugins/driveby/summary.csv",
                "plugins/truck_arima/summary.csv",
                "plugins/wheel/summary.csv",
            ),
        ),
        Study(
            "driveby_map",
            REPO / "config" / "driveby_map.yaml",
            _cells(REPO / "config" / "driveby_map.yaml", DRIVEBY_PLUGINS),
        ),
        Study("strain", REPO / "config" / "strain.yaml", ("summary.csv", "plugins/strain/summary.csv")),
        # config/strain.yaml's passages as a logger's continuous files, split into crossings
        # (docs/measured.md's commands): its config is written by the export, its source is strain's
        Study(
            "strain-logger",
            REPO / "config" / "strain.yaml",
            ("summary.csv", "plugins/strain/summary.csv", "monitoring.csv", "plugins/strain/monitoring.csv"),
        ),
        Study("paper", REPO / "config" / "paper.yaml", ("summary.csv", "in_sample/summary.csv")),
        Study(
            "detectability",
            REPO / "config" / "detectability.yaml",
            _cells(REPO / "config" / "detectability.yaml"),
        ),
        Study("weather", REPO / "config" / "weather.yaml", ("summary.csv",)),
        # the weather study with the modal example plug-in (pip install ./examples/vbishm-modal)
        Study("modal", REPO / "config" / "modal.yaml", ("summary.csv", "plugins/modal/summary.csv")),
        Study("seasons", REPO / "config" / "seasons.yaml", ("summary.csv", "monitoring.csv")),
        Study("traffic", REPO / "config" / "traffic.yaml", ("summary.csv",)),
        # the same fleet and passages with the deflection family unconditioned (TRAFFIC_COMMAND)
        Study(
            "traffic-unconditioned",
            REPO / "config" / "traffic.yaml",
            ("summary.csv",),
            "{study: traffic-unconditioned, features: {deflection: {conditioning: none}}}",
        ),
        # the measured study made from config/campaign.yaml by the README's worked example
        Study("campaign-measured", REPO / "config" / "campaign.yaml", ("summary.csv", "monitoring.csv")),
    )
}


# -- formatting ----------------------------------------------------------------------------------


def num(row: Mapping[str, str], key: str) -> float:
    try:
        return float(row[key])
    except (KeyError, ValueError):
        return math.nan


def sci(x: float) -> str:
    """1.7e3: two significant digits, the exponent without its sign padding."""
    mantissa, exponent = f"{x:.1e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def span(values: Sequence[float], digits: int = 2, unit: str = "") -> str:
    """``lo-hi`` of the values (one value where they agree)."""
    lo, hi = f"{min(values):.{digits}f}", f"{max(values):.{digits}f}"
    return (lo if lo == hi else f"{lo}-{hi}") + unit


def pct(x: float) -> str:
    return f"{x:.0%}".replace("%", " %")


def and_list(items: Sequence[str]) -> str:
    items = list(dict.fromkeys(items))
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " or " + items[-1]


def para(text: str) -> str:
    """A paragraph wrapped as the README's prose is."""
    return textwrap.fill(text, WIDTH, break_on_hyphens=False)


def items(texts: Sequence[str]) -> list[str]:
    """A bullet list wrapped as the README's prose is."""
    return [
        textwrap.fill(s, WIDTH, initial_indent="- ", subsequent_indent="  ", break_on_hyphens=False)
        for s in texts
    ]


WIDTH = 95


def damaged(rows: Rows) -> Rows:
    return [r for r in rows if r["case"] != HEALTHY]


def at(rows: Rows, case: str, severity: float) -> dict[str, str]:
    found = [r for r in rows if r["case"] == case and math.isclose(float(r["severity"]), severity)]
    if len(found) != 1:
        raise SystemExit(f"no single summary row for {case} at {severity}")
    return found[0]


def healthy(rows: Rows) -> dict[str, str]:
    return next(r for r in rows if r["case"] == HEALTHY)


# -- the default study: the report's first screen --------------------------------------------------


def verdict_block(study: Study, rows: Rows, passages: int) -> str:
    """The verdict per state, then the summary table, as the report's first screen has them."""
    cfg = study.cfg()
    false_alarm = 1 - float(cfg["detection"]["threshold"]["level"])
    by_state = {
        verdict.state_name(r): " and ".join(f"{c:g}" for c in case_geometry(cfg, r["case"])[0])
        for r in damaged(rows)
    }
    said = verdict.sentences(rows, by_state, passages, false_alarm)
    table = front.markdown_table(rows, passages, false_alarm)
    return "\n".join([*items(said), "", table])


def default_block(study: Study) -> str:
    return verdict_block(study, study.rows(), int(study.cfg()["observations"]["test"]))


def multiple_block(study: Study) -> str:
    """The verdict and table, then per state the zones found against the true ones."""
    rows = study.rows()
    head = verdict_block(study, rows, int(study.cfg()["observations"]["test"]))
    d = damaged(rows)
    right = sum(
        num(r, "zones_deflection") == num(r, "zones_true") and num(r, "zones_missed_deflection") == 0
        for r in d
    )
    missed = sum(int(num(r, "zones_missed_deflection")) for r in d)
    false = sum(int(num(r, "zones_false_deflection")) for r in d)
    true = sum(int(num(r, "zones_true")) for r in d)
    unlocated = [
        f"{verdict.state_name(r)} ({r['not_located_deflection']})"
        for r in d
        if num(r, "zones_deflection") == 0
    ]
    text = (
        f"The number of zones is right, every true zone found within {verdict.LOCATION_TOLERANCE_M:g} m, in "
        f"{right} of {len(d)} damaged states; of {true} true zones {missed} are missed, and {false} zones "
        "found have no true zone within "
        f"{verdict.LOCATION_TOLERANCE_M:g} m. Not located: "
        f"{', '.join(unlocated) or 'none'}."
    )
    return "\n".join([head, "", para(text)])


def two_spans_block(study: Study) -> str:
    """One row per case of the two-span study: where the deflection family puts it at each
    severity (a zone's centre and extent, or a bearing's support and severity), and ARIMA's."""
    cfg, rows = study.cfg(), study.rows()
    x = float(cfg["detection"]["existence_sensor"])
    severities = [float(s) for s in cfg["damage"]["severities"]]
    lines = [
        f"| case (true) | deflection at {' / '.join(pct(s) for s in severities)} | bearing or zone "
        f"| ARIMA at {x:g} m: rate / AUC |",
        "| --- | --- | --- | --- |",
    ]
    for case in dict.fromkeys(r["case"] for r in damaged(rows)):
        at_s = [at(rows, case, s) for s in severities]
        truth = at_s[0].get("damage_bearing") or f"{float(cfg['damage']['cases'][case]):g} m"
        if all(r.get("bearing_or_zone_deflection") == "bearing" for r in at_s):
            where = f"{at_s[0]['bearing_deflection']}, severity " + " / ".join(
                f"{num(r, 'bearing_severity_deflection'):.2f}" for r in at_s
            )
        else:
            where = " / ".join(f"{num(r, 'location_deflection_m'):.2f} m" for r in at_s) + (
                ", extent "
                + " / ".join(f"{num(r, 'extent_deflection_m'):.2f}" for r in at_s)
                + " m (true "
                + " / ".join(f"{num(r, 'true_extent_m'):.2f}" for r in at_s)
                + ")"
            )
        choice = " / ".join(dict.fromkeys(r.get("bearing_or_zone_deflection") or "-" for r in at_s))
        arima = "; ".join(f"{num(r, 'detection_rate'):.2f} / {num(r, 'auc'):.2f}" for r in at_s)
        lines.append(f"| {case} ({truth}) | {where} | {choice} | {arima} |")
    return "\n".join(lines)


def continuous_block(study: Study) -> str:
    """The two-span targets, from ``benchmarks/run.py --only continuous`` (and ``passage``)."""
    rows = benchmark_rows("continuous")
    zones = [r for r in rows if "located_within_1.5m" in r]
    near = next(r for r in rows if "said_a_zone" in r)
    bearings = [r for r in rows if "attributed_in" in r]
    cost = next(r for r in benchmark_rows("passage") if "vs_single_span" in r)
    cover = {w: next(r for r in rows if f"95 % {w} intervals" in r["case"]) for w in ("centre", "extent")}
    located = sorted({r["located_within_1.5m"] for r in zones})

    def status(rs: list[dict]) -> str:
        return "met" if all(r["status"] == "met" for r in rs) else "missed"

    first, last = (z["case"].rsplit(" at ", 1)[1] for z in (zones[0], zones[-1]))
    attributed = ", ".join(r["attributed_in"].split(" of ")[0] for r in bearings)
    severity = [r["median_severity"] for r in bearings]
    text = (
        "Over 10 seeds each (benchmarks/continuous.py, the Teesta section on two 25 m spans): a 1 m x 40 % "
        f"zone at {len(zones)} places from {first} to {last} located within 1.5 m in "
        f"{' to '.join(located)} seeds ({status(zones)}); a bearing seized to fixity 0.4 at each of the "
        f"supports attributed to it in {attributed} of 10 seeds (median severity {min(severity):.3f}-"
        f"{max(severity):.3f}), {max(r['false_alarm_rate'] for r in bearings):.2f} of healthy passages "
        f"flagged at the {bearings[0]['stated_level']:.0%} level ({status(bearings)}); a zone 1 m from the "
        f"pier said a zone in {near['said_a_zone']} of 10 and a bearing in {near['said_a_bearing']}; the "
        f"zones' 95 % intervals held the extent in {cover['extent']['coverage']:.2f} and the centre in "
        f"{cover['centre']['coverage']:.2f} of {cover['extent']['studies']} drawn studies "
        "(target 0.90-0.98). A "
        f"two-span passage costs {cost['vs_single_span']:.2f}x one span of the same length (target 1.3x, "
        f"{cost['status']})."
    )
    return para(text)


def driveby_block(study: Study) -> str:
    """The first frequency from the truck over speeds and road classes (``--only driveby``), and
    the detectability map of benchmarks/driveby.py's zone."""
    sys.path.insert(0, str(REPO / "benchmarks"))
    from driveby import ZONE as zone

    rows = benchmark_rows("driveby")
    lines = [
        "| road, speed | pooled estimate (error) | passages' RMS error | one crossing's resolution "
        "| f_b d / v | residual's weight | the zone: pooled (FE) | AUC, one crossing |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        where = r["case"].split(":")[0]
        lines.append(
            f"| {where} | {r['pooled_hz']:.3f} Hz ({r['pooled_error']:+.1%}) "
            f"| {r['passage_rms_hz']:.2f} Hz | "
            f"{r['resolution_hz']:.1f} Hz | {r['f_d_over_v']:.2f} | {r['residual_weight']:.2f} | "
            f"{r['damaged_pooled_hz']:.3f} Hz ({r['damaged_fe_hz']:.3f} Hz) | {r['auc_zone']:.2f} |"
        )
    target = next(r for r in rows if "target" in r)
    text = (
        f"The bridge's first frequency is {rows[0]['fe_hz']:.3f} Hz (the FE model's); with the "
        f"map's zone ({pct(zone[2])} over {zone[1]:g} m at {zone[0]:g} m) {rows[0]['damaged_fe_hz']:.3f} Hz. "
        f"Target: {target['target']} "
        f"at 10 m/s on class A: {target['status']}" + (f"; {target['why']}." if "why" in target else ".")
    )
    return "\n".join([*lines, "", para(text)])


# -- the paper's study: both protocols ------------------------------------------------------------


def paper_block(study: Study) -> str:
    cfg = study.cfg()
    held, ins = study.rows(), study.rows("in_sample/summary.csv")
    cases = list(cfg["damage"]["cases"])
    x = float(cfg["detection"]["existence_sensor"])
    n, p = int(cfg["observations"]["test"]), sum(cfg["features"]["arima"]["order"][::2])
    level = float(cfg["detection"]["threshold"]["level"])
    s = 0.4
    triple = "/".join(cases)

    def per_case(rows: Rows, key: str, fmt: Callable[[float], str]) -> str:
        return " / ".join(fmt(num(at(rows, c, s), key)) for c in cases)

    head = (
        f"| protocol | healthy DI (sum of D^2) | damaged DI ({triple}, {pct(s)}) | AUC at {x:g} m "
        f"({triple}, {pct(s)}) | detection rate at the F threshold |"
    )
    lines = [head, "| --- | --- | --- | --- | --- |"]
    for label, rows in (("held-out baseline (honest)", held), ("in-sample (the paper's protocol)", ins)):
        di = num(healthy(rows), "damage_index")
        fixed = (n - 1) * p
        di_text = f"{di:.1f} = (n - 1) p" if math.isclose(di, fixed, rel_tol=1e-3) else sci(di)
        lines.append(
            f"| {label} | {di_text} | {per_case(rows, 'damage_index', sci)} | "
            f"{per_case(rows, 'auc', lambda v: f'{v:.2f}')} | "
            f"{per_case(rows, 'detection_rate', lambda v: f'{v:.2g}')} |"
        )

    def exceed(rows: Rows) -> tuple[int, int]:
        d = damaged(rows)
        return sum(round(num(r, "detection_rate") * num(r, "n_valid")) for r in d), sum(
            int(num(r, "n_valid")) for r in d
        )

    k_in, total = exceed(ins)
    k_held, _ = exceed(held)
    healthy_held, healthy_in = (
        round(num(healthy(r), "detection_rate") * num(healthy(r), "n_valid")) for r in (held, ins)
    )
    threshold = num(held[0], "threshold")

    def rho(rows: Rows) -> str:
        return " / ".join(f"{num(at(rows, c, s), 'severity_spearman_rho'):.2g}" for c in cases)

    def largest(rows: Rows) -> str:
        return and_list([f"{v:g}" for v in sorted({num(r, "location_arima_sum_m") for r in damaged(rows)})])

    true = and_list([f"{float(v):g}" for v in cfg["damage"]["cases"].values()])
    facts = [
        f"In-sample the AUC at {x:g} m is {span([num(r, 'auc') for r in damaged(ins)])} "
        f"over all {len(damaged(ins))} damaged states. Held out it is "
        f"{span([num(r, 'auc') for r in damaged(held)])}, and at the best sensor of each state "
        f"{span([num(r, 'best_auc') for r in damaged(held)])}.",
        f"The F limit for a new observation at level {level:g} is {sci(threshold)}: {healthy_held} of "
        f"{int(num(healthy(held), 'n_valid'))} healthy passages exceed it held out and {healthy_in} "
        f"in-sample; {k_held} damaged passage{'s' * (k_held != 1)} of {total} held out and {k_in} "
        f"in-sample, at {x:g} m.",
        f"The largest summed D^2 sits at {largest(held)} m held out and at {largest(ins)} m in-sample, "
        f"whatever the damage (true centres {true} m); Spearman's rho of the DI against severity at "
        f"{x:g} m is {rho(held)} held out and {rho(ins)} in-sample for {' / '.join(cases)}.",
    ]
    d = damaged(held)
    errors = [num(r, "location_error_deflection_m") for r in d]
    where = "; ".join(
        f"{c} (true {float(v):g} m) at "
        f"{span([num(r, 'location_deflection_m') for r in d if r['case'] == c], 2, ' m')}"
        for c, v in cfg["damage"]["cases"].items()
    )
    rel = max(abs(num(r, "extent_deflection_m") / num(r, "true_extent_m") - 1) for r in d)
    facts.append(
        f"**The deflection family** (displacement sensors at "
        f"{pct(passage_setup(cfg).simulation.displacement_noise_ratio)} noise, the same "
        f"{cfg['observations']['baseline']} baseline passages, "
        f"a new road per passage): every damaged state's pooled location within {max(errors):g} m ({where}); "
        f"AUC {span([num(r, 'auc_deflection') for r in d])}; "
        f"{span([100 * num(r, 'detection_rate_deflection') for r in d], 0, ' %')} of single passages above "
        f"its threshold and {span([100 * num(r, 'within_2_5m_deflection') for r in d], 0, ' %')} within "
        f"{verdict.LOCATION_TOLERANCE_M:g} m; the extent within {pct(rel)} of s/(1-s) L_d "
        f"({span([num(r, 'extent_deflection_m') for r in d])} m against "
        f"{span([num(r, 'true_extent_m') for r in d])} m). False alarms: "
        f"{round(num(healthy(held), 'detection_rate_deflection') * n)} of {n}."
    )
    return "\n".join([*lines, "", *items(facts)])


# -- the detectability map ------------------------------------------------------------------------


def detectability_block(study: Study) -> str:
    cfg = study.cfg()
    cells = grid_cells(cfg)
    ((key, _),) = {(k, None) for c in cells.values() for k in c}
    by_cell = {label: study.rows(f"cells/{label}/summary.csv") for label in cells}
    cases = list(cfg["damage"]["cases"])
    lengths = {c: float(v["length"]) for c, v in cfg["damage"]["cases"].items()}
    sevs = [float(s) for s in cfg["damage"]["severities"]]
    x = float(cfg["detection"]["existence_sensor"])

    def reached(rows: Rows, case: str, first: bool) -> str:
        rates = [num(at(rows, case, s), "detection_rate") for s in sevs]
        hit = [s for s, r in zip(sevs, rates, strict=True) if r >= 0.95]
        if not hit:
            return f"not reached ({rates[-1]:.2f} at {pct(sevs[-1])})"
        return pct(hit[0]) + (" severity" if first else "")

    head = " | ".join(f"ARIMA, {lengths[c]:g} m zone: POD >= 0.95 from" for c in cases)
    if key != "simulation.noise_ratio":
        raise SystemExit(f"the detectability block reads a noise grid, not {key}")
    lines = [f"| accelerometer noise | {head} | ARIMA false-alarm rate |"]
    lines.append("|" + " --- |" * (len(cases) + 2))
    for i, (label, c) in enumerate(cells.items()):
        rows = by_cell[label]
        lines.append(
            f"| {pct(c[key])} | "
            + " | ".join(reached(rows, case, i == 0 and case == cases[0]) for case in cases)
            + f" | {num(healthy(rows), 'detection_rate'):.2f} |"
        )

    # the deflection family reads the displacement sensors only: its rows in each cell
    columns = ("detection_rate_deflection", "location_error_deflection_m", "within_2_5m_deflection")
    first = next(iter(by_cell.values()))
    same = all(
        [r[k] for r in damaged(rows) for k in columns] == [r[k] for r in damaged(first) for k in columns]
        for rows in by_cell.values()
    )
    where = "every cell" if same else f"cell {next(iter(by_cell))}"
    noise = pct(passage_setup(cfg).simulation.displacement_noise_ratio)

    def row_of(case: str, key: str, fmt: Callable[[float], str], unit: str = "") -> str:
        values = [fmt(v) if math.isfinite(v := num(at(first, case, s), key)) else "-" for s in sevs]
        return values[0] + unit + " throughout" if len(set(values)) == 1 else " / ".join(values) + unit

    sev_text = " / ".join(f"{100 * s:g}" for s in sevs)
    table2 = [
        f"| deflection family ({noise} displacement noise, {where}) | "
        + " | ".join(f"{lengths[c]:g} m zone" for c in cases)
        + " |",
        "|" + " --- |" * (len(cases) + 1),
        f"| POD at {sev_text} % | "
        + " | ".join(row_of(c, columns[0], lambda v: f"{v:.2f}") for c in cases)
        + " |",
        "| pooled location error | "
        + " | ".join(row_of(c, columns[1], lambda v: f"{v:g}", " m") for c in cases)
        + " |",
        f"| single passages within {verdict.LOCATION_TOLERANCE_M:g} m | "
        + " | ".join(row_of(c, columns[2], lambda v: f"{100 * v:.0f}", " %") for c in cases)
        + " |",
    ]
    labels = list(cells)
    low, mid = labels[0], labels[1]
    auc = [num(at(by_cell[label], cases[0], 0.4), "auc") for label in (low, mid)]
    fa = [num(healthy(by_cell[label]), "detection_rate") for label in (low, mid)]
    robust = [num(r, "location_error_arima_robust_m") for rows in by_cell.values() for r in damaged(rows)]
    nonzero = sum(e > 0 for e in robust)
    right = [num(r, "zones_right_deflection") for rows in by_cell.values() for r in damaged(rows)]
    facts = [
        f"At {pct(cells[low][key])} accelerometer noise the ARIMA false-alarm rate is {fa[0]:.2f} against "
        f"{fa[1]:.2f} at {pct(cells[mid][key])}, and the AUC of the {lengths[cases[0]]:g} m zone at 40 % "
        f"at {x:g} m is {auc[0]:.2f} against {auc[1]:.2f}.",
        f"The robust ARIMA rule's location error is 0 in {len(robust) - nonzero} of {len(robust)} "
        "damaged states over all cells.",
        f"The deflection family's number of zones is right (one, within {verdict.LOCATION_TOLERANCE_M:g} m) "
        f"in {int(sum(right))} of {len(right)} damaged states over all cells (`zones_right_deflection`).",
    ]
    return "\n".join([*lines, "", *table2, "", *items(facts)])


def located(r: Mapping[str, str]) -> str:
    """A state's deflection location and its error ("-" for the healthy state)."""
    if r["case"] == HEALTHY:
        return "-"
    return f"{num(r, 'location_deflection_m'):.2f} m ({num(r, 'location_error_deflection_m'):g} m)"


# -- the measured campaign ------------------------------------------------------------------------


def campaign_block(study: Study) -> str:
    cfg = study.cfg()
    level = float(cfg["detection"]["threshold"]["level"])
    rows = study.rows()
    known = {case: int(cfg["observations"]["test"]) - k for case, _, k in CAMPAIGN_MONITOR}
    baseline = int(cfg["observations"]["baseline"])
    unknown = sum(k for _, _, k in CAMPAIGN_MONITOR)
    first_damaged = baseline + sum(known.values()) + CAMPAIGN_MONITOR[0][2]
    d1 = damaged(rows)[0]
    case = next(iter(cfg["damage"]["cases"]))
    centre = float(cfg["damage"]["cases"][case])
    where = "at midspan" if math.isclose(centre, passage_setup(cfg).bridge.span / 2) else f"at {centre:g} m"
    n_states = 1 + len(cfg["damage"]["cases"]) * len(cfg["damage"]["severities"])
    records = baseline + n_states * int(cfg["observations"]["test"])
    intro = [
        para(
            f"The smoke study's coarse bridge ({cfg['bridge']['n_elements']} elements, "
            f"{cfg['bridge']['n_modes']} modes), {len(cfg['sensors'])} sensors, {baseline} baseline and "
            f"{cfg['observations']['test']} test passages per state, {case}: {pct(float(d1['severity']))} "
            f"over {float(cfg['damage']['length']):g} m {where}."
        ),
        "",
        "```bash",
        "snakemake -j2 --configfile config/campaign.yaml      # the campaign, simulated",
        "python -m vbishm.measured.export results/campaign data/campaign \\",
        f"    --config config/campaign.yaml --monitor {MONITOR}  "
        f"# {records} CSV records + manifest.csv + config.yaml",
        "snakemake -j2 --configfile data/campaign/config.yaml  # the measured study",
        "```",
        "",
        para(
            "The export writes each passage as `records/<nnnn>.csv` (time, `acc_<x>` in m s-2, `disp_<x>` "
            "in mm, 17 significant digits) and lists it in `manifest.csv` in campaign order: "
            f"{baseline} healthy baseline, then {known['healthy']} healthy and {known[case]} {case} test "
            f"records kept as known states, then the other {CAMPAIGN_MONITOR[0][2]} healthy and "
            f"{CAMPAIGN_MONITOR[1][2]} {case} records as `unknown`, the damage appearing at order "
            f"{first_damaged}. The measured study's `summary.csv` and `monitoring.csv` say:"
        ),
        "",
    ]
    lines = [
        "| state (test records) | ARIMA rate / AUC | deflection rate / AUC | deflection location (error) |",
        "| --- | --- | --- | --- |",
    ]
    for r in rows:
        lines.append(
            f"| {verdict.state_name(r)} ({known[r['case']]}) | "
            f"{num(r, 'detection_rate'):.2f} / {num(r, 'auc'):.2f} "
            f"| {num(r, 'detection_rate_deflection'):.2f} / {num(r, 'auc_deflection'):.2f} | {located(r)} |"
        )
    charts = study.rows("monitoring.csv")
    expected = num(charts[0], "expected_by_noise")
    window = num(charts[0], "alarm_probability_per_window")
    arima = [c for c in charts if c["family"] == "arima"]
    defl = next(c for c in charts if c["family"] == "deflection")

    def first(c: Mapping[str, str], key: str) -> str:
        order = c[f"{key}_order"]
        if not order:
            return "none"
        return f"order {order}" + (", the first damaged record" if int(order) == first_damaged else "")

    xs = ", ".join(f"{num(c, 'sensor_x'):g}" for c in arima)
    lines += [
        "",
        f"| chart ({unknown} unknown records, level {level:g}) | exceedances (noise: {expected:g}) "
        "| first exceedance | alarm (3 of the last 5) |",
        "| --- | --- | --- | --- |",
        f"| ARIMA D^2 at {xs} m | {', '.join(c['exceedances'] for c in arima)} | "
        f"{and_list([first(c, 'first_exceedance') for c in arima])} | "
        f"{and_list([first(c, 'first_alarm') for c in arima])} |",
        f"| deflection family | {defl['exceedances']} (P from noise {sci(num(defl, 'noise_p_value'))}) | "
        f"{first(defl, 'first_exceedance')} | {first(defl, 'first_alarm')} |",
    ]
    alarm = defl["first_alarm_order"]
    after = int(alarm) - first_damaged if alarm else None
    said = (
        f"The deflection family flags "
        f"{pct(num(d1, 'detection_rate_deflection'))} of the damaged test records, locates the damage within "
        f"{num(d1, 'location_error_deflection_m'):g} m"
        + (
            f" and raises the alarm {after} records after the damage appears"
            if after is not None
            else ", no alarm"
        )
        + f"; the ARIMA features flag {pct(num(d1, 'detection_rate'))}. "
        "A healthy record exceeds the threshold "
        f"with probability {1 - level:.2g}, and the 3-of-5 rule raises a false alarm with probability "
        f"{sci(window)} per window for independent healthy records."
    )
    return "\n".join([*intro, *lines, "", para(said)])


# -- the weather ---------------------------------------------------------------------------------


def compensation_label(h) -> str:
    """The compensation, and the healthy reference's regimes where it found more than one."""
    regimes = num(h, "reference_regimes")  # NaN in a summary without the column: one
    return h["compensation"] + (f", {regimes:g} regimes" if regimes > 1 else "")


def weather_table(rows: Rows) -> list[str]:
    """Per state: the ARIMA family plain and compensated at the existence sensor, the deflection family."""
    h = healthy(rows)
    lines = [
        f"| state | ARIMA at {num(h, 'sensor_x'):g} m, plain: rate / AUC | "
        f"compensated ({compensation_label(h)}) | deflection: rate / AUC | deflection location (error) |",
        "| --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        lines.append(
            f"| {verdict.state_name(r)} | {num(r, 'detection_rate_uncompensated'):.2f} / "
            f"{num(r, 'auc_uncompensated'):.2f} | {num(r, 'detection_rate'):.2f} / {num(r, 'auc'):.2f} | "
            f"{num(r, 'detection_rate_deflection'):.2f} / {num(r, 'auc_deflection'):.2f} | {located(r)} |"
        )
    return lines


def weather_text(study: Study, rows: Rows, when: str) -> str:
    """The passages' temperatures and each family's false alarms, plain and compensated."""
    cfg, h = study.cfg(), healthy(rows)
    env = passage_setup(cfg).environment
    low = min(num(r, "temperature_low_c") for r in rows)
    high = max(num(r, "temperature_high_c") for r in rows)
    outside = max(int(num(r, "temperature_outside_baseline")) for r in rows)
    obs = cfg["observations"]
    return (
        f"{obs['baseline']} baseline and {obs['test']} test passages per state {when}, the test passages' "
        f"deck at {low:.1f} to {high:.1f} °C ({outside} outside the baseline's range), EI changing by "
        f"{env.stiffness.coefficient:+.1%} per °C. False alarms (healthy test passages flagged): ARIMA "
        f"{num(h, 'false_alarm_rate_uncompensated'):.2f} plain and {num(h, 'false_alarm_rate'):.2f} "
        f"compensated, deflection {num(h, 'false_alarm_rate_deflection'):.2f}."
    )


def weather_block(study: Study) -> str:
    """Each family's rates over a year of weather: the ARIMA family plain and compensated."""
    rows = study.rows()
    c = passage_setup(study.cfg()).environment.campaign
    when = f"at random times over {c.duration_days:g} days from {c.start}"
    return "\n".join([*weather_table(rows), "", para(weather_text(study, rows, when))])


def modal_block(study: Study) -> str:
    """The three families over a year of weather, plain and compensated: the modal plug-in's
    first frequency beside the ARIMA coefficients and the deflection."""
    rows, modal = study.rows(), study.rows("plugins/modal/summary.csv")
    h, hm = healthy(rows), healthy(modal)
    label = compensation_label(h)
    lines = [
        f"| state | ARIMA at {num(h, 'sensor_x'):g} m: plain / {label} | "
        f"modal f1 at {num(hm, 'sensor_x'):g} m: plain / {label} | "
        "modal, best sensor: AUC (x) | deflection: rate / AUC |",
        "| --- | --- | --- | --- | --- |",
    ]

    def rates(r: Mapping[str, str]) -> str:
        return f"{num(r, 'detection_rate_uncompensated'):.2f} / {num(r, 'detection_rate'):.2f}"

    for r, m in zip(rows, modal, strict=True):
        lines.append(
            f"| {verdict.state_name(r)} | {rates(r)} | {rates(m)} | "
            f"{num(m, 'best_auc'):.2f} ({num(m, 'best_auc_sensor_x'):g} m) | "
            f"{num(r, 'detection_rate_deflection'):.2f} / {num(r, 'auc_deflection'):.2f} |"
        )
    cfg = study.cfg()
    text = (
        f"Detection rates (the share of a state's {cfg['observations']['test']} test passages above "
        f"the threshold at level {cfg['detection']['threshold']['level']:g}), each family plain and "
        f"with its distances compensated by {label} on the measured deck temperature. False alarms "
        f"(healthy test passages flagged): ARIMA {num(h, 'false_alarm_rate_uncompensated'):.2f} plain "
        f"and {num(h, 'false_alarm_rate'):.2f} compensated, modal "
        f"{num(hm, 'false_alarm_rate_uncompensated'):.2f} and {num(hm, 'false_alarm_rate'):.2f}, "
        f"deflection {num(h, 'false_alarm_rate_deflection'):.2f}. Every record runs "
        f"{cfg['simulation']['free_vibration']:g} s past the truck's exit."
    )
    return "\n".join([*lines, "", para(text)])


def driveby_study_block(study: Study) -> str:
    """Direct against indirect: each state's rate / AUC, the bridge's two families and the truck's three."""
    rows, truck = study.rows(), study.rows("plugins/driveby/summary.csv")
    seed, wheel = study.rows("plugins/truck_arima/summary.csv"), study.rows("plugins/wheel/summary.csv")
    h = healthy(rows)
    lines = [
        f"| state | deflection: rate / AUC, location | ARIMA at {num(h, 'sensor_x'):g} m: rate / AUC "
        "| drive-by first frequency: rate / AUC | ARIMA on the truck's body: rate / AUC "
        "| under the truck's wheel: rate / AUC, station |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r, t, a, w in zip(rows, truck, seed, wheel, strict=True):
        lines.append(
            f"| {verdict.state_name(r)} | {rate_auc(r, '_deflection')}, "
            f"{placed(r, 'location_deflection_m', '_deflection', 2)} | {rate_auc(r)} | {rate_auc(t)} "
            f"| {rate_auc(a)} | {rate_auc(w)}, {placed(w, 'location_arima_robust_m', '', 1)} |"
        )
    cfg = study.cfg()
    text = (
        f"`config/driveby.yaml`: the default bridge, damage and passages ({cfg['observations']['test']} "
        f"test passages a state) at {cfg['vehicle']['speed']:g} m/s over class "
        f"{cfg['roughness']['iso_class']} roads, a road each; false alarms: deflection "
        f"{num(h, 'false_alarm_rate_deflection'):.2f}, ARIMA {num(h, 'false_alarm_rate'):.2f}, drive-by "
        f"{num(healthy(truck), 'false_alarm_rate'):.2f}, ARIMA on the truck "
        f"{num(healthy(seed), 'false_alarm_rate'):.2f}, under the wheel "
        f"{num(healthy(wheel), 'false_alarm_rate'):.2f}."
    )
    return "\n".join([*lines, "", para(text)])


def driveby_map_block(study: Study) -> str:
    """The drive-by map: each family's rate / AUC over the truck's speed and the road's class, at
    the smallest and the largest severity, and the cells where each family still sees the zone."""
    cfg = study.cfg()
    cells = grid_cells(cfg)
    sevs = [float(x) for x in cfg["damage"]["severities"]]
    (case,) = cfg["damage"]["cases"]
    first = study.rows(f"cells/{next(iter(cells))}/summary.csv")
    families = {
        "deflection": ("", "_deflection"),
        f"ARIMA at {num(healthy(first), 'sensor_x'):g} m": ("", ""),
        "drive-by first frequency": ("plugins/driveby/", ""),
        "ARIMA on the truck's body": ("plugins/truck_arima/", ""),
        "under the truck's wheel": ("plugins/wheel/", ""),
    }
    iso = {2.5: "A", 3.5: "B"}

    def cell_name(c: Mapping[str, float]) -> str:
        return f"{c['vehicle.speed']:g} m/s, class {iso.get(c['roughness.k'], c['roughness.k'])}"

    lines = [
        "| speed, road | " + " | ".join(families) + " |",
        "|" + " --- |" * (len(families) + 1),
    ]
    sees: dict[str, list[str]] = {name: [] for name in families}
    false_alarms: list[float] = []
    for label, c in cells.items():
        out = []
        for name, (folder, suffix) in families.items():
            rows = study.rows(f"cells/{label}/{folder}summary.csv")
            lo, hi = at(rows, case, sevs[0]), at(rows, case, sevs[-1])
            false_alarms.append(num(healthy(rows), "detection_rate" + suffix))
            out.append(f"{rate_auc(lo, suffix)}; {rate_auc(hi, suffix)}")
            if num(hi, "auc" + suffix) >= 0.9:
                sees[name].append(cell_name(c))
        lines.append(f"| {cell_name(c)} | " + " | ".join(out) + " |")
    said = "; ".join(
        f"{name}: " + ("every cell" if len(v) == len(cells) else ", ".join(v) or "none")
        for name, v in sees.items()
    )
    text = (
        f"`config/driveby_map.yaml`: config/driveby.yaml's bridge, truck and families over "
        f"{len(cells)} cells, its zone {case} at {pct(sevs[0])} and {pct(sevs[-1])} (each entry: rate / AUC "
        f"at the smaller; at the larger), {cfg['observations']['test']} test passages a state. Where "
        f"a family's AUC at {pct(sevs[-1])} is at least 0.9: {said}. False alarms (healthy test "
        f"passages flagged) {min(false_alarms):.2f} to {max(false_alarms):.2f} over every family and cell."
    )
    return "\n".join([*lines, "", para(text)])


def rate_auc(row: dict, family: str = "") -> str:
    """A state's detection rate and AUC, ``0.70 / 1.00`` (a family's columns by their suffix)."""
    return f"{num(row, 'detection_rate' + family):.2f} / {num(row, 'auc' + family):.2f}"


def placed(row: dict, column: str, family: str, digits: int) -> str:
    """Where a family puts a state it detects (rate at least 0.5), in m; ``-`` where it does not."""
    return f"{num(row, column):.{digits}f} m" if num(row, "detection_rate" + family) >= 0.5 else "-"


def strain_zone(row: dict) -> str:
    """The strain family's zone: ``25.25 m [24.62, 25.88], s 0.199 [0.198, 0.200]``; ``-`` for none,
    ``not placed [1.12, 48.88], s [0.115, 0.848]`` for a zone between gauges the interval spans,
    and ``no one zone explains it`` where the best zone's residual is beyond the noise's."""
    if num(row, "located_established") != 1:
        return "-"
    low, high = num(row, "located_low_m"), num(row, "located_high_m")
    if math.isnan(low):
        return "no one zone explains it"
    s_low, s_high = num(row, "located_severity_low"), num(row, "located_severity_high")
    if math.isnan(num(row, "located_m")):
        return f"not placed [{low:.2f}, {high:.2f}], s [{s_low:.3f}, {s_high:.3f}]"
    centre = f"{num(row, 'located_m'):.2f} m [{low:.2f}, {high:.2f}]"
    return f"{centre}, s {num(row, 'located_severity'):.3f} [{s_low:.3f}, {s_high:.3f}]"


def strain_two_spans_block(study: Study) -> str:
    """The strain family on two spans: each state's rate / AUC and its zone, or why it has none."""
    cfg, gauges = study.cfg(), study.rows("plugins/strain/summary.csv")
    level = pct(float(cfg["detection"].get("zones", {}).get("confidence", 0.95)))
    lines = [
        f"| state (true) | strain: rate / AUC | strain's zone [{level} interval], severity [interval] |",
        "| --- | --- | --- |",
    ]
    for g in gauges:
        if g["case"] == HEALTHY:
            truth = "-"
        else:
            where = cfg["damage"]["cases"][g["case"]]
            truth = f"support {where['support']}" if isinstance(where, dict) else f"{float(where):g} m"
        lines.append(f"| {verdict.state_name(g)} ({truth}) | {rate_auc(g)} | {strain_zone(g)} |")
    gauge_x = ", ".join(f"{x:g}" for x in cfg["sensors"])
    text = (
        f"`config/continuous.yaml`: two spans over one pier, a strain gauge at every sensor ({gauge_x} m), "
        f"{cfg['simulation']['strain_gauge_depth']:g} m below the neutral axis."
    )
    return "\n".join([*lines, "", para(text)])


def strain_study_block(study: Study) -> str:
    """Strain gauges beside displacement sensors: each state's rate / AUC and where each family puts it."""
    rows, gauges = study.rows(), study.rows("plugins/strain/summary.csv")
    h = healthy(rows)
    cfg = study.cfg()
    level = pct(float(cfg["detection"].get("zones", {}).get("confidence", 0.95)))
    lines = [
        f"| state | deflection: rate / AUC, location | strain: rate / AUC "
        f"| strain's zone [{level} interval], severity [interval] | ARIMA: rate / AUC |",
        "| --- | --- | --- | --- | --- |",
    ]
    for r, g in zip(rows, gauges, strict=True):
        lines.append(
            f"| {verdict.state_name(r)} | {rate_auc(r, '_deflection')}, "
            f"{placed(r, 'location_deflection_m', '_deflection', 2)} | {rate_auc(g)} | {strain_zone(g)} "
            f"| {rate_auc(r)} |"
        )
    gauge_x = ", ".join(f"{x:g}" for x in cfg["sensors"])
    text = (
        f"`config/strain.yaml`: the default study with a strain gauge at every sensor ({gauge_x} m), "
        f"{cfg['simulation']['strain_gauge_depth']:g} m below the neutral axis; false alarms: deflection "
        f"{num(h, 'false_alarm_rate_deflection'):.2f}, strain "
        f"{num(healthy(gauges), 'false_alarm_rate'):.2f}, ARIMA {num(h, 'false_alarm_rate'):.2f}."
    )
    return "\n".join([*lines, "", para(text)])


LOGGER_DAYS = (
    ("healthy_baseline", "healthy", "baseline"),
    ("healthy_test", "healthy", "test"),
    ("D1-0.4_test", "D1/0.4", "test"),
    ("D1-0.6_test", "unknown", "test"),
)
"""docs/measured.md's logger files and how each is split: file, state, role."""


def logger_commands() -> list[str]:
    """The worked example's commands, as docs/measured.md gives them (tests/test_readme.py runs them)."""
    states = ("healthy", "D1/0.4", "D1/0.6")  # the unknown file's state, as the export names it
    out = [
        "snakemake -j2 --configfile config/strain.yaml",
        "python -m vbishm.measured.logger_export results/strain data/logger --config config/strain.yaml "
        f"--states {' '.join(states)}",
    ]
    for name, state, role in LOGGER_DAYS:
        out.append(
            f"python -m vbishm.measured.split data/logger/config.yaml data/logger/logger/{name}.csv "
            f"--state {state} --role {role} --out data/logger/crossings"
        )
    return [*out, "snakemake -j2 --configfile data/logger/config.yaml"]


def logger_block(study: Study) -> str:
    """A logger's continuous files split into crossings and monitored (docs/measured.md)."""
    rows, gauges = study.rows(), study.rows("plugins/strain/summary.csv")
    charts = [study.rows("monitoring.csv"), study.rows("plugins/strain/monitoring.csv")]
    lines = ["```bash", *logger_commands(), "```", ""]
    lines += [
        "| state (test crossings) | ARIMA rate / AUC | strain: rate / AUC | strain's zone [interval], "
        "severity [interval] |",
        "| --- | --- | --- | --- |",
    ]
    for r, g in zip(rows, gauges, strict=True):
        lines.append(
            f"| {verdict.state_name(r)} ({int(num(r, 'n_valid'))}) | {num(r, 'detection_rate'):.2f} / "
            f"{num(r, 'auc'):.2f} | {num(g, 'detection_rate'):.2f} / {num(g, 'auc'):.2f} | {strain_zone(g)} |"
        )
    from scipy.stats import binom

    nominal = 1.0 - float(study.cfg()["detection"]["threshold"]["level"])

    def chance(r: Mapping[str, str]) -> str:
        n = int(num(r, "n_valid"))
        k = round(num(r, "false_alarm_rate") * n)
        return f"{k} of {n} (P = {binom.sf(k - 1, n, nominal):.2f} of as many or more)"

    lines += [
        "",
        f"False alarms of the healthy test crossings at the threshold's nominal {pct(nominal)}: ARIMA "
        f"{chance(healthy(rows))}, strain {chance(healthy(gauges))}.",
        "",
        "| sensor (unknown crossings) | ARIMA D^2: exceedances (noise), verdict "
        "| strain D^2: exceedances (noise), verdict |",
        "| --- | --- | --- |",
    ]
    for a, g in zip(*charts, strict=True):
        cells = [
            f"{int(num(c, 'exceedances'))} ({num(c, 'expected_by_noise'):.2f}), {c['verdict']}"
            for c in (a, g)
        ]
        lines.append(f"| {num(a, 'sensor_x'):g} m ({int(num(a, 'records'))}) | {cells[0]} | {cells[1]} |")
    return "\n".join(lines)


def events_block(study: Study) -> str:
    """Crossings in a day's record, from ``benchmarks/run.py --only events``."""
    day, each, known = benchmark_rows("events")
    text = (
        f"A day's record ({day['hours']:g} h at {day['rate_hz']:g} Hz on {day['gauges']} gauges, "
        f"{day['samples'] / 1e6:.0f} M samples): {day['crossings']} simulated crossings "
        f"of three classes at 8-20 m/s, {day['crossings_found']} found in {day['events']} events, in "
        f"{day['wall_s']:.2f} s beside numpy's median of the same channels' "
        f"{day['reference_median_s']:.2f} s "
        f"(target {day['target']}: {day['status']}). Each crossing's speed, entry and axles: "
        f"{each['ms_per_crossing'] / 1e3:.2f} s a crossing ({each['day_s'] / 60:.0f} min for the day); over "
        f"{each['identified']} of them: speeds within {100 * each['speed_error_max']:.1f} %, "
        f"entries within 0.1 s for {100 * each['entry_within_0_1_s']:.0f} % "
        f"({each['entry_error_max_s']:.2f} s "
        f"at worst), axle counts right for {100 * each['axles_right']:.0f} % (target: {each['status']}). "
        f"With the fleet's {known['classes']} classes known (each class's axles fitted, "
        f"`vbishm.measured.crossings.axle_classes`): {known['ms_per_crossing'] / 1e3:.2f} s a crossing, "
        f"speeds within {100 * known['speed_error_max']:.1f} %, entries within 0.1 s for "
        f"{100 * known['entry_within_0_1_s']:.0f} % ({known['entry_error_max_s']:.2f} s at worst), axle "
        f"counts right for {100 * known['axles_right']:.0f} % (target: {known['status']})."
    )
    return para(text)


def plugins_block(study: Study) -> str:
    """A plug-in's per-passage cost beyond its function, from ``benchmarks/run.py --only plugins``."""
    stage, contract = benchmark_rows("plugins")
    text = (
        "The modal family on a default passage with 10 s of free vibration: its function "
        f"{stage['direct_ms']:.1f} ms; the plug-in stage's whole per-passage work "
        f"{stage['stage_ms']:.1f} ms, {stage['overhead_ms']:.1f} ms over the call (target "
        f"{stage['target']}: {stage['status']}), of which the passage file's checked read is "
        f"{stage['passage_read_ms']:.1f} ms and the feature file's write {stage['feature_write_ms']:.1f} ms, "
        "what every stage pays for its files: the ARIMA stage's own file work on the same passage (its "
        f"read and its feature file) is {stage['arima_stage_files_ms']:.1f} ms. The netCDF-4 library's own "
        f"floor of that work (the passage opened and read, one plain file written) is "
        f"{stage['netcdf_floor_ms']:.1f} ms, and the stage's overhead beyond it "
        f"{stage['overhead_less_netcdf_floor_ms']:.1f} ms. The contract's own share "
        f"(the records made, the answer checked) {1e3 * contract['overhead_ms']:.0f} µs "
        f"({contract['status']}). The ARIMA stage's fits of the same passage: {stage['arima_fit_ms']:.0f} ms."
    )
    return para(text)


def seasons_block(study: Study) -> str:
    """A monitored year: the states' rates, then the control chart against the damage's day."""
    cfg, rows = study.cfg(), study.rows()
    c = passage_setup(cfg).environment.campaign
    when = (
        f"({c.passages_per_day:g} a day: the baseline over the first {c.baseline_days:g} days from "
        f"{c.start}, the test passages after it)"
    )
    chart = study.rows("monitoring.csv")
    onset = cfg["monitoring"]["onset"]
    arima = [r for r in chart if r["family"] == "arima"]
    defl = next(r for r in chart if r["family"] == "deflection")

    def delay(r: Mapping[str, str]) -> str:
        d = int(r["alarm_delay"])
        return "no alarm" if d < 0 else f"{d} passage{'s' * (d != 1)}"

    at = num(healthy(rows), "sensor_x")
    main = next(r for r in arima if math.isclose(num(r, "sensor_x"), at))
    after = [r for r in arima if int(r["alarm_delay"]) >= 0]
    before = [r for r in arima if int(r["alarms_before_onset"]) > 0]
    names = [f"{num(r, 'sensor_x'):g}" for r in before]
    xs = (", ".join(names[:-1]) + " and " + names[-1] if len(names) > 1 else "".join(names)) + " m"
    text = (
        f"The control chart follows the {int(defl['records'])} test passages in time order, "
        f"{onset['state']} from day {onset['day']:g} (passage {defl['onset_record']}). The deflection "
        f"family's alarm: {delay(defl)} after the damage, {defl['alarms_before_onset']} alarm records "
        f"before it. The compensated ARIMA chart at {at:g} m: {delay(main)} after the damage, "
        f"{main['alarms_before_onset']} alarm records before it; over all {len(arima)} sensors an alarm "
        f"after the damage at {len(after)}, and alarm records before it at {len(before)}"
        + (f" ({xs}: {sum(int(r['alarms_before_onset']) for r in before)} in all)" if before else "")
        + "."
    )
    return "\n".join([*weather_table(rows), "", para(weather_text(study, rows, when)), "", para(text)])


# -- real traffic --------------------------------------------------------------------------------

TRAFFIC_COMMAND = (
    "snakemake -j2 --configfile config/traffic.yaml --config study=traffic-unconditioned "
    '"features={deflection: {conditioning: none}}"'
)
"""The unconditioned run beside config/traffic.yaml (its Study's overrides, as ``--config``)."""


def traffic_block(study: Study) -> str:
    """Per state: the ARIMA family, and the deflection family conditioned and not; then per class."""
    rows = study.rows()
    plain = STUDIES["traffic-unconditioned"].rows()
    h = healthy(rows)

    def within(r: Mapping[str, str], key: str = "within_2_5m_deflection") -> str:
        return "-" if r["case"] == HEALTHY else pct(num(r, key))

    def located(r: Mapping[str, str]) -> str:
        if r["case"] == HEALTHY:
            return "-"
        if not math.isfinite(num(r, "location_deflection_m")):
            return "not located"
        return f"{num(r, 'location_deflection_m'):g} m ({num(r, 'location_error_deflection_m'):g} m)"

    def twin(r: Mapping[str, str], of: Rows = plain) -> Mapping[str, str]:
        return next(x for x in of if x["case"] == r["case"] and x["severity"] == r["severity"])

    lines = [
        f"| state | ARIMA at {num(h, 'sensor_x'):g} m: rate / AUC | deflection conditioned: rate / AUC / "
        "passages within 2.5 m | conditioned location (error) | unconditioned: rate / AUC / within 2.5 m |",
        "| --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        p = twin(r)
        lines.append(
            f"| {verdict.state_name(r)} | {num(r, 'detection_rate'):.2f} / {num(r, 'auc'):.2f} | "
            f"{num(r, 'detection_rate_deflection'):.2f} / {num(r, 'auc_deflection'):.2f} / {within(r)} | "
            f"{located(r)} | "
            f"{num(p, 'detection_rate_deflection'):.2f} / {num(p, 'auc_deflection'):.2f} / {within(p)} |"
        )
    damaged = [r for r in rows if r["case"] != HEALTHY]
    states = " / ".join(["false alarms", *(verdict.state_name(r) for r in damaged)])
    per_class = [
        f"| class: test passages per state | ARIMA: {states} | deflection conditioned: {states} | "
        f"within 2.5 m: {' / '.join(r['case'] for r in damaged)} | unconditioned: {states} |",
        "| --- | --- | --- | --- | --- |",
    ]

    def rates(of: Rows, key: str) -> str:
        return " / ".join(f"{num(twin(r, of), key):.2f}" for r in [h, *damaged])

    counts = dict(part.rsplit(" ", 1) for part in h["vehicle_classes"].split("; "))
    for c, n in counts.items():
        near = " / ".join(within(r, f"within_2_5m_deflection_{c}") for r in damaged)
        per_class.append(
            f"| {c}: {n} | {rates(rows, f'detection_rate_{c}')} | "
            f"{rates(rows, f'detection_rate_deflection_{c}')} | "
            f"{near} | {rates(plain, f'detection_rate_deflection_{c}')} |"
        )
    cfg = study.cfg()
    fleet = passage_setup(cfg).traffic
    classes = ", ".join(f"{c.name} {pct(c.share)}" for c in fleet.classes)
    spec = cfg["features"]["deflection"]
    obs = cfg["observations"]
    text = (
        f"{obs['baseline']} baseline and {obs['test']} test passages per state, each a vehicle of the fleet "
        f"({classes}) at "
        f"{fleet.speed.lower:g}-{fleet.speed.upper:g} m/s, weighed in motion with "
        f"{pct(spec['axle_load_error'])} per axle and its speed measured with {pct(spec['speed_error'])}"
        + (
            f"; at {fleet.flow.following:g} heavy vehicles an hour behind and {fleet.flow.opposing:g} in the "
            f"other lane, {h['several_vehicles']} of each state's {obs['test']} test passages shared the "
            "bridge with another truck (conditioning fits every vehicle weighed)"
            if fleet.flow.any
            else ""
        )
        + ". "
        f"False alarms (healthy test passages flagged): ARIMA {num(h, 'false_alarm_rate'):.2f}, deflection "
        f"{num(h, 'false_alarm_rate_deflection'):.2f} conditioned and "
        f"{num(healthy(plain), 'false_alarm_rate_deflection'):.2f} unconditioned. Per class (the "
        "healthy state's rate is its false alarms):"
    )
    return "\n".join([*lines, "", para(text), "", *per_class])


# -- the location benchmark ----------------------------------------------------------------------

BENCHMARKS = REPO / "docs" / "benchmarks"
"""Rows of ``benchmarks/results/latest.json`` kept for the README, one JSON file per section."""


def benchmark_rows(section: str) -> list[dict]:
    import json

    return json.loads((BENCHMARKS / f"{section}.json").read_text())


def location_block(study: Study) -> str:
    """What the deflection family needs, from ``benchmarks/run.py --only location``."""
    rows = {r["case"]: r for r in benchmark_rows("location")}

    def of(variant: str, what: str) -> dict:
        return rows[f"{variant}: {what}"]

    shipped = [c.split(": ", 1)[1] for c in rows if c.startswith("default study: D")]
    unshipped = [
        c.split(": ", 1)[1]
        for c in rows
        if c.startswith("default study: ") and c.split(": ", 1)[1][0].isdigit()
    ]
    noisy = "5 % displacement noise"
    strong = [of(noisy, c) for c in shipped if "40 %" in c]
    weak = max((of(noisy, c) for c in shipped if "20 %" in c), key=lambda r: r["pooled_error_m"])
    weak_name = next(c for c in shipped if of(noisy, c) is weak)
    accel = [of("double-integrated accelerations", c) for c in shipped + unshipped]
    new = [of("default study", c) for c in unshipped]
    cost = of("default study", "deflection cost per passage (feature + its share of the fit)")["ms"]
    detected = max(r["detection_rate"] for r in accel)
    accel_errors = [r["pooled_error_m"] for r in accel]
    text = (
        f"**What it needs.** Displacement sensors. At the accelerometers' 5 % noise on the "
        "displacement records the pooled locations stay within "
        f"{max(r['pooled_error_m'] for r in strong):g} m "
        f"at 40 % but {weak_name} is placed {weak['pooled_error_m']:g} m off and the false-alarm rate is "
        f"{of(noisy, 'false alarms')['rate']:g}; from double-integrated accelerations (5 % noise) "
        + (
            "nothing is detected or located"
            if detected == 0 and not any(math.isfinite(e) for e in accel_errors)
            else f"the detection rate is at most {detected:g}"
        )
        + ": double integration turns the noise into a displacement error "
        "larger than the damage's signal. `python benchmarks/run.py --only location` prints these, "
        "for damage positions and lengths beyond the shipped cases too "
        f"({'; '.join(c.replace(', ', ' x ', 1) for c in unshipped)}: "
        f"pooled error {span([r['pooled_error_m'] for r in new], 2, ' m')}, "
        f"{span([100 * r['within_2.5m'] for r in new], 0, ' %')} of single passages within "
        f"{verdict.LOCATION_TOLERANCE_M:g} m at the default settings), at {cost:.1f} ms per passage."
    )
    return para(text)


def zones_block(study: Study) -> str:
    """Several zones, from ``benchmarks/run.py --only zones``: one row per state, then the rates."""
    rows = benchmark_rows("zones")
    states = [r for r in rows if "right_seeds" in r]
    lines = [
        "| state | right in (of seeds) | zones found, seed by seed | largest error | 95 % centre interval, "
        "median half-width | the data's bound: centre sd; extent sd; the target's best chance | target |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in states:
        error = "-" if not math.isfinite(r["max_error_m"]) else f"{r['max_error_m']:g} m"
        width = r.get("median_half_width_m", math.nan)
        width = "-" if not math.isfinite(width) else f"+-{width:.2g} m"
        bound = "-"
        if "bound_sd_m" in r:
            sd = " / ".join(f"{v:.2g}" for v in r["bound_sd_m"])
            extent = " / ".join(f"{100 * v:.2g}" for v in r["bound_extent_sd"])
            bound = f"{sd} m; {extent} %; {r['bound_within']:.2f}"
        lines.append(
            f"| {r['case']} | {r['right_seeds']} of {r['seeds']} | {r['zones_found']} | {error} | {width} | "
            f"{bound} | {r['target']}: {r['status']} |"
        )
    by = {r["case"]: r for r in rows}
    healthy = by["healthy states given a zone"]
    second = by["one-zone states given a second zone"]
    cover = by["95 % centre intervals covering the true centre (found zones)"]
    cost = by["deflection family's fit per state, zones and intervals included"]
    text = (
        f"Healthy states given a zone: {healthy['rate']:.2g} ({healthy['status']}); one-zone states given "
        f"a second zone: {second['rate']:.2g} against the stated {zones_rate():g} ({second['status']}); 95 % "
        f"centre intervals covering the true centre: {cover['coverage']:.2f} of {cover['zones']} zones found "
        f"({cover['status']}); the family's fit per state, zones and intervals included: {cost['s']:.2f} s "
        f"({cost['status']})."
    )
    label = ", sensors also at 2.5 and 47.5 m"
    if f"healthy states given a zone{label}" in by:
        healthy = by[f"healthy states given a zone{label}"]
        second = by[f"one-zone states given a second zone{label}"]
        text += (
            f" With sensors also at 2.5 and 47.5 m: healthy states given a zone {healthy['rate']:.2g} "
            f"({healthy['status']}), one-zone states given a second zone {second['rate']:.2g} "
            f"({second['status']})."
        )
    text += " " + noise_free_text(rows)
    return "\n".join([*lines, "", para(text)])


def noise_free_text(rows: list[dict]) -> str:
    """The noise-free passages' rows (``zones.noise_free_rows``): what the dynamics alone do."""
    shown = [r for r in rows if r["case"].startswith("noise-free passage at ")]
    by_speed: dict[str, list[str]] = {}
    for r in shown:
        speed, case = r["case"].removeprefix("noise-free passage at ").split(": ")
        found = " / ".join(
            f"{c:g} m ({e:.2f})" for c, e in zip(r["centres_m"], r["extent_ratio"], strict=True)
        )
        by_speed.setdefault(speed, []).append(f"{case} placed at {found}")
    said = "; ".join(f"at {speed}: {', '.join(cases)}" for speed, cases in by_speed.items())
    return (
        "Noise-free passages on a smooth road at nominal speed and mass, the low-pass's band the same "
        "in cycles per metre (`noise-free` rows; each zone where it is placed, its extent over the true "
        f"one in brackets): {said}. Near a support the deck's dynamics inside the low-pass's band move "
        "a lone zone by a grid step or two and its extent with it, which the slower, nearly "
        "quasi-static passage does not. A pair centred on sensors lands a step towards midspan with "
        "smaller extents at either speed, and the same pair half a metre off the sensors does not, "
        "nor does it in closed-form static records before the low-pass: the short-zone "
        "template's misfit where a zone straddles the kink of a sensor's influence line, which the "
        "low-pass turns into a step. Beside the noise's scatter there (the bound's metre, a sixth of "
        "the extent) both are small."
    )


def false_alarms_block(study: Study) -> str:
    """The ARIMA family's false alarms on healthy passages, from ``benchmarks/run.py --only false_alarms``."""
    rows = benchmark_rows("false_alarms")
    head, rates = rows[0], rows[1:]
    lines = [
        "| coefficients | baseline passages | threshold | false-alarm rate (sd over splits) | "
        "baselines not normal (Mardia) | target |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in rates:
        name, setting = r["case"].split(": ", 1)
        n, method = setting.split(" baseline passages, threshold ")
        lines.append(
            f"| {name} | {n} | {method} | {100 * r['rate']:.1f} % ({100 * r['split_sd']:.1f} %) | "
            f"{100 * r['references_not_normal']:.0f} % | "
            f"{r['target']}: {r['status']} |"
        )
    text = (
        f"{head['case'][0].upper()}{head['case'][1:]}, {head['passages']:,} converged fits: excess kurtosis "
        f"{' / '.join(f'{k:g}' for k in head['excess_kurtosis'])} and skewness "
        f"{' / '.join(f'{k:g}' for k in head['skewness'])} of its AR and MA coefficients "
        "(0 for a normal law)."
    )
    return "\n".join([para(text), "", *lines])


def coverage_block(study: Study) -> str:
    """The zones' intervals end to end, from ``benchmarks/run.py --only coverage``."""
    rows = {r["case"]: r for r in benchmark_rows("coverage")}
    sets = [c.split(": 95 %")[0] for c in rows if c.endswith("centre intervals holding the truth")]
    sets = [c for c in sets if not c.endswith("%")]
    lines = [
        "| studies | centres held | extents held | extents at 20 / 40 / 60 % | target 0.90-0.98 |",
        "| --- | --- | --- | --- | --- |",
    ]
    for name in sets:
        centre = rows[f"{name}: 95 % centre intervals holding the truth"]
        extent = rows[f"{name}: 95 % extent intervals holding the truth"]
        by = [
            rows.get(f"{name}, {s}: 95 % extent intervals holding the truth") for s in ("20%", "40%", "60%")
        ]
        severities = " / ".join(f"{r['coverage']:.2f}" for r in by) if all(by) else "-"
        lines.append(
            f"| {name} ({centre['studies']} studies) | {centre['coverage']:.2f} | {extent['coverage']:.2f} | "
            f"{severities} | {centre['status']} / {extent['status']} |"
        )
    own = rows["the template's own error, noise-free passages (RMS of the extent)"]
    cost = rows["one simulated study, 30 passages and its fit"]
    text = (
        "Each study: the default physics with one 1 m zone, its centre (4-46 m), severity and speed "
        "(7.5-15 m/s) drawn, on a road of its own, 20 baseline and 10 test passages, fitted as the "
        "workflow does (`vbishm.detection.deflection.coverage`; coverage among the studies that "
        "report the one zone). "
        f"Noise-free passages under the calibration draws put the template's own error at "
        f"{own['relative']:.3f} RMS of the extent ({own['draws']} draws; its centre "
        f"{own['centre_rms_m']:.2f} m RMS, within the grid's floor). A study costs {cost['s']:.1f} s."
    )
    return "\n".join([*lines, "", para(text)])


def zones_rate() -> float:
    from vbishm.detection.deflection.zone_settings import FALSE_ZONE_RATE

    return FALSE_ZONE_RATE


BLOCKS: dict[str, tuple[str, Callable[[Study], str]]] = {
    "default": ("default", default_block),
    "multiple": ("multiple", multiple_block),
    "two_spans": ("continuous", two_spans_block),
    "continuous": ("continuous", continuous_block),
    "driveby": ("default", driveby_block),
    "driveby_study": ("driveby", driveby_study_block),
    "driveby_map": ("driveby_map", driveby_map_block),
    "strain_study": ("strain", strain_study_block),
    "strain_two_spans": ("continuous", strain_two_spans_block),
    "logger": ("strain-logger", logger_block),
    "events": ("default", events_block),
    "location": ("default", location_block),
    "zones": ("default", zones_block),
    "paper": ("paper", paper_block),
    "detectability": ("detectability", detectability_block),
    "campaign": ("campaign-measured", campaign_block),
    "weather": ("weather", weather_block),
    "modal": ("modal", modal_block),
    "plugins": ("default", plugins_block),
    "seasons": ("seasons", seasons_block),
    "traffic": ("traffic", traffic_block),
    "false_alarms": ("default", false_alarms_block),
    "coverage": ("default", coverage_block),
}
"""Each generated block of the README: the study it reads, and what writes it."""


def block(name: str) -> str:
    study, write = BLOCKS[name]
    return write(STUDIES[study])


BENCHMARK_BLOCKS = (
    "location", "zones", "false_alarms", "coverage", "plugins", "continuous", "driveby", "events",
)  # fmt: skip
"""The blocks written from a benchmark's kept rows rather than a study's summaries."""


def markers(name: str) -> tuple[str, str]:
    source = (
        f"docs/benchmarks/{name}.json" if name in BENCHMARK_BLOCKS else f"docs/summaries/{BLOCKS[name][0]}/"
    )
    return (
        f"<!-- findings:{name} (generated by docs/findings.py from {source}) -->",
        f"<!-- /findings:{name} -->",
    )


def page_of(name: str) -> Path:
    """The page that carries block ``name``."""
    start, _ = markers(name)
    pages = [p for p in PAGES if start in p.read_text()]
    if len(pages) != 1:
        raise SystemExit(f"block {name} is on {len(pages)} pages ({[p.name for p in pages]}), not one")
    return pages[0]


def rewrite(text: str, names: Sequence[str] | None = None) -> str:
    """``text`` with its blocks (``names``: those whose start marker it holds) generated afresh."""
    for name in names if names is not None else [n for n in BLOCKS if markers(n)[0] in text]:
        start, end = markers(name)
        if start not in text or end not in text:
            raise SystemExit(f"the page has no block {start} ... {end}")
        head, rest = text.split(start, 1)
        _, tail = rest.split(end, 1)
        text = f"{head}{start}\n{block(name)}\n{end}{tail}"
    return text


def copy(study: Study) -> None:
    """Keep a fresh run's summaries (their provenance is in the sidecars, left out here)."""
    for file in study.files:
        source = REPO / "results" / study.name / file
        lines = source.read_text().splitlines(keepends=True)
        target = SHIPPED / study.name / file
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text("".join(lines))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true")
    parser.add_argument(
        "--copy-benchmark", metavar="SECTION", help="keep benchmarks/results/latest.json's rows first"
    )
    parser.add_argument(
        "--copy", metavar="STUDY", choices=list(STUDIES), help="keep results/STUDY/'s files first"
    )
    args = parser.parse_args()
    if args.copy:
        copy(STUDIES[args.copy])
    if args.copy_benchmark:
        import json

        latest = json.loads((REPO / "benchmarks" / "results" / "latest.json").read_text())
        rows = [r for r in latest["rows"] if r["section"] == args.copy_benchmark]
        if not rows:
            raise SystemExit(f"benchmarks/results/latest.json has no {args.copy_benchmark} rows")
        BENCHMARKS.mkdir(exist_ok=True)
        (BENCHMARKS / f"{args.copy_benchmark}.json").write_text(json.dumps(rows, indent=1) + "\n")
    drift = False
    for page in {page_of(name) for name in BLOCKS}:
        text = page.read_text()
        new = rewrite(text)
        drift |= new != text
        if not args.check:
            page.write_text(new)
    if args.check:
        sys.exit(1 if drift else 0)


if __name__ == "__main__":
    main()
