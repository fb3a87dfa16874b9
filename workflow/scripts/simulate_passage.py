"""Simulate one passage and store it (thin: the physics lives in vbishm.passage)."""

from vbishm.jobs import job_log, job_metadata

with job_log(snakemake) as log:
    from vbishm import config, io
    from vbishm.bridge import DamageZone, damaged_length
    from vbishm.passage import simulate

    physics = snakemake.params.physics
    damage = snakemake.params.damage
    setup = config.passage_setup(physics)
    zones = [DamageZone(float(c), float(damage["length"]), damage["severity"]) for c in damage["centres"]]
    damaged = damaged_length(setup.bridge, zones)
    wc = snakemake.wildcards
    passage = simulate(
        setup,
        zones,
        study_seed=snakemake.params.study_seed,
        role=wc.role,
        index=int(wc.seed),
    )
    attrs = {
        "case": damage["case"],
        "severity": float(damage["severity"]),
        "role": wc.role,
        "seed": int(wc.seed),
        "observations.seed": int(snakemake.params.study_seed),
        "damage": {
            "centres": [float(c) for c in damage["centres"]],
            "length": float(damage["length"]),
            "damaged_length": damaged,
        },
        **physics,
        **job_metadata(snakemake),
    }
    io.write_passage(snakemake.output[0], passage, attrs)
    log.info(
        "passage %s/%s/%s/%s: %d samples, speed %.3f m/s, f1 %.4f Hz, damaged %.2f m",
        damage["case"],
        damage["severity"],
        wc.role,
        wc.seed,
        passage.time.size,
        passage.speed,
        passage.natural_frequency[0],
        damaged,
    )
