# SLURM: `snakemake --profile profiles/slurm` (pip install -e '.[cluster]').
# Snakemake also loads the workflow profile profiles/default, whose keys win where both set
# one; it sets only what suits both (scheduler, rerun-incomplete, show-failed-logs).
# Each key's reason is beside it; README "Running on a cluster" says what to adapt.
executor: slurm
jobs: 100                   # jobs queued or running at once; lower it to your site's MaxSubmitJobs
# a cluster job costs 5-10 s before its script starts (sbatch, then Snakemake twice: in the
# batch script and under srun): bundle one state's passages, 25 to a job, and run a bundle's
# simulation, fit and deflection as one cluster job (the rules' group "passages"), so that
# this is paid once for 25 passages. Adding one passage reruns the last bundle of each state.
config:
  - passages_per_job=25
# the cores one job may ask for. A group job asks for what its stages need side by side, up to
# this: one core runs a bundle's fit and deflection one after the other, where two would leave
# one idle while the passages are simulated. Jobs at once are limited by `jobs`, not by this;
# every rule is single-threaded (a rule given more threads would be held to this).
cores: 1
# no default-resources: every rule declares threads, mem_mb and runtime, and Snakemake evaluates
# profile defaults for every job (37 of the 76 s of a 20,000-passage dry run). Account and
# partition: sbatch reads them from the environment, e.g. `export SBATCH_ACCOUNT=my_project`
# (unset, the plugin asks sacctmgr and says "Unable to guess SLURM account"), and
# `export SBATCH_PARTITION=...` (unset: the site's default partition, which sinfo marks *).
# Or, at that cost, uncomment:
# default-resources:
#   slurm_account: "my_project"
#   slurm_partition: "standard"
retries: 1                  # a job lost to a node failure or a pre-emption gets a second try
rerun-incomplete: true      # a cancelled job's outputs are redone by the next run
latency-wait: 60            # shared filesystems (NFS, Lustre) show a job's outputs late
keep-going: true            # one failed passage does not stop the others; the run still fails
max-jobs-per-second: 5      # be gentle with slurmctld
# Without an accounting database (slurmdbd) sacct answers nothing and the run would wait
# forever: squeue sees a finished job for MinJobAge seconds (slurm.conf), which must be at
# least three polling intervals (300 s is safe), else the plugin falls back to sacct.
slurm-status-command: squeue
# the plugin's first check after 40 s (backing off to 180 s) dominates short jobs; polling
# from 3 s is one squeue call per check, for all of this run's jobs
slurm-init-seconds-before-status-checks: 3
