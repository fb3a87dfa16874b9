"""Simulate one passage and store it (thin: the physics lives in vbishm.passage)."""

from vbishm.jobs import job_log, job_metadata

with job_log(snakemake) as log:
    from vbishm import config, io
    from vbishm.bridge import DamageZone, element_rigidities
    from vbishm.passage import simulate

    physics = snakemake.params.physics
    damage = snakemake.params.damage
    setup = config.passage_setup(physics)
    zones = [DamageZone(float(c), float(damage["length"]), damage["severity"]) for c in damage["centres"]]
    ei = element_rigidities(setup.bridge, zones)
    damaged_length = float((ei < setup.bridge.flexural_rigidity).sum() * setup.bridge.element_length)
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
            "damaged_length": damaged_length,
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
        damaged_length,
    )
