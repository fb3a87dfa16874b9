"""The report's first screen: the verdict in words, the summary table, the figures, what was studied.

Written as HTML inside a reStructuredText ``raw`` block (``results/<study>/report.rst``,
included by ``workflow/report/workflow.rst``), so that the table can mark an estimate that is
not a location and the figures keep a readable width; ``workflow.rst``'s style block gives the
page the report's full width and starts it at the top of the frame.
"""

from __future__ import annotations

import base64
import html
import math
import textwrap
from collections.abc import Mapping, Sequence

from .verdict import LOCATION_TOLERANCE_M, FamilyAnswer, answers, sentences, state_name

FRONT_FIGURES = {
    "plain": ("deflection_change", "existence", "location", "severity"),
    "grid": ("pod", "auc_map", "location_map"),
}
"""The figures on the first screen, in order: the method that works (the deflection family) first."""

FIGURE_TITLES = {
    "deflection_change": "Deflection family: the change it sees, and the template fitted to it",
    "location_methods": "Where: every method's estimate against the truth",
    "existence": "ARIMA (the paper's method): is there damage?",
    "location": "ARIMA: where? (the paper's rule)",
    "severity": "ARIMA: how severe?",
    "pod": "Probability of detection",
    "auc_map": "AUC map",
    "location_map": "Location error, deflection family",
    "monitoring": "Monitoring: the control chart of the unknown records",
}

NOT_A_LOCATION = "†"


def _fmt(value: float, digits: int = 2) -> str:
    return "-" if not math.isfinite(value) else f"{value:.{digits}f}"


def _family_cells(a: FamilyAnswer | None, auc: str) -> list[str]:
    if a is None:
        return ["-"] * 3
    where = _fmt(a.location_m)
    if where != "-" and not a.located:
        why = html.escape(a.why_not_located())
        where = f'<span class="vb-unreliable" title="{why}">{where} {NOT_A_LOCATION}</span>'
    return [f"{a.detected}/{a.passages}", html.escape(auc), where]


def _auc(row: Mapping[str, str], key: str) -> str:
    try:
        return _fmt(float(row.get(key, "nan")))
    except ValueError:
        return "-"


def summary_table(rows: Sequence[Mapping[str, str]], passages: int, false_alarm: float) -> str:
    """Each state's detections, AUC and location per family, with units; estimates that are not
    locations marked."""
    has_deflection = bool(rows) and "detection_rate_deflection" in rows[0]
    groups = ([("deflection family", 4)] if has_deflection else []) + [("ARIMA (the paper's)", 3)]
    head = (["detected", "AUC", "centre (m)", "extent (m)"] if has_deflection else []) + [
        "detected", "AUC", "centre (m)",
    ]  # fmt: skip
    body = []
    for r in rows:
        found = {a.family: a for a in answers(r, passages, false_alarm)}
        cells = [html.escape(state_name(r))]
        if has_deflection:
            d = found.get("deflection")
            cells += _family_cells(d, _auc(r, "auc_deflection"))
            cells.append(_fmt(d.extent_m) if d is not None and d.located else "-")
        cells += _family_cells(found.get("ARIMA"), _auc(r, "auc"))
        body.append("<tr>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    header = (
        '<tr><th rowspan="2">state</th>'
        + "".join(f'<th colspan="{n}">{html.escape(g)}</th>' for g, n in groups)
        + "</tr><tr>"
        + "".join(f"<th>{html.escape(h)}</th>" for h in head)
        + "</tr>"
    )
    note = (
        f"detected: test passages above the threshold (healthy: false alarms, {false_alarm:.0%} nominal); "
        f"AUC 0.5: chance; centre: estimated damage centre, m from the left support; extent: "
        f"s/(1-s) L_d, m. {NOT_A_LOCATION}: not a location (no damage established at the study's level, "
        f"or single passages scatter by more than {LOCATION_TOLERANCE_M:g} m)."
    )
    return (
        f'<table class="vb-summary"><thead>{header}</thead><tbody>{"".join(body)}</tbody></table>'
        f'<p class="vb-note">{html.escape(note)}</p>'
    )


def _figures(figures: Mapping[str, bytes]) -> str:
    items = []
    for name, png in figures.items():
        # docutils refuses lines over 10,000 characters; a data URL's whitespace is ignored
        data = "\n".join(textwrap.wrap(base64.b64encode(png).decode(), 76))
        title = html.escape(FIGURE_TITLES.get(name, name))
        items.append(
            f"<figure><figcaption>{title}</figcaption>"
            f'<a href="data:image/png;base64,{data}" target="_blank">'
            f'<img alt="{html.escape(name)}" src="data:image/png;base64,{data}"></a></figure>'
        )
    return f'<div class="vb-figures">{"".join(items)}</div>'


def front_page(
    study: str,
    what: str,
    verdict: Sequence[str],
    table: str,
    figures: Mapping[str, bytes],
) -> str:
    """The report's first screen, as a raw HTML block of reStructuredText."""
    lines = "".join(f"<li>{html.escape(s)}</li>" for s in verdict)
    page = (
        f'<div class="vb-front"><h1>Study {html.escape(study)}: the answer</h1>'
        f'<ul class="vb-verdict">{lines}</ul>'
        f'<div class="vb-row"><div class="vb-table">{table}</div>{_figures(figures)}</div>'
        f'<p class="vb-what">{html.escape(what)} Figures with their captions: Results.</p></div>'
    )
    return ".. raw:: html\n\n" + textwrap.indent(page.replace("><", ">\n<"), "   ") + "\n"


def plain_page(
    study: str,
    what: str,
    rows: Sequence[Mapping[str, str]],
    centres: Mapping[str, str],
    passages: int,
    level: float,
    figures: Mapping[str, bytes],
) -> str:
    """A plain (or measured) study's first screen: its verdict, table and figures."""
    false_alarm = 1.0 - level
    return front_page(
        study,
        what,
        sentences(rows, centres, passages, false_alarm),
        summary_table(rows, passages, false_alarm),
        figures,
    )
