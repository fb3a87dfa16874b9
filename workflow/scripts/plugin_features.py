"""A plug-in family's features of a job's passages, one or a bundle (thin: see vbishm.plugins)."""

from vbishm.pipeline.job import job_log, passages, regenerate_if_corrupt

with job_log(snakemake) as log:
    from pathlib import Path

    from vbishm.files import passage_file, store
    from vbishm.files.plugin_file import write_plugin_features
    from vbishm.plugins import discovery
    from vbishm.plugins.run import check_seeded, compute, info_of, records_of

    entry, name = snakemake.params.settings, snakemake.params.name
    allow_any = bool(snakemake.config["features"].get("allow_any_module", False))
    family = discovery.load_family(entry["family"], f"features.plugins.{name}.family", Path.cwd(), allow_any)
    info = info_of(family)
    for k, (source, output, meta) in enumerate(passages(snakemake)):
        with regenerate_if_corrupt(log):
            passage = passage_file.read_passage(source, info.channels)
        # PluginError names the plug-in, the passage and what is wrong; only this stage fails.
        # A job's first passage is computed twice, under two global random states
        call = check_seeded if k == 0 else compute
        features = call(family, records_of(passage, info.channels), entry.get("params") or {}, source)
        attrs = {
            **store.upstream_attrs(passage["attrs"]),
            "source": source,
            **snakemake.params.plugin,
            **meta,
        }
        write_plugin_features(
            output,
            passage["sensor_x"],
            features.names,
            features.units,
            features.values,
            features.notes,
            attrs,
        )
        log.info(
            "%s: %s %s, %d features x %d sensors", source, name, info.version, *features.values.shape[::-1]
        )
