"""Draw the order-selection figure from order_selection.csv."""

from vbishm.pipeline.job import job_log, regenerate_if_corrupt

with job_log(snakemake) as log:
    from vbishm.files.text import read_table
    from vbishm.outputs.plots import simulation as plots
    from vbishm.outputs.plots.style import Style

    with regenerate_if_corrupt(log):
        table = read_table(snakemake.input[0], ("p", "d", "q", "median_aic", "median_bic"))
    plots.order_selection(
        table,
        snakemake.params.order,
        float(snakemake.params.sensor),
        snakemake.output[0],
        Style.from_config(snakemake.params.style),
    )
