"""Draw a detection file's figures and write their captions (thin: vbishm.outputs.figures)."""

from vbishm.pipeline.job import job_log, regenerate_if_corrupt

with job_log(snakemake) as log:
    from vbishm.files.store import open_dataset
    from vbishm.files.text import write_rst
    from vbishm.outputs.figures import BY_NAME
    from vbishm.outputs.plots.style import Style

    with regenerate_if_corrupt(log):
        ds = open_dataset(snakemake.input[0], settings=snakemake.params.settings)
    style = Style.from_config(snakemake.params.style)
    for name in snakemake.params.figures:
        figure = BY_NAME[name]
        figure.draw(ds, snakemake.output[name], style)
        write_rst(snakemake.output[f"{name}_caption"], figure.caption(ds))
