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
from dataclasses import dataclass

from vbishm.outputs.figures import BY_NAME
from vbishm.outputs.verdict import LOCATION_TOLERANCE_M, FamilyAnswer, answers, sentences, state_name

NOT_A_LOCATION = "†"


def _fmt(value: float, digits: int = 2) -> str:
    return "-" if not math.isfinite(value) else f"{value:.{digits}f}"


@dataclass(frozen=True)
class Cell:
    """One cell of the summary table: its text and, for a centre that is not a location, why."""

    text: str
    not_a_location: str = ""


def _family_cells(a: FamilyAnswer | None, with_extent: bool) -> list[Cell]:
    if a is None:
        return [Cell("-")] * (4 if with_extent else 3)
    where = Cell(
        " / ".join(_fmt(z.centre_m) for z in a.zones) if a.zones and a.located else _fmt(a.location_m)
    )
    if where.text != "-" and not a.located:
        where = Cell(where.text, a.why_not_located())
    cells = [Cell(f"{a.detected}/{a.passages}"), Cell(_fmt(a.auc)), where]
    if with_extent:
        extent = " / ".join(_fmt(z.extent_m) for z in a.zones) if a.zones else _fmt(a.extent_m)
        cells.append(Cell(extent if a.located else "-"))
    return cells


def _ran(rows: Sequence[Mapping[str, str]], column: str) -> bool:
    """Whether a family with this rate column ran: a value in some row (a plug-in's summary has
    the deflection family's columns, empty)."""
    return any(math.isfinite(float(r.get(column) or "nan")) for r in rows)


def summary_cells(
    rows: Sequence[Mapping[str, str]],
    passages: int,
    false_alarm: float,
    arima_title: str = "ARIMA (the paper's features)",
) -> tuple[list[tuple[str, int]], list[str], list[list[Cell]]]:
    """The summary table of the report and the README: column groups (family, columns), column
    headings under them, and each state's cells (the state's name first).

    Parameters
    ----------
    rows : sequence of mapping
        summary.csv's rows (:func:`vbishm.detection.dataset.summary.read_summary`).
    passages : int
        Test passages per state.
    false_alarm : float
        The threshold's nominal false-alarm rate.
    arima_title : str
        The heading of the ARIMA columns' group: a plug-in family's summary has its answer there.
    """
    families = [("deflection", "deflection family")] if _ran(rows, "detection_rate_deflection") else []
    families.append(("ARIMA", arima_title))
    groups, head, body = [], [], []
    for family, title in families:
        with_extent = family == "deflection"
        # the ARIMA family's place is the robust rule's, as in the verdict (the paper's rule, the
        # largest summed D^2, is the figure "ARIMA: where?")
        where = "centre (m)" if with_extent else "centre, robust rule (m)"
        columns = ["detected", "AUC", where] + (["extent (m)"] if with_extent else [])
        groups.append((title, len(columns)))
        head += columns
    for r in rows:
        found = {a.family: a for a in answers(r, passages, false_alarm)}
        cells = [Cell(state_name(r))]
        for family, _ in families:
            cells += _family_cells(found.get(family), family == "deflection")
        body.append(cells)
    return groups, head, body


def _html_cell(cell: Cell) -> str:
    if not cell.not_a_location:
        return html.escape(cell.text)
    why = html.escape(cell.not_a_location)
    return f'<span class="vb-unreliable" title="{why}">{html.escape(cell.text)} {NOT_A_LOCATION}</span>'


def _html_table(
    groups: Sequence[tuple[str, int]], head: Sequence[str], body: Sequence[Sequence[Cell]]
) -> str:
    header = (
        '<tr><th rowspan="2">state</th>'
        + "".join(f'<th colspan="{n}">{html.escape(g)}</th>' for g, n in groups)
        + "</tr><tr>"
        + "".join(f"<th>{html.escape(h)}</th>" for h in head)
        + "</tr>"
    )
    lines = "".join("<tr>" + "".join(f"<td>{_html_cell(c)}</td>" for c in cells) + "</tr>" for cells in body)
    return f'<table class="vb-summary"><thead>{header}</thead><tbody>{lines}</tbody></table>'


def summary_table(rows: Sequence[Mapping[str, str]], passages: int, false_alarm: float) -> str:
    """Each state's detections, AUC and location per family, with units, as HTML; estimates that
    are not locations marked."""
    table = _html_table(*summary_cells(rows, passages, false_alarm))
    # what the intervals cannot see, as summary.csv says it beside them
    left_out = next((r["intervals_leave_out"] for r in rows if r.get("intervals_leave_out")), "")
    left_out = f", which leaves out {left_out}" if left_out else ""
    note = (
        f"detected: test passages above the threshold (healthy: false alarms, {false_alarm:.0%} nominal); "
        f"AUC 0.5: chance; centre: estimated damage centre, m from the left support (ARIMA's by the "
        "robust rule: each sensor's median D² over its healthy median; the paper's rule, the largest "
        "summed D², is the figure 'ARIMA: where?'); extent: "
        f"s/(1-s) L_d, m (one per zone found; in the verdict, each with its bootstrap interval at "
        f"detection.zones.confidence, 0.95 by default{left_out}). {NOT_A_LOCATION}: not a location "
        "(no damage established at the study's level: for the deflection family, by the mean change of the "
        "state's passages; "
        f"or single passages scatter by more than {LOCATION_TOLERANCE_M:g} m)."
    )
    return f'{table}<p class="vb-note">{html.escape(note)}</p>'


def markdown_table(rows: Sequence[Mapping[str, str]], passages: int, false_alarm: float) -> str:
    """The same table as Markdown (the README's findings), each heading prefixed by its family."""
    groups, head, body = summary_cells(rows, passages, false_alarm)
    family = [g.split(" ")[0] for g, n in groups for _ in range(n)]
    titles = ["state"] + [
        h if i and family[i - 1] == family[i] else f"{family[i]}: {h}" for i, h in enumerate(head)
    ]
    lines = ["| " + " | ".join(titles) + " |", "|" + " --- |" * len(titles)]
    for cells in body:
        text = [c.text + (f" {NOT_A_LOCATION}" if c.not_a_location else "") for c in cells]
        lines.append("| " + " | ".join(text) + " |")
    return "\n".join(lines)


def _figures(figures: Mapping[str, bytes], kind: str = "vb-figures") -> str:
    items = []
    for name, png in figures.items():
        # docutils refuses lines over 10,000 characters; a data URL's whitespace is ignored
        data = "\n".join(textwrap.wrap(base64.b64encode(png).decode(), 76))
        title = html.escape(BY_NAME[name].title if name in BY_NAME else name)
        items.append(
            f"<figure><figcaption>{title}</figcaption>"
            f'<a href="data:image/png;base64,{data}" target="_blank">'
            f'<img alt="{html.escape(name)}" src="data:image/png;base64,{data}"></a></figure>'
        )
    return f'<div class="{kind}">{"".join(items)}</div>'


def _raw_html(page: str) -> str:
    """An HTML page as a ``raw`` block of reStructuredText, a tag a line."""
    return ".. raw:: html\n\n" + textwrap.indent(page.replace("><", ">\n<"), "   ") + "\n"


def front_page(
    study: str,
    what: str,
    verdict: Sequence[str],
    table: str,
    figures: Mapping[str, bytes],
) -> str:
    """The report's first screen, as a raw HTML block of reStructuredText."""
    lines = "".join(f"<li>{html.escape(s)}</li>" for s in verdict)
    # the first figure beside the table on the first screen, the others in rows below it, all
    # before Snakemake's graph of jobs
    names = list(figures)
    first, rest = {n: figures[n] for n in names[:1]}, {n: figures[n] for n in names[1:]}
    page = (
        f'<div class="vb-front"><h1>Study {html.escape(study)}: the answer</h1>'
        f'<ul class="vb-verdict">{lines}</ul>'
        f'<div class="vb-row"><div class="vb-table">{table}</div>{_figures(first)}</div>'
        f'<p class="vb-what">{html.escape(what)} Figures with their captions: Results.</p>'
        + (_figures(rest, "vb-figures vb-more") if rest else "")
        + "</div>"
    )
    return _raw_html(page)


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


def plugin_section(
    name: str,
    plugin: Mapping[str, str],
    rows: Sequence[Mapping[str, str]],
    passages: int,
    level: float,
    maps: Mapping[str, bytes] | None = None,
) -> str:
    """A plug-in family's part of the report's first screen, below the built-in families': its
    table with the ARIMA family's columns (detected, AUC, centre by the robust rule), or in a
    grid study its detectability maps, as a raw HTML block of reStructuredText
    (``results/<study>/plugins/<name>/report.rst``).

    Parameters
    ----------
    name : str
        The family's name in the config (``features.plugins.<name>``).
    plugin : mapping
        Its identity as its detection file states it (``plugin.version``, ``plugin.distribution``).
    rows : sequence of mapping
        Its summary.csv's rows.
    passages : int
        Test passages per state.
    level : float
        The threshold's level (its nominal false-alarm rate is 1 - level).
    maps : mapping of str to bytes, optional
        A grid study's figures of the family's detectability map (PNG by name), shown in place
        of a table (``rows`` empty).
    """
    false_alarm = 1.0 - level
    where = plugin.get("plugin.distribution") or plugin.get("plugin.module", "")
    title = f"plug-in {name} {plugin.get('plugin.version', '')}".strip()
    if not rows:
        page = (
            f'<div class="vb-front"><h2>Plug-in family {html.escape(name)}</h2>'
            f'<p class="vb-what">{html.escape(title)} ({html.escape(where)}): its detectability map, '
            f"plugins/{html.escape(name)}/detectability.nc.</p>{_figures(dict(maps or {}))}</div>"
        )
        return _raw_html(page)
    table = _html_table(*summary_cells(rows, passages, false_alarm, f"{title} ({where})"))
    note = (
        f"detected: test passages above the threshold (healthy: false alarms, {false_alarm:.0%} nominal); "
        "AUC 0.5: chance; centre: the sensor of the largest median D² over its healthy median, m from "
        f"the left support. Its summary: plugins/{name}/summary.csv; its figures: Results, "
        f"'Plug-in family {name}'."
    )
    page = (
        f'<div class="vb-front"><h2>Plug-in family {html.escape(name)}</h2>'
        f'<div class="vb-table">{table}<p class="vb-note">{html.escape(note)}</p></div></div>'
    )
    return _raw_html(page)
