"""Ingest one measured record as a passage file (thin: see vbishm.measured.ingest)."""

from vbishm.pipeline.job import job_log, job_metadata

with job_log(snakemake) as log:
    from vbishm.files.passage_file import write_passage
    from vbishm.measured import declaration, ingest
    from vbishm.states import State

    spec = declaration.spec({**snakemake.params.measured, "manifest": ""})
    record = snakemake.params.record
    state = State.from_dict(snakemake.params.state)
    span = float(snakemake.params.physics.get("bridge.span", float("inf")))
    passage, provenance = ingest.passage(snakemake.input[0], spec, record, snakemake.params.min_samples, span)
    meta = job_metadata(snakemake)
    attrs = {
        "case": state.case,
        "severity": state.severity,
        "role": record["role"],
        "seed": int(meta["wildcards.seed"]),  # the record's place in its state's records, in order
        "observations.seed": int(snakemake.params.study_seed),
        "damage": {
            "centres": list(state.centres),
            "length": state.length,
            "damaged_length": state.damaged_length,
        },
        **snakemake.params.physics,
        **provenance,
        **meta,
    }
    write_passage(snakemake.output[0], passage, attrs)
    log.info(
        "record %s (%s, %s): %d sensors x %d samples at %g Hz, sha256 %s",
        snakemake.input[0], record["state"], record["role"], passage.sensor_x.size, passage.time.size,
        provenance["sampling_rate"], provenance["source_sha256"][:16],
    )  # fmt: skip
