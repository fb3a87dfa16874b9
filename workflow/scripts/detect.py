"""Aggregate every feature file into detection.nc and summary.csv (thin: see vbishm.study)."""

from vbishm.jobs import job_log, job_metadata

with job_log(snakemake) as log:
    from vbishm import study
    from vbishm.detection import DetectionSettings

    det = snakemake.params.detection
    settings = DetectionSettings(
        reference=det["reference"],
        covariance=det["covariance"],
        threshold_method=det["threshold"]["method"],
        level=det["threshold"]["level"],
    )
    n = snakemake.params.n_test
    test_files = list(snakemake.input.test)
    by_state = [test_files[k * n : (k + 1) * n] for k in range(len(snakemake.params.states))]
    mats = study.load_matrices(list(snakemake.input.baseline), by_state)
    states = [
        study.State(s["case"], s["severity"], tuple(s["centres"]), s["length"])
        for s in snakemake.params.states
    ]
    ds = study.build_dataset(mats, states, settings, det["existence_sensor"], job_metadata(snakemake))
    if ds.attrs["failed_test_fits"] or ds.attrs["failed_baseline_fits"]:
        log.warning(
            "excluded fits that did not converge: %d test, %d baseline",
            ds.attrs["failed_test_fits"],
            ds.attrs["failed_baseline_fits"],
        )
    if ds.attrs["notes"] != "none":
        log.warning(ds.attrs["notes"])
    if settings.reference == "in_sample":
        log.warning(study.IN_SAMPLE_NOTE)
    study.write_dataset(ds, snakemake.output.detection)
    study.write_summary(ds, snakemake.output.summary)
    log.info("detection over %d states x %d observations x %d sensors", *ds.mahalanobis_sq.shape)
