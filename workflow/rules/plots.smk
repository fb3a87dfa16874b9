# Stage 4: figures, drawn from the detection file (and one passage pair for the overview).

FIGURES = [
    RESULTS + f"/figures/{name}.png"
    for name in ("existence", "location", "severity", "passage_overview", "order_selection")
]


rule plot_detection:
    input:
        DETECTION,
    output:
        report(
            RESULTS + "/figures/{figure}.png",
            caption="../report/{figure}.rst",
            category="Detection",
        ),
    wildcard_constraints:
        figure="existence|location|severity",
    params:
        style=config["plots"],
    log:
        LOGS + "/plots/{figure}.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/plot_detection.py"


rule plot_passage_overview:
    input:
        healthy=PASSAGE.format(case=HEALTHY, severity="0", role="test", seed=seed_label(0)),
        damaged=(
            PASSAGE.format(case=CASES[0], severity=SEVERITIES[-1], role="test", seed=seed_label(0))
            if CASES and SEVERITIES
            else []
        ),
    output:
        report(
            RESULTS + "/figures/passage_overview.png",
            caption="../report/passage_overview.rst",
            category="Simulation",
        ),
    params:
        bridge=config["bridge"],
        sensor=config["detection"]["existence_sensor"],
        style=config["plots"],
    log:
        LOGS + "/plots/passage_overview.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/plot_passage_overview.py"


rule plot_order_selection:
    input:
        RESULTS + "/order_selection.csv",
    output:
        report(
            RESULTS + "/figures/order_selection.png",
            caption="../report/order_selection.rst",
            category="Features",
        ),
    params:
        order=config["features"]["arima"]["order"],
        style=config["plots"],
    log:
        LOGS + "/plots/order_selection.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/plot_order_selection.py"
