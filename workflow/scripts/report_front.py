"""The report's first screen: the verdict per state, the summary table, the figures, what was studied."""

from vbishm.pipeline.job import job_log, regenerate_if_corrupt

with job_log(snakemake) as log:
    from pathlib import Path

    from vbishm.detection.dataset.summary import read_summary
    from vbishm.files.store import open_dataset, read_all
    from vbishm.files.text import write_rst
    from vbishm.outputs import captions as report
    from vbishm.outputs import front

    settings = snakemake.params.settings  # what the study's detection files must say they are
    summary = snakemake.input.summary
    with regenerate_if_corrupt(log):  # every bad input moved aside at once
        ds, rows, monitoring = read_all(
            lambda: open_dataset(snakemake.input.detection, settings=settings),
            lambda: read_summary(summary, settings=settings) if summary else [],
            lambda: read_summary(snakemake.input.monitoring[0]) if snakemake.input.monitoring else None,
        )
    figures = {Path(f).stem: Path(f).read_bytes() for f in snakemake.input.figures}
    if snakemake.input.monitoring:  # a measured study's control chart and its verdicts
        figures["monitoring"] = Path(snakemake.input.monitoring[1]).read_bytes()  # the chart
    if snakemake.input.summary:  # a plain or measured study: its verdict and summary table
        if snakemake.params.measured:
            what = report.describe_measured(ds, snakemake.params.measured, monitoring)
        else:
            what = report.describe(ds, snakemake.params.baseline)
        text = front.plain_page(
            snakemake.params.study, what, rows, report.true_centres(ds), ds.sizes["observation"],
            float(ds.attrs["threshold_level"]), figures,
        )  # fmt: skip
    else:  # a grid study: the detectability file, one summary per cell
        what = report.describe_grid(ds, snakemake.params.baseline)
        text = front.front_page(snakemake.params.study, what, [], "", figures)
    write_rst(snakemake.output[0], text)
