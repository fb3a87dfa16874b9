# Stage 3: the feature files of a cell -> its detection file and summary; grid studies
# also gather every cell into detectability.nc.


rule detect:
    input:
        unpack(detect_input),
    output:
        detection=results("detection.nc"),
        summary=results("summary.csv"),
    log:
        results("logs/detect.log"),
    benchmark:
        results("benchmarks/detect.tsv")
    conda:
        "../envs/vbishm.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        states=[st.as_dict() for st in PLAN.states],
        detection=detection_settings(PLAN),
        upstream=upstream_params,
        # measured states have as many records as were measured: shorter ones are padded
        pad=PLAN.measured,
        excluded=PLAN.records.excluded_text() if PLAN.measured else [],
        code=CODE["detect"],
    script:
        "../scripts/detect.py"


use rule detect as detect_cell with:
    output:
        detection=results("cells/{cell}/detection.nc"),
        summary=results("cells/{cell}/summary.csv"),
    log:
        results("logs/detect/{cell}.log"),
    benchmark:
        results("benchmarks/detect/{cell}.tsv")


use rule detect as detect_in_sample with:
    output:
        detection=results("in_sample/detection.nc"),
        summary=results("in_sample/summary.csv"),
    log:
        results("logs/detect_in_sample.log"),
    benchmark:
        results("benchmarks/detect_in_sample.tsv")
    params:
        states=[st.as_dict() for st in PLAN.states],
        # the paper's protocol: the reference passages are the scored healthy ones
        detection=detection_settings(PLAN, in_sample=True),
        upstream=upstream_params,
        pad=PLAN.measured,
        excluded=PLAN.records.excluded_text() if PLAN.measured else [],
        code=CODE["detect"],


# each plug-in family's detection: the built-in detection (Mahalanobis with the study's
# compensation, vbishm.detection.dataset.build) on its features, in a job of its own, so that a
# broken plug-in leaves the built-in families' results complete (run with -k to let them finish);
# in a grid study one per cell, gathered into its own detectability map
for family in PLAN.plugin_families:
    where = "cells/{cell}/" if PLAN.grid else ""

    rule:
        name:
            f"detect_{family.name}"
        input:
            unpack(plugin_detect_input(family)),
        output:
            detection=results(f"{where}plugins/{family.name}/detection.nc"),
            summary=results(f"{where}plugins/{family.name}/summary.csv"),
        log:
            results(f"logs/{where}detect_{family.name}.log"),
        conda:
            "../envs/vbishm.yaml"
        threads: 1
        resources:
            mem_mb=2000,
            runtime=30,
        params:
            states=[st.as_dict() for st in PLAN.states],
            detection=detection_settings(PLAN),
            upstream=upstream_params,
            pad=PLAN.measured,
            folder=family.folder,
            plugin=plugin_code(family),
            detector=plugins.detector_identity(config, family.name),
            plugin_key=family.name,
            code=CODE["detect_plugin"],
        script:
            "../scripts/detect_plugin.py"

    if PLAN.grid:

        rule:
            name:
                f"detectability_{family.name}"
            input:
                [
                    results(f"cells/{c}/plugins/{family.name}/detection.nc")
                    for c in PLAN.cells
                ],
            output:
                results(f"plugins/{family.name}/detectability.nc"),
            log:
                results(f"logs/detectability_{family.name}.log"),
            localrule: True
            conda:
                "../envs/vbishm.yaml"
            threads: 1
            resources:
                mem_mb=1000,
                runtime=10,
            params:
                labels=list(PLAN.cells),
                overrides=[canonical(v) for v in PLAN.cells.values()],
                settings=[
                    expected_settings(
                        PLAN, f"cells/{c}/plugins/{family.name}/detection.nc"
                    )
                    for c in PLAN.cells
                ],
                code=CODE["detectability"],
            script:
                "../scripts/detectability.py"


rule detectability:
    input:
        expand(results("cells/{cell}/detection.nc"), cell=list(PLAN.cells)),
    output:
        results("detectability.nc"),
    log:
        results("logs/detectability.log"),
    conda:
        "../envs/vbishm.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        labels=list(PLAN.cells),
        overrides=[canonical(v) for v in PLAN.cells.values()],
        # each cell's file is checked to be the study's
        settings=[
            expected_settings(PLAN, f"cells/{c}/detection.nc") for c in PLAN.cells
        ],
        code=CODE["detectability"],
    script:
        "../scripts/detectability.py"


rule detection:
    input:
        (
            [results("detectability.nc")]
            if PLAN.grid
            else [results("detection.nc"), results("summary.csv")]
        ),
        PLAN.in_sample_outputs[:2],
