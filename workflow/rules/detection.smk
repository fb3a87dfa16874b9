# Stage 3: every feature file of the study -> detection.nc and summary.csv.


rule detect:
    input:
        baseline=expand_keys(FEATURE, baseline_keys()),
        test=[expand_keys(FEATURE, test_keys(c, s)) for c, s in STATES],
    output:
        detection=DETECTION,
        summary=SUMMARY,
    params:
        states=[damage_state(c, s) for c, s in STATES],
        n_test=N_TEST,
        detection=config["detection"],
    log:
        LOGS + "/detect.log",
    benchmark:
        BENCH + "/detect.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    script:
        "../scripts/detect.py"


rule detection:
    input:
        DETECTION,
        SUMMARY,
