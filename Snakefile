# vbishm: a parameter study of bridge damage detection from vehicle-induced vibration.
#   snakemake -j2                                  the default study (config/config.yaml)
#   snakemake -j2 --configfile config/paper.yaml   the seed paper's study
# Named targets: passages, features, detection, all (default).

from snakemake.utils import min_version

min_version("8.0")


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/features.smk"
include: "workflow/rules/detection.smk"
include: "workflow/rules/plots.smk"


rule all:
    input:
        DETECTION,
        SUMMARY,
        FIGURES,
    default_target: True
