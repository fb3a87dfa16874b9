# Local runs: `snakemake -j2` picks this profile up by itself.
scheduler: greedy          # the ILP scheduler is slow on thousands of small jobs
rerun-incomplete: true     # an interrupted run resumes cleanly
printshellcmds: false
show-failed-logs: true
keep-going: false
latency-wait: 5
default-resources:
  mem_mb: 500
  runtime: 10
