"""Draw the order-selection figure from order_selection.csv."""

from vbishm.jobs import job_log

with job_log(snakemake):
    import csv

    from vbishm import plots

    with open(snakemake.input[0]) as fh:
        table = list(csv.DictReader(fh))
    plots.order_selection(
        table,
        snakemake.params.order,
        float(snakemake.params.sensor),
        snakemake.output[0],
        plots.Style.from_config(snakemake.params.style),
    )
