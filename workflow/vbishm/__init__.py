"""vbishm: parameter studies of bridge damage detection from vehicle-induced vibration.

Floors, bottom first; a module imports only from its own floor or below, and no import
runs in a circle (``tests/test_house.py`` checks both from the import statements):
"""

FLOORS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("foundations", ("constants", "errors", "states", "records", "layout", "provenance", "digests")),
    (
        "models",
        ("bridge", "vehicle", "trucks", "traffic", "roughness", "environment", "sampling", "interaction"),
    ),
    ("files", ("files",)),
    (
        "sources of passages: the simulation and measured records, side by side",
        ("passage", "physics", "measured"),
    ),
    ("features", ("features",)),
    ("detection", ("detection",)),
    ("outputs", ("verdict", "front", "report", "plots")),
    (
        "the study and its workflow",
        (
            "grid",
            "size",
            "design",
            "measured.study",
            "measured.export",
            "physics_checks",
            "weather_checks",
            "config",
            "plan",
            "plan_outputs",
            "plan_identity",
            "plan_jobs",
            "guards",
            "config_errors",
            "closing",
            "coverage",
            "jobs",
            "io",
            "verify",
        ),
    ),
)
"""(floor, its modules and packages under ``vbishm``); the longest name that matches places a
module (``measured.study`` checks a config: it sits on the study's floor, not its package's)."""
