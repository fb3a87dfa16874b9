"""Draw one detection figure and write its caption (thin: see vbishm.plots and vbishm.report)."""

from vbishm.jobs import job_log, regenerate_if_corrupt

with job_log(snakemake) as log:
    from vbishm import plots, report
    from vbishm.files.store import open_dataset, write_rst

    name = snakemake.wildcards.figure
    with regenerate_if_corrupt(log):
        ds = open_dataset(snakemake.input[0], settings=snakemake.params.settings)
    plots.FIGURES[name](ds, snakemake.output[0], plots.Style.from_config(snakemake.params.style))
    write_rst(snakemake.output[1], report.CAPTIONS[name](ds))
