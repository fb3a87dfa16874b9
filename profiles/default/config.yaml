# Local runs: Snakemake 9 loads profiles/default/ beside the Snakefile by itself
# ("Using workflow specific profile profiles/default" at the top of every run).
scheduler: greedy          # the ILP scheduler is slow on thousands of small jobs
rerun-incomplete: true     # a killed run's half-made outputs are redone by the next plain run
printshellcmds: false
show-failed-logs: true     # a failed job's log is printed, not only its path
keep-going: false
latency-wait: 5
default-resources:
  mem_mb: 500
  runtime: 10
