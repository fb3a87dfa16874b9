"""Draw one detection figure from detection.nc (thin: see vbishm.plots)."""

from vbishm.jobs import job_log

with job_log(snakemake):
    import xarray as xr

    from vbishm import plots

    with xr.open_dataset(snakemake.input[0]) as ds:
        draw = getattr(plots, snakemake.wildcards.figure)
        draw(ds.load(), snakemake.output[0], plots.Style.from_config(snakemake.params.style))
