# Stage 4: figures, drawn from the detection file(s) (and one passage pair for the overview).


# a figure takes a second or two: on a cluster it is drawn where Snakemake runs, not queued
localrules:
    plot_detection,
    plot_passage_overview,
    plot_order_selection,
    plot_monitoring,
    report_front,


rule plot_detection:
    input:
        # a grid study's figures map its detectability file
        results("detectability.nc" if PLAN.grid else "detection.nc"),
    output:
        **figures("figures", "Detection"),
    log:
        results("logs/plots/detection.log"),
    conda:
        "../envs/vbishm.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        figures=PLAN.detection_figures,
        style=canonical(config["plots"]),
        # another study's detection file is refused (moved aside and made again)
        settings=aggregate_settings,
        code=CODE["plot_detection"],
    script:
        "../scripts/plot_detection.py"


use rule plot_detection as plot_detection_in_sample with:
    input:
        results("in_sample/detection.nc"),
    output:
        **figures("figures/in_sample", "Detection (in-sample, the paper's protocol)"),
    log:
        results("logs/plots/in_sample/detection.log"),


# each plug-in family's detection file: the figures every family's distances give
for family in PLAN.plugin_families:

    rule:
        name:
            f"plot_{family.name}"
        input:
            # a grid study's: its detectability map (and no summary)
            PLAN.plugin_aggregate(family.name),
            summary=[] if PLAN.grid else results(f"plugins/{family.name}/summary.csv"),
        output:
            **figures(
                f"plugins/{family.name}/figures",
                f"Plug-in family {family.name}",
                PLAN.plugin_figures,
            ),
            # its table on the report's first screen (workflow/report/workflow.rst includes it)
            front=results(f"plugins/{family.name}/report.rst"),
        log:
            results(f"logs/plots/{family.name}.log"),
        localrule: True
        conda:
            "../envs/vbishm.yaml"
        threads: 1
        resources:
            mem_mb=500,
            runtime=5,
        params:
            name=family.name,
            figures=PLAN.plugin_figures,
            style=canonical(config["plots"]),
            settings=aggregate_settings,
            code=CODE["plot_detection"],
        script:
            "../scripts/plot_detection.py"


rule plot_passage_overview:
    input:
        **PLAN.overview_passages(),
    output:
        report(
            results("figures/passage_overview.png"),
            caption="../report/passage_overview.rst",
            category="Simulation",
        ),
    log:
        results("logs/plots/passage_overview.log"),
    conda:
        "../envs/vbishm.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        bridge=canonical(config["bridge"]),
        sensor=config["detection"]["existence_sensor"],
        style=canonical(config["plots"]),
        code=CODE["plot_passage_overview"],
    script:
        "../scripts/plot_passage_overview.py"


rule plot_order_selection:
    input:
        results("order_selection.csv"),
    output:
        report(
            results("figures/order_selection.png"),
            caption="../report/order_selection.rst",
            category="Features",
        ),
    log:
        results("logs/plots/order_selection.log"),
    conda:
        "../envs/vbishm.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        order=config["features"]["arima"]["order"],
        sensor=config["detection"]["existence_sensor"],
        style=canonical(config["plots"]),
        code=CODE["plot_order_selection"],
    script:
        "../scripts/plot_order_selection.py"


rule report_front:
    input:
        summary=[] if PLAN.grid else results("summary.csv"),
        detection=results("detectability.nc" if PLAN.grid else "detection.nc"),
        figures=[results(f"figures/{name}.png") for name in PLAN.front_figures],
        # a measured study's control chart, when it has unknown records
        monitoring=PLAN.monitoring[1:],
    output:
        # the first screen of `snakemake --report` (workflow/report/workflow.rst includes it)
        results("report.rst"),
    log:
        results("logs/plots/report_front.log"),
    conda:
        "../envs/vbishm.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        study=PLAN.study,
        baseline=len(PLAN.baseline_keys()),
        # a measured study's records, by role (the description says what was measured)
        measured=PLAN.measured_description(),
        settings=aggregate_settings,
        code=CODE["report_front"],
    script:
        "../scripts/report_front.py"
