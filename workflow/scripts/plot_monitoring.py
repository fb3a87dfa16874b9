"""Draw the monitoring control chart and write its caption (thin: see vbishm.outputs.plots.monitoring)."""

from vbishm.pipeline.job import job_log, regenerate_if_corrupt

with job_log(snakemake) as log:
    from vbishm.files.store import open_dataset
    from vbishm.files.text import write_rst
    from vbishm.outputs.plots import monitoring as figure
    from vbishm.outputs.plots.style import Style

    with regenerate_if_corrupt(log):
        ds = open_dataset(snakemake.input[0])
    figure.control_chart(ds, snakemake.output.monitoring, Style.from_config(snakemake.params.style))
    write_rst(snakemake.output.monitoring_caption, figure.caption(ds))
