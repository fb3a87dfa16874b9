# Stage 1: one passage file per (case, severity, role, seed); sensors are a dimension inside.


rule simulate_passage:
    output:
        PASSAGE,
    params:
        physics=physics_params(),
        damage=damage_params,
        study_seed=config["observations"]["seed"],
    log:
        LOGS + "/simulate/{case}/{severity}/{role}/{seed}.log",
    benchmark:
        BENCH + "/simulate/{case}/{severity}/{role}/{seed}.tsv"
    threads: 1
    resources:
        mem_mb=400,
        runtime=5,
    script:
        "../scripts/simulate_passage.py"


rule passages:
    input:
        expand_keys(PASSAGE, passage_keys()),
