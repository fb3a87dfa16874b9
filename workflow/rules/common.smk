# The study's plan (vbishm.study.plan, built from the validated config) and the input functions over it.

import os
import sys

from snakemake.utils import validate

# the jobs and this Snakefile use the library of this checkout (guards.use_library)
LIBRARY = os.path.join(workflow.basedir, "workflow")
sys.path.insert(0, LIBRARY)
from vbishm.pipeline import closing, digests, guards
from vbishm.study.checks import config_file, messages, plugins
from vbishm.outputs import figures as figures_table
from vbishm.study import layout
from vbishm.study.identity import detection_settings, expected_settings
from vbishm.study.plan import NOMINAL, Plan, canonical

guards.use_library(LIBRARY)
for _path in getattr(workflow, "configfiles", []) or []:
    config_file.check_config_file(_path)
config_file.prepare_config(config)
try:
    validate(config, "../schemas/config.schema.yaml", set_default=True)
except Exception as err:
    raise messages.schema_error(err) from None
# the study checked (every key, before any job) and its results folder guarded, then planned
SIZE = guards.check_study(config, f"results/{config['study']}", workflow)
PLAN = Plan.from_config(config)
# each job script's code digest: editing a module reruns the jobs whose scripts import it (kept
# in .snakemake/ while no source changes: reading the imports is 0.6 s of every start)
CODE = digests.digests(".snakemake/vbishm/code_digests.json")
# the passage stages' group: on a cluster a bundle's jobs of every stage are one cluster job
# (simulate.smk says why); local runs ignore groups
PASSAGE_GROUP = "passages"
# the study's paths, written once (vbishm.study.layout), relative to results/<study>: each rule
# names its files by these, each feature family's by its folder (vbishm.features.families)
PASSAGE = layout.PASSAGE


def per_passage(folder):
    """The per-passage files under ``folder`` (``passages``, a family's folder)."""
    return layout.per_passage(folder)


def per_state(folder):
    """A state's store under a family's ``folder``."""
    return layout.per_state(folder)


def passage_log(stage):
    """A per-passage job's log: ``logs/<stage>/...``."""
    return results(layout.stage_log(stage))


def passage_benchmark(stage):
    """A per-passage job's benchmark: ``benchmarks/<stage>/...``."""
    return results(layout.stage_benchmark(stage))


def state_log(stage):
    """A state's job's log: ``logs/<stage>/<cell>/<case>/<severity>/<role>.log``."""
    return results(layout.per_state(f"logs/{stage}", ".log"))


def state_benchmark(stage):
    """A state's job's benchmark."""
    return results(layout.per_state(f"benchmarks/{stage}", ".tsv"))


def results(path):
    """A file of the study: ``path`` under results/<study>."""
    return PLAN.path(path)


def records(paths):
    """Passage files: kept, or with ``keep_records: false`` temporary (made again on demand)."""
    return paths if config["keep_records"] else temp(paths)


def figures(folder, category, names=None):
    """A detection file's figures by name (``names``; the study's detection figures where
    None), each in the report under its own caption template, and (``<name>_caption``) the
    captions the job writes with them: one job draws them all.
    """
    out = {}
    for name in PLAN.detection_figures if names is None else names:
        caption = figures_table.caption_template(name)
        png = results(f"{folder}/{name}.png")
        out[name] = report(
            png, caption=caption, labels={"figure": name}, category=category
        )
        out[f"{name}_caption"] = results(f"{folder}/{name}.rst")
    return out


def physics_params(wildcards):
    """Everything a passage depends on except its damage state and index: the cell's config."""
    return PLAN.physics(wildcards.cell)


def damage_params(wildcards):
    """Only the passage's own state, so adding a case or severity reruns nothing else."""
    return PLAN.damage(wildcards.case, wildcards.severity)


def record(wildcards):
    """A measured record's manifest row, by the path it is written to."""
    return PLAN.record(PLAN.key(wildcards))


def upstream_params(wildcards):
    """The settings upstream of a cell's detection, stored in its attributes."""
    return PLAN.upstream(getattr(wildcards, "cell", NOMINAL))


def store_input(wildcards):
    """A state's per-passage files of both families, gathered into its stores."""
    return PLAN.store_inputs(**dict(wildcards.items()))


def plugin_store_input(folder):
    """A plug-in family's per-passage files of a state, for its own gather job."""

    def inputs(wildcards):
        return PLAN.store_inputs(**dict(wildcards.items()), plugin=folder)

    return inputs


def detect_input(wildcards):
    """A cell's baseline and test stores of both families (grouped by state in the job)."""
    return PLAN.detection_inputs(getattr(wildcards, "cell", NOMINAL))


def plugin_detect_input(family):
    """A plug-in family's baseline and test stores of a cell, for its own detect job."""

    def inputs(wildcards):
        return PLAN.plugin_detection_inputs(family, getattr(wildcards, "cell", NOMINAL))

    return inputs


def monitor_input(wildcards):
    """The healthy baseline's stores and the monitored records' feature files, in order."""
    return PLAN.monitoring_inputs()


def plugin_code(family):
    """A plug-in's name, version, distribution and source digest (vbishm.plugins.run.identity):
    a parameter of its jobs, so that an edit of its code reruns its stage and its detection.
    """
    return plugins.plugin_identity(config, family.name)


def aggregate_settings(wildcards, input):
    """The settings digest the job's detection or detectability input must carry."""
    return expected_settings(PLAN, os.path.relpath(input[0], PLAN.results))
