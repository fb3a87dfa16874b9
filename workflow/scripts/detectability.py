"""Gather every grid cell's detection file into detectability.nc (thin: see vbishm.detection)."""

from vbishm.pipeline.job import job_log, job_metadata, regenerate_if_corrupt

with job_log(snakemake) as log:
    from functools import partial

    from vbishm.detection.dataset import detectability
    from vbishm.files.store import open_dataset, read_all, write_dataset

    # each cell's file checked to be this study's cell; every bad one moved aside at once
    expected = zip(snakemake.input, snakemake.params.settings, strict=True)
    with regenerate_if_corrupt(log):
        cells = read_all(*(partial(open_dataset, path, settings=settings) for path, settings in expected))
    params = snakemake.params
    ds = detectability.gather_cells(cells, params.labels, params.overrides, job_metadata(snakemake))
    write_dataset(ds, snakemake.output[0])
    log.info("detectability over %d cells x %d states", ds.sizes["cell"], ds.sizes["state"])
