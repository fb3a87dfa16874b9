# Stage 1: one passage file per (cell, case, severity, role, seed); sensors are a dimension inside.
# A job makes one passage, or passages_per_job of one state (vbishm.study.layout.Bundle).
# PASSAGE_GROUP ("passages"): on a cluster a bundle's simulation, fit and deflection jobs are one cluster
# job, so the 5-10 s a cluster job costs before its script is paid once, not three times
# (features.smk's two rules and ingest.smk's join the group; local runs ignore groups).


for bundle in PLAN.bundles():

    rule:
        name:
            f"simulate_passage{bundle.suffix}"
        output:
            records(bundle.outputs(results(PASSAGE))),
        log:
            bundle.log(passage_log("simulate")),
        benchmark:
            bundle.log(passage_benchmark("simulate"))
        wildcard_constraints:
            **bundle.constraints(),
        group:
            PASSAGE_GROUP
        conda:
            "../envs/vbishm.yaml"
        threads: 1
        resources:
            mem_mb=max(400, int(SIZE.job_memory_mb)),
            runtime=bundle.runtime(5),
        params:
            physics=physics_params,
            damage=damage_params,
            study_seed=config["observations"]["seed"],
            code=CODE["simulate_passage"],
        script:
            "../scripts/simulate_passage.py"


rule passages:
    input:
        PLAN.all_cells(PASSAGE),
