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


# each plug-in family's control chart: its distances from the healthy baseline, record by
# record, in a job of its own (a broken plug-in leaves the built-in chart complete)
if PLAN.monitored_keys():
    for family in PLAN.plugin_families:

        rule:
            name:
                f"monitor_{family.name}"
            input:
                **PLAN.monitoring_inputs(family),
            output:
                monitoring=results(f"plugins/{family.name}/monitoring.nc"),
                summary=results(f"plugins/{family.name}/monitoring.csv"),
            log:
                results(f"logs/monitor_{family.name}.log"),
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
                plugin=plugin_code(family),
                plugin_key=family.name,
                folder=family.folder,
                code=CODE["monitor_plugin"],
            script:
                "../scripts/monitor_plugin.py"

        rule:
            name:
                f"plot_monitoring_{family.name}"
            input:
                results(f"plugins/{family.name}/monitoring.nc"),
            output:
                monitoring=report(
                    results(f"plugins/{family.name}/figures/monitoring.png"),
                    caption=figures_table.caption_template("monitoring"),
                    labels={"figure": "monitoring"},
                    category=f"Plug-in family {family.name}",
                ),
                monitoring_caption=results(
                    f"plugins/{family.name}/figures/monitoring.rst"
                ),
            log:
                results(f"logs/plots/monitoring_{family.name}.log"),
            localrule: True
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
