"""Passage overview: roughness, a healthy and a damaged record, mode shapes."""

from vbishm.jobs import job_log

with job_log(snakemake):
    import numpy as np
    import xarray as xr

    from vbishm import plots
    from vbishm.bridge import Bridge, modal_analysis

    bridge = Bridge(**snakemake.params.bridge)
    modes = modal_analysis(bridge)
    x = np.linspace(0, bridge.span, 401)
    healthy = xr.open_dataset(snakemake.input.healthy).load()
    damaged = xr.open_dataset(snakemake.input.damaged).load() if snakemake.input.damaged else None
    plots.passage_overview(
        healthy,
        damaged,
        x,
        modes.shape(x),
        float(snakemake.params.sensor),
        snakemake.output[0],
        plots.Style.from_config(snakemake.params.style),
    )
