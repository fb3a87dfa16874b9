"""Simulate a job's passages, one or a bundle, and store each (thin: vbishm.simulation.passage)."""

from vbishm.pipeline.job import job_log, passages

with job_log(snakemake) as log:
    from vbishm.files import passage_file
    from vbishm.simulation import from_config as physics
    from vbishm.simulation.passage import simulate
    from vbishm.states import State

    settings = snakemake.params.physics
    state = State.from_dict(snakemake.params.damage)
    setup = physics.passage_setup(settings)
    role = snakemake.wildcards.role
    zones = physics.zones(state)
    requested = state.length * len(state.centres)
    if abs(state.damaged_length - requested) > 1e-6 * max(requested, 1.0):
        log.warning(
            "%s: %g m of damage requested, %g m of girder damaged (whole %g m elements)",
            state.label,
            requested,
            state.damaged_length,
            setup.bridge.element_length,
        )
    for _, output, meta in passages(snakemake):
        passage_index = int(meta["wildcards.seed"])  # the path's "seed" is the passage index
        passage = simulate(
            setup, zones, study_seed=snakemake.params.study_seed, role=role, index=passage_index
        )
        attrs = {
            "case": state.case,
            "severity": state.severity,
            "role": role,
            "seed": passage_index,
            "observations.seed": int(snakemake.params.study_seed),
            "damage": {
                "centres": list(state.centres),
                "length": state.length,
                "damaged_length": state.damaged_length,
            },
            **settings,
            **meta,
        }
        passage_file.write_passage(output, passage, attrs)
        log.info(
            "passage %s/%s/%s: %d samples, speed %.3f m/s, f1 %.4f Hz, damaged %.2f m",
            state.label,
            role,
            passage_index,
            passage.time.size,
            passage.speed,
            passage.natural_frequency[0],
            state.damaged_length,
        )
