"""Draw a detection file's figures and write their captions (thin: vbishm.outputs.figures); for a
plug-in family, its part of the report's first screen too (vbishm.outputs.front.plugin_section)."""

from vbishm.pipeline.job import job_log, regenerate_if_corrupt

with job_log(snakemake) as log:
    from vbishm.detection.dataset.summary import read_summary
    from vbishm.files.store import open_dataset, read_all
    from vbishm.files.text import write_rst
    from vbishm.outputs import front
    from vbishm.outputs.figures import BY_NAME
    from vbishm.outputs.plots.style import Style

    settings, section = snakemake.params.settings, getattr(snakemake.input, "summary", None)
    with regenerate_if_corrupt(log):  # every bad input moved aside at once
        ds, rows = read_all(
            lambda: open_dataset(snakemake.input[0], settings=settings),
            lambda: read_summary(section, settings=settings) if section else [],
        )
    style = Style.from_config(snakemake.params.style)
    for name in snakemake.params.figures:
        figure = BY_NAME[name]
        figure.draw(ds, snakemake.output[name], style)
        write_rst(snakemake.output[f"{name}_caption"], figure.caption(ds))
    if hasattr(snakemake.output, "front"):  # a plug-in's: its table, or a grid's maps
        from pathlib import Path

        plugin = {k: str(v) for k, v in ds.attrs.items() if k.startswith("plugin.")}
        drawn = snakemake.params.figures
        maps = {} if section else {n: Path(snakemake.output[n]).read_bytes() for n in drawn}
        passages, level = ds.sizes.get("observation", 0), float(ds.attrs["threshold_level"])
        text = front.plugin_section(snakemake.params.name, plugin, rows, passages, level, maps)
        write_rst(snakemake.output.front, text)
