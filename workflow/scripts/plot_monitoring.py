"""Draw the monitoring control chart and write its caption (thin: see vbishm.plots.monitoring)."""

from vbishm.jobs import job_log, regenerate_if_corrupt

with job_log(snakemake) as log:
    from vbishm import plots
    from vbishm.files.store import open_dataset
    from vbishm.files.text import write_rst
    from vbishm.plots import monitoring as figure

    with regenerate_if_corrupt(log):
        ds = open_dataset(snakemake.input[0])
    figure.control_chart(ds, snakemake.output.monitoring, plots.Style.from_config(snakemake.params.style))
    write_rst(snakemake.output.monitoring_caption, figure.caption(ds))
