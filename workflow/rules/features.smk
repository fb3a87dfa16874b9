# Stage 2: one ARIMA fit per sensor of every passage file, one feature file per passage.


rule fit_features:
    input:
        PASSAGE,
    output:
        FEATURE,
    log:
        f"{LOGS}/features/{{cell}}/{{case}}/{{severity}}/{{role}}/{{seed}}.log",
    benchmark:
        f"{BENCH}/features/{{cell}}/{{case}}/{{severity}}/{{role}}/{{seed}}.tsv"
    conda:
        "../envs/vbishm.yaml"
    threads: 1
    resources:
        mem_mb=400,
        runtime=5,
    params:
        arima=canonical(config["features"]["arima"]),
        code=CODE["features"],
    script:
        "../scripts/fit_features.py"


rule features:
    input:
        all_cells(FEATURE),
        all_cells(DEFLECTION) if DEFLECTION_ON else [],


rule order_selection:
    input:
        expand_keys(
            PASSAGE,
            baseline_keys()[: config["features"]["order_selection"]["records"]],
            next(iter(CELLS)),
        ),
    output:
        f"{RESULTS}/order_selection.csv",
    log:
        f"{LOGS}/order_selection.log",
    benchmark:
        f"{BENCH}/order_selection.tsv"
    conda:
        "../envs/vbishm.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=20,
    params:
        selection=canonical(config["features"]["order_selection"]),
        sensor=config["detection"]["existence_sensor"],
        engine=config["features"]["arima"]["engine"],
        code=CODE["features"],
    script:
        "../scripts/order_selection.py"


rule deflection_features:
    input:
        PASSAGE,
    output:
        DEFLECTION,
    log:
        f"{LOGS}/deflection/{{cell}}/{{case}}/{{severity}}/{{role}}/{{seed}}.log",
    benchmark:
        f"{BENCH}/deflection/{{cell}}/{{case}}/{{severity}}/{{role}}/{{seed}}.tsv"
    conda:
        "../envs/vbishm.yaml"
    threads: 1
    resources:
        mem_mb=400,
        runtime=5,
    params:
        deflection=canonical(config["features"]["deflection"]),
        physics=physics_params,
        code=CODE["deflection"],
    script:
        "../scripts/deflection_features.py"
