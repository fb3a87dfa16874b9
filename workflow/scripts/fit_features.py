"""Fit ARIMA to every sensor's record of a job's passages, one or a bundle (thin: see vbishm.features)."""

from vbishm.pipeline.job import job_log, passages, regenerate_if_corrupt

with job_log(snakemake) as log:
    from vbishm.features import arima, stationarity
    from vbishm.files import feature_file, passage_file, store

    spec = arima.ArimaSpec.from_config(snakemake.params.settings)
    for source, output, meta in passages(snakemake):
        with regenerate_if_corrupt(log):
            sensor_x, acceleration, passage_attrs = passage_file.read_acceleration(source)
        fits, adf = [], []
        for i, x in enumerate(sensor_x):
            label = f"{source}: sensor {i} (x = {x:g} m)"
            result = arima.fit(acceleration[i], spec, label=label)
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
            adf.append(stationarity.adf_pvalue(acceleration[i]))
        # the passage's settings travel on: a feature file says what made its record
        attrs = {**store.upstream_attrs(passage_attrs), "source": source, **meta}
        feature_file.write_features(output, sensor_x, fits, adf, spec, attrs)
        log.info("%s: fitted %d records, %d converged", source, len(fits), sum(f.converged for f in fits))
