# Stage 3b: a measured study's unknown records (or a simulated timeline's test passages, the
# damage from monitoring.onset), in order, against the healthy baseline: monitoring.nc,
# monitoring.csv and the control chart.


rule monitor:
    input:
        unpack(monitor_input),
    output:
        monitoring=results("monitoring.nc"),
        summary=results("monitoring.csv"),
    log:
        results("logs/monitor.log"),
    benchmark:
        results("benchmarks/monitor.tsv")
    conda:
        "../envs/vbishm.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        detection=detection_settings(PLAN),
        monitoring=canonical(config["monitoring"]),
        records=PLAN.monitored_records(),
        onset=PLAN.onset(),
        code=CODE["monitor"],
    script:
        "../scripts/monitor.py"


rule plot_monitoring:
    input:
        results("monitoring.nc"),
    output:
        monitoring=report(
            results("figures/monitoring.png"),
            caption=figures_table.caption_template("monitoring"),
            labels={"figure": "monitoring"},
            category="Monitoring",
        ),
        monitoring_caption=results("figures/monitoring.rst"),
    log:
        results("logs/plots/monitoring.log"),
    conda:
        "../envs/vbishm.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        style=canonical(config["plots"]),
        code=CODE["plot_monitoring"],
    script:
        "../scripts/plot_monitoring.py"
