"""A plug-in family's control chart of the monitored records (thin: vbishm.detection.dataset.monitoring)."""

from vbishm.pipeline.job import job_log, job_metadata, regenerate_if_corrupt

with job_log(snakemake) as log:
    import math

    from vbishm.detection import inputs
    from vbishm.detection.arima.compensation import for_matrices
    from vbishm.detection.arima.compensation_settings import Compensation
    from vbishm.detection.dataset import alarms, monitoring
    from vbishm.detection.mahalanobis import DetectionSettings
    from vbishm.files.store import flatten
    from vbishm.states import State

    files, name = snakemake.input, snakemake.params.plugin_key  # the config's name, its folder's
    settings = DetectionSettings.from_config(snakemake.params.detection)
    section = snakemake.params.monitoring
    rule = alarms.AlarmRule(section["window"], section["exceedances"])
    with regenerate_if_corrupt(log):
        mats = inputs.load_matrices(
            list(files.baseline), list(files.unknown), [State("unknown", math.nan)], pad=True, sequence=True,
            family=snakemake.params.folder,
        )  # fmt: skip
    # the plug-in's distances as the built-in detection takes them, the weather removed as the
    # study says (detection.compensation)
    distances = for_matrices(mats, Compensation.from_config(snakemake.params.detection["compensation"]))
    chart = monitoring.arima_chart(
        mats.baseline, mats.baseline_ok, mats.test[0], mats.test_ok[0], settings, rule, distances
    )
    charts = {name: (chart, mats.sensor_x)}
    attrs = {
        **flatten({"detection": snakemake.params.detection}),
        **snakemake.params.plugin,
        **job_metadata(snakemake),
    }
    out = (snakemake.output.monitoring, snakemake.output.summary)
    rows = monitoring.write_charts(charts, snakemake.params.records, snakemake.params.onset, attrs,
                                   settings.level, rule, out)  # fmt: skip
    for row in rows:
        log.info("plug-in %s at %s m: %s (%d of %d records exceed)", name, row["sensor_x"], row["verdict"],
                 row["exceedances"], row["records"])  # fmt: skip
