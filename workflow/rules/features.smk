# Stage 2: every feature family's file per passage (the ARIMA fits, the quasi-static deflection,
# each plug-in's features; vbishm.features.families), jobs per passage or per bundle, as stage 1.
# Then each state's stores: its passages of each family gathered into one file, which detection reads.


for family in PLAN.families:
    for bundle in PLAN.bundles():

        rule:
            name:
                f"{family.stage}{bundle.suffix}"
            input:
                bundle.outputs(results(PASSAGE)),
            output:
                bundle.outputs(results(per_passage(family.folder))),
            log:
                bundle.log(passage_log(family.folder)),
            benchmark:
                bundle.log(passage_benchmark(family.folder))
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
                **({"physics": physics_params} if family.needs_physics else {}),
                # a plug-in's name, version and source digest: an edit reruns its stage
                **(
                    {"plugin": plugin_code(family), "name": family.name}
                    if family.plugin
                    else {}
                ),
                settings=canonical(family.settings(config)),
                script=family.job_script,
                code=CODE[family.job_script],
            # the path is read again when the job runs, after the loop: by its own params
            script:
                "../scripts/{params.script}.py"


# on a cluster a state's gather runs where Snakemake runs: a few ms a file, against the 5-10 s a
# cluster job costs before its script starts
localrules:
    gather_state,


rule gather_state:
    input:
        unpack(store_input),
    output:
        **{
            f.folder: results(per_state(f.folder))
            for f in PLAN.families
            if not f.plugin
        },
    log:
        state_log("stores"),
    benchmark:
        state_benchmark("stores")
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


# a plug-in's stores: a gather of its own, so that a broken plug-in stops nothing of the others
for family in PLAN.plugin_families:

    rule:
        name:
            f"gather_{family.folder}"
        input:
            unpack(plugin_store_input(family.folder)),
        output:
            **{family.folder: results(per_state(family.folder))},
        log:
            state_log(f"stores_{family.folder}"),
        localrule: True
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
        [PLAN.all_cells(per_passage(f.folder)) for f in PLAN.families],
        [PLAN.stores(per_state(f.folder)) for f in PLAN.families],


rule order_selection:
    input:
        PLAN.files(
            PASSAGE,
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
