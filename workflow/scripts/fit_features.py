"""Fit ARIMA to every sensor's record of one passage file (thin: see vbishm.features)."""

from vbishm.jobs import job_log, job_metadata

with job_log(snakemake) as log:
    from vbishm import features, io

    source = snakemake.input[0]
    sensor_x, acceleration, passage_attrs = io.read_acceleration(source)
    spec = features.ArimaSpec(**{**snakemake.params.arima, "order": tuple(snakemake.params.arima["order"])})
    fits, adf = [], []
    for i, x in enumerate(sensor_x):
        label = f"{source}: sensor {i} (x = {x:g} m)"
        result = features.fit(acceleration[i], spec, label=label)
        for text in result.warnings:
            log.warning("%s: %s", label, text)
        if not result.converged:
            log.warning(
                "%s: ARIMA%s did not converge; stored with converged = 0 (%s)",
                label,
                spec.order,
                result.message,
            )
        fits.append(result)
        adf.append(features.adf_pvalue(acceleration[i]))
    keep = ("case", "severity", "role", "seed", "observations.seed")
    attrs = {k: passage_attrs[k] for k in keep if k in passage_attrs}
    attrs["source"] = source
    io.write_features(snakemake.output[0], sensor_x, fits, adf, spec, {**attrs, **job_metadata(snakemake)})
    log.info("fitted %d records, %d converged", len(fits), sum(f.converged for f in fits))
