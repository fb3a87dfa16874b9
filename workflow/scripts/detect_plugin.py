"""A plug-in family's detection file and summary (thin: the built-in detection on its features)."""

from vbishm.pipeline.job import job_log, job_metadata, regenerate_if_corrupt

with job_log(snakemake) as log:
    from pathlib import Path

    from vbishm.detection import inputs
    from vbishm.detection.arima.compensation_settings import Compensation
    from vbishm.detection.dataset import summary
    from vbishm.detection.dataset.build import build_dataset
    from vbishm.detection.mahalanobis import DetectionSettings
    from vbishm.files.store import flatten, write_dataset
    from vbishm.plugins.contract import PluginError
    from vbishm.plugins.detectors import as_distances
    from vbishm.plugins.locators import LocateContext, as_variables
    from vbishm.plugins.run import info_of
    from vbishm.states import State
    from vbishm.study.checks.plugins import load_detector, load_family

    det, name = snakemake.params.detection, snakemake.params.plugin["plugin.name"]
    states = [State.from_dict(s) for s in snakemake.params.states]
    files = snakemake.input
    with regenerate_if_corrupt(log):
        mats = inputs.load_matrices(
            list(files.baseline), list(files.test), states, pad=bool(snakemake.params.pad),
            family=snakemake.params.folder,
        )  # fmt: skip
    if not mats.baseline_ok.any():
        raise PluginError(
            f"family {name!r} gave no finite features for any baseline passage: nothing to detect with"
        )
    provenance = flatten({**snakemake.params.upstream, "detection": det})
    attrs = {**provenance, **snakemake.params.plugin, **snakemake.params.detector, **job_metadata(snakemake)}
    # the built-in detection with the study's compensation, or the plug-in's own detector
    # (fit / score / threshold) per sensor, uncompensated
    detector = load_detector(snakemake.config, snakemake.params.plugin_key, Path.cwd())
    entry = snakemake.config["features"]["plugins"][snakemake.params.plugin_key]
    distances = None if detector is None else as_distances(detector, entry.get("detector_params") or {})
    compensation = Compensation.from_config(det["compensation"] if detector is None else {"method": "none"})
    ds = build_dataset(mats, DetectionSettings.from_config(det), det["existence_sensor"], attrs, None,
                       compensation=compensation, distances=distances)  # fmt: skip
    # a family that knows what a zone does to its features locates it (FamilyInfo.locate)
    info = info_of(load_family(snakemake.config, snakemake.params.plugin_key, Path.cwd()))
    if info.locate is not None:
        context = LocateContext.of(snakemake.config, mats.sensor_x, mats.terms, [st.label for st in states],
                                   snakemake.params.folder)  # fmt: skip
        ds = ds.assign(as_variables(info.locate(mats.baseline, mats.test, context)))
        log.info("%s: its locator placed a zone in %d of %d states", name, int(ds.located_established.sum()),
                 len(states))  # fmt: skip
    if ds.attrs["notes"] != "none":
        log.warning("%s: %s", name, ds.attrs["notes"])
    write_dataset(ds, snakemake.output.detection)
    summary.write_summary(ds, snakemake.output.summary)
    log.info("%s: detection over %d states x %d observations x %d sensors", name, *ds.mahalanobis_sq.shape)
