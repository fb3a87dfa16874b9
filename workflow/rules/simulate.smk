# Stage 1: one passage file per (cell, case, severity, role, seed); sensors are a dimension inside.


rule simulate_passage:
    output:
        PASSAGE,
    log:
        f"{LOGS}/simulate/{{cell}}/{{case}}/{{severity}}/{{role}}/{{seed}}.log",
    benchmark:
        f"{BENCH}/simulate/{{cell}}/{{case}}/{{severity}}/{{role}}/{{seed}}.tsv"
    conda:
        "../envs/vbishm.yaml"
    threads: 1
    resources:
        mem_mb=max(400, int(SIZE.job_memory_mb)),
        runtime=5,
    params:
        physics=physics_params,
        damage=damage_params,
        study_seed=config["observations"]["seed"],
        code=CODE["simulate"],
    script:
        "../scripts/simulate_passage.py"


rule passages:
    input:
        all_cells(PASSAGE),
