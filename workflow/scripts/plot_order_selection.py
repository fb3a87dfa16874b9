"""Draw the order-selection figure from order_selection.csv."""

from vbishm.jobs import job_log, regenerate_if_corrupt

with job_log(snakemake) as log:
    from vbishm import plots
    from vbishm.files.text import read_table

    with regenerate_if_corrupt(log):
        table = read_table(snakemake.input[0], ("p", "d", "q", "median_aic", "median_bic"))
    plots.order_selection(
        table,
        snakemake.params.order,
        float(snakemake.params.sensor),
        snakemake.output[0],
        plots.Style.from_config(snakemake.params.style),
    )
