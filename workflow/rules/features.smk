# Stage 2: one ARIMA fit per sensor of every passage file, one feature file per passage.


rule fit_features:
    input:
        PASSAGE,
    output:
        FEATURE,
    params:
        arima=config["features"]["arima"],
    log:
        LOGS + "/features/{case}/{severity}/{role}/{seed}.log",
    benchmark:
        BENCH + "/features/{case}/{severity}/{role}/{seed}.tsv"
    threads: 1
    resources:
        mem_mb=400,
        runtime=5,
    script:
        "../scripts/fit_features.py"


rule features:
    input:
        expand_keys(FEATURE, passage_keys()),


rule order_selection:
    input:
        expand_keys(
            PASSAGE,
            baseline_keys()[: config["features"]["order_selection"]["records"]],
        ),
    output:
        RESULTS + "/order_selection.csv",
    params:
        selection=config["features"]["order_selection"],
        sensor=config["detection"]["existence_sensor"],
        engine=config["features"]["arima"]["engine"],
    log:
        LOGS + "/order_selection.log",
    benchmark:
        BENCH + "/order_selection.tsv"
    threads: 1
    resources:
        mem_mb=500,
        runtime=20,
    script:
        "../scripts/order_selection.py"
