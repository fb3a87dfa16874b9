"""The control chart of a measured study's unknown records (thin: see vbishm.detection.dataset.monitoring)."""

from vbishm.pipeline.job import job_log, job_metadata, regenerate_if_corrupt

with job_log(snakemake) as log:
    import math

    from vbishm.detection.arima.compensation import for_matrices
    from vbishm.detection.arima.compensation_settings import Compensation
    from vbishm.detection.dataset import alarms, monitoring
    from vbishm.detection.dataset.load import load_families
    from vbishm.detection.deflection.subspace import HealthyDirections, without_healthy_directions
    from vbishm.detection.mahalanobis import DetectionSettings
    from vbishm.files.store import flatten
    from vbishm.states import State

    files = snakemake.input
    settings = DetectionSettings.from_config(snakemake.params.detection)
    section = snakemake.params.monitoring
    rule = alarms.AlarmRule(section["window"], section["exceedances"])
    unknown = [State("unknown", math.nan)]  # one "state": the records in order
    with regenerate_if_corrupt(log):
        mats, dm = load_families(files, "unknown", unknown, pad=True, sequence=True)
    if dm is not None:
        nuisance = HealthyDirections.from_config(snakemake.params.detection["deflection_nuisance"])
        dm = without_healthy_directions(dm, nuisance)
    # the weather removed as detection removes it (detection.compensation)
    compensation = Compensation.from_config(snakemake.params.detection["compensation"])
    distances = for_matrices(mats, compensation)
    chart = monitoring.arima_chart(
        mats.baseline, mats.baseline_ok, mats.test[0], mats.test_ok[0], settings, rule, distances
    )
    charts = {"arima": (chart, mats.sensor_x)}
    if dm is not None:
        chart = monitoring.deflection_chart(dm, dm.test[0], settings.level, dm.seed, rule)
        charts["deflection"] = (chart, [float("nan")])
    attrs = {**flatten({"detection": snakemake.params.detection}), **job_metadata(snakemake)}
    out = (snakemake.output.monitoring, snakemake.output.summary)
    # a simulated timeline's onset: the damage's first record, marked on the chart
    rows = monitoring.write_charts(charts, snakemake.params.records, snakemake.params.onset, attrs,
                                   settings.level, rule, out)  # fmt: skip
    for row in rows:
        log.info("%s at %s m: %s (%d of %d records exceed)", row["family"], row["sensor_x"], row["verdict"],
                 row["exceedances"], row["records"])  # fmt: skip
