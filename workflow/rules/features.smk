# Stage 2: one ARIMA fit per sensor of every passage file, one feature file per passage, and the
# quasi-static deflection file per passage; jobs per passage or per bundle, as stage 1. Then
# each state's stores: its passages of each family gathered into one file, which detection reads.


for bundle in PLAN.bundles():

    rule:
        name:
            f"fit_features{bundle.suffix}"
        input:
            bundle.outputs(
                results("passages/{cell}/{case}/{severity}/{role}/{seed}.nc")
            ),
        output:
            bundle.outputs(
                results("features/{cell}/{case}/{severity}/{role}/{seed}.nc")
            ),
        log:
            bundle.log(
                results("logs/features/{cell}/{case}/{severity}/{role}/{seed}.log")
            ),
        benchmark:
            bundle.log(
                results(
                    "benchmarks/features/{cell}/{case}/{severity}/{role}/{seed}.tsv"
                )
            )
        wildcard_constraints:
            **bundle.constraints(),
        group:
            PASSAGE_GROUP
        conda:
            "../envs/vbishm.yaml"
        threads: 1
        resources:
            mem_mb=400,
            runtime=bundle.runtime(5),
        params:
            arima=canonical(config["features"]["arima"]),
            code=CODE["fit_features"],
        script:
            "../scripts/fit_features.py"

    rule:
        name:
            f"deflection_features{bundle.suffix}"
        input:
            bundle.outputs(
                results("passages/{cell}/{case}/{severity}/{role}/{seed}.nc")
            ),
        output:
            bundle.outputs(
                results("deflection/{cell}/{case}/{severity}/{role}/{seed}.nc")
            ),
        log:
            bundle.log(
                results("logs/deflection/{cell}/{case}/{severity}/{role}/{seed}.log")
            ),
        benchmark:
            bundle.log(
                results(
                    "benchmarks/deflection/{cell}/{case}/{severity}/{role}/{seed}.tsv"
                )
            )
        wildcard_constraints:
            **bundle.constraints(),
        group:
            PASSAGE_GROUP
        conda:
            "../envs/vbishm.yaml"
        threads: 1
        resources:
            mem_mb=400,
            runtime=bundle.runtime(5),
        params:
            deflection=canonical(config["features"]["deflection"]),
            physics=physics_params,
            code=CODE["deflection_features"],
        script:
            "../scripts/deflection_features.py"


# on a cluster a state's gather runs where Snakemake runs: a few ms a file, against the 5-10 s a
# cluster job costs before its script starts
localrules:
    gather_state,


rule gather_state:
    input:
        unpack(store_input),
    output:
        **(
            {"deflection": results("deflection/{cell}/{case}/{severity}/{role}.nc")}
            if PLAN.deflection
            else {}
        ),
        features=results("features/{cell}/{case}/{severity}/{role}.nc"),
    log:
        results("logs/stores/{cell}/{case}/{severity}/{role}.log"),
    benchmark:
        results("benchmarks/stores/{cell}/{case}/{severity}/{role}.tsv")
    conda:
        "../envs/vbishm.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        code=CODE["gather_state"],
    script:
        "../scripts/gather_state.py"


rule features:
    input:
        PLAN.all_cells("features/{cell}/{case}/{severity}/{role}/{seed}.nc"),
        (
            PLAN.all_cells("deflection/{cell}/{case}/{severity}/{role}/{seed}.nc")
            if PLAN.deflection
            else []
        ),
        PLAN.stores("features/{cell}/{case}/{severity}/{role}.nc"),
        (
            PLAN.stores("deflection/{cell}/{case}/{severity}/{role}.nc")
            if PLAN.deflection
            else []
        ),


rule order_selection:
    input:
        PLAN.files(
            "passages/{cell}/{case}/{severity}/{role}/{seed}.nc",
            PLAN.baseline_keys()[: config["features"]["order_selection"]["records"]],
            PLAN.overview_cell,
        ),
    output:
        results("order_selection.csv"),
    log:
        results("logs/order_selection.log"),
    benchmark:
        results("benchmarks/order_selection.tsv")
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
        code=CODE["order_selection"],
    script:
        "../scripts/order_selection.py"
