"""Draw a detection file's figures and write their captions (thin: see vbishm.plots and vbishm.report)."""

from vbishm.jobs import job_log, regenerate_if_corrupt

with job_log(snakemake) as log:
    from vbishm import plots, report
    from vbishm.files.store import open_dataset
    from vbishm.files.text import write_rst

    with regenerate_if_corrupt(log):
        ds = open_dataset(snakemake.input[0], settings=snakemake.params.settings)
    style = plots.Style.from_config(snakemake.params.style)
    for name in snakemake.params.figures:
        plots.FIGURES[name](ds, snakemake.output[name], style)
        write_rst(snakemake.output[f"{name}_caption"], report.CAPTIONS[name](ds))
