"""Draw one detection figure from detection.nc (thin: see vbishm.plots)."""

from vbishm.jobs import job_log

with job_log(snakemake):
    from vbishm import io, plots

    draw = plots.FIGURES[snakemake.wildcards.figure]
    draw(
        io.open_dataset(snakemake.input[0]),
        snakemake.output[0],
        plots.Style.from_config(snakemake.params.style),
    )
