"""The report's first screen: what was studied, the summary table, the three questions' figures."""

from vbishm.jobs import job_log

with job_log(snakemake):
    from pathlib import Path

    from vbishm import io, report
    from vbishm.detection.study import read_summary

    ds = io.open_dataset(snakemake.input.detection)
    figures = {Path(f).stem: Path(f).read_bytes() for f in snakemake.input.figures}
    if snakemake.input.monitoring:  # a measured study's control chart and its verdicts
        table, chart = snakemake.input.monitoring  # monitoring.csv, figures/monitoring.png
        figures["monitoring"] = Path(chart).read_bytes()
    if snakemake.params.measured:
        rows = read_summary(snakemake.input.summary)
        monitoring = read_summary(table) if snakemake.input.monitoring else None
        what = report.describe_measured(ds, snakemake.params.measured, monitoring)
    elif snakemake.input.summary:  # a plain study: its summary table
        rows = read_summary(snakemake.input.summary)
        what = report.describe(ds, snakemake.params.baseline)
    else:  # a grid study: the detectability file, one summary per cell
        rows, what = None, report.describe_grid(ds, snakemake.params.baseline)
    text = report.front_page(snakemake.params.study, what, rows, figures)
    with io.atomic_path(snakemake.output[0]) as tmp:
        tmp.write_text(text)
