# vbishm: a parameter study of bridge damage detection from vehicle-induced vibration.
#   snakemake -j2                                  the default study (config/config.yaml)
#   snakemake -j2 --configfile config/paper.yaml   the seed paper's study
# Named targets: passages, features, detection, all (default).

from snakemake.utils import min_version

min_version("8.0")


# a study given with --configfile stands alone: merged into the default study it would
# inherit the default's damage cases and sensors (--config key=value still edits the default)
if not workflow.overwrite_configfiles:

    configfile: "config/config.yaml"


# the report's first screen: the study's answer (results/<study>/report.rst, written by the run)
report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"


# who owns the results folder (results/<study>/study.yaml); at the end, the answer per state
onstart:
    guards.record_run(config, PLAN.results, workflow)


onsuccess:
    print(closing.headline(PLAN.results))


wildcard_constraints:
    cell=r"[A-Za-z0-9_.=,+-]+",
    case=r"[A-Za-z][A-Za-z0-9_-]*",
    severity=r"[0-9.]+|nan",
    role="baseline|test",
    seed=r"[0-9]+",


# a study's passages are simulated, or ingested from measured records (source: measured)
if PLAN.measured:

    include: "workflow/rules/ingest.smk"

else:

    include: "workflow/rules/simulate.smk"


include: "workflow/rules/features.smk"
include: "workflow/rules/detection.smk"
include: "workflow/rules/monitoring.smk"
include: "workflow/rules/plots.smk"


# every stored file is a target too: a job (or the scrub, python -m vbishm.verify) that moved a
# bad file aside leaves it missing, and Snakemake does not regenerate a missing intermediate
# file whose aggregate is up to date
rule all:
    default_target: True
    input:
        # the records too, unless they are dropped once fitted (keep_records: false)
        rules.passages.input if config["keep_records"] else [],
        rules.features.input,
        results("order_selection.csv"),
        PLAN.cell_outputs,
        rules.detection.input,
        PLAN.figures,
        PLAN.captions,
        PLAN.in_sample_outputs,
        results("report.rst"),
        PLAN.monitoring,
        PLAN.plugin_outputs,
