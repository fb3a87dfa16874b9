"""vbishm: parameter studies of bridge damage detection from vehicle-induced vibration.

The folders are the floors, bottom first; a module imports only from its own floor or
below, and no import runs in a circle (``tests/test_house.py`` and
``tests/test_layout_of_the_house.py`` check both from the import statements, those under
``TYPE_CHECKING`` and inside functions included). Each package's one job is in its
``__init__`` docstring; ``docs/architecture.md`` says where to change what.
"""

FLOORS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("foundations", ("constants", "errors", "states", "records", "provenance", "streams")),
    ("the simulation", ("simulation",)),
    ("files", ("files",)),
    ("measured records", ("measured",)),
    ("features", ("features",)),
    ("detection's shared types and statistics", ("detection",)),
    ("each family's detection, siblings", ("detection.arima", "detection.deflection")),
    ("the detection dataset over every family", ("detection.dataset",)),
    ("methods of a user's own: the plug-in contracts", ("plugins",)),
    ("outputs", ("outputs",)),
    (
        "the study, before any job",
        ("study", "measured.study", "measured.export", "measured.split", "measured.logger_export"),
    ),
    ("the pipeline, while Snakemake runs", ("pipeline",)),
    ("commands", ("verify", "design")),
)
"""(floor, its modules and packages under ``vbishm``); the longest name that matches places a
module (``measured.study`` checks a config: it sits on the study's floor, not its package's)."""
