# Stage 1 of a measured study: one job per manifest record, read, checked and written as a passage
# file of the contract's schema (the simulation stage's paths), so that features and detection
# run unchanged. The records were checked when the workflow was planned (vbishm.study.plan).
# PASSAGE_GROUP (simulate.smk says why): on a cluster a bundle's records are ingested
# and fitted in one cluster job.


rule ingest_record:
    input:
        lambda wildcards: record(wildcards).path,
    output:
        records(results(PASSAGE)),
    log:
        passage_log("ingest"),
    benchmark:
        passage_benchmark("ingest")
    group:
        PASSAGE_GROUP
    conda:
        "../envs/vbishm.yaml"
    threads: 1
    resources:
        mem_mb=int(SIZE.job_memory_mb),
        runtime=5,
    params:
        # the record's row, not its place in the manifest: adding a record reruns only its jobs
        record=lambda wildcards: record(wildcards).as_dict(),
        state=damage_params,
        measured=PLAN.ingest_settings(),
        physics=PLAN.measured_physics(),
        # the shortest record the ARIMA order can be fitted to
        min_samples=PLAN.min_samples,
        study_seed=config["observations"]["seed"],
        code=CODE["ingest_record"],
    script:
        "../scripts/ingest_record.py"


rule passages:
    input:
        PLAN.all_cells(PASSAGE),
