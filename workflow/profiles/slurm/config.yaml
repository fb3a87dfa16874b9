# SLURM: `snakemake --profile workflow/profiles/slurm` (pip install snakemake-executor-plugin-slurm).
# Every rule declares threads, mem_mb and runtime; edit the partition/account for your site.
executor: slurm
jobs: 200
scheduler: greedy
rerun-incomplete: true
printshellcmds: false
latency-wait: 60
default-resources:
  slurm_partition: "standard"
  mem_mb: 500
  runtime: 10
