"""Fit ARIMA to every sensor's record of one passage file (thin: see vbishm.features)."""

from vbishm.jobs import job_log, job_metadata, regenerate_if_corrupt

with job_log(snakemake) as log:
    from vbishm import config, features, io

    source = snakemake.input[0]
    with regenerate_if_corrupt(log):
        sensor_x, acceleration, passage_attrs = io.read_acceleration(source)
    spec = config.arima_spec(snakemake.params.arima)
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
    # the passage's settings travel on: a feature file says what made its record
    attrs = {**io.upstream_attrs(passage_attrs), "source": source, **job_metadata(snakemake)}
    io.write_features(snakemake.output[0], sensor_x, fits, adf, spec, attrs)
    log.info("fitted %d records, %d converged", len(fits), sum(f.converged for f in fits))
