"""From a study config (the contract's YAML, as a dict) to the library's parameter objects.

The JSON schema (``workflow/schemas/config.schema.yaml``) checks names, types
and simple ranges; the checks here are those that need more than one key
(sensors inside the span, a damage zone that covers an element, sampling rate
vs time step, enough baseline passages...). Both run before any job starts.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from .bridge import Bridge, DamageZone, damaged_length
from .errors import ParameterError
from .features import ArimaSpec
from .passage import Operation, PassageSetup, Simulation
from .roughness import Roughness
from .vehicle import MODELS, model_keys

HEALTHY = "healthy"
OPERATION_KEYS = ("speed", "speed_variation", "mass_variation")


def bridge(cfg: Mapping[str, Any]) -> Bridge:
    return Bridge(**dict(cfg["bridge"]))


def vehicle(cfg: Mapping[str, Any]):
    """The vehicle model; keys that belong to other models are ignored."""
    section = dict(cfg["vehicle"])
    name = section.get("model", "half_car")
    if name not in MODELS:
        raise ParameterError("vehicle.model", name, f"one of {sorted(MODELS)}")
    kwargs = {}
    for key in model_keys(name):
        if key in section:
            value = section[key]
            kwargs[key] = tuple(value) if isinstance(value, list) else value
    return MODELS[name](**kwargs)


def operation(cfg: Mapping[str, Any]) -> Operation:
    section = cfg["vehicle"]
    return Operation(**{k: section[k] for k in OPERATION_KEYS if k in section})


def roughness(cfg: Mapping[str, Any]) -> Roughness:
    """The roughness level is ``k``, ``iso_class`` or ``smooth``; k = 3 when none is given."""
    section = dict(cfg["roughness"])
    section.setdefault("k", None)
    if section["k"] is None and section.get("iso_class") is None and not section.get("smooth"):
        section["k"] = 3.0
    if "spatial_frequency" in section:
        section["spatial_frequency"] = tuple(section["spatial_frequency"])
    return Roughness(**section)


def passage_setup(cfg: Mapping[str, Any]) -> PassageSetup:
    """Everything that defines a passage except the damage state and the seed."""
    return PassageSetup(
        bridge=bridge(cfg),
        vehicle=vehicle(cfg),
        operation=operation(cfg),
        roughness=roughness(cfg),
        simulation=Simulation(**dict(cfg["simulation"])),
        sensors=tuple(cfg["sensors"]),
    )


def arima_spec(cfg: Mapping[str, Any]) -> ArimaSpec:
    section = dict(cfg["features"]["arima"])
    section["order"] = tuple(section.get("order", (3, 0, 2)))
    return ArimaSpec(**section)


def case_geometry(cfg: Mapping[str, Any], case: str) -> tuple[list[float], float]:
    """(centres, length) of a damage case.

    A case is a centre (m), a list of centres (several zones of ``damage.length``),
    or ``{centre: c or [c, ...], length: m}`` with its own length.
    """
    cases = cfg["damage"]["cases"]
    if case not in cases:
        raise ParameterError("damage case", case, f"one of {sorted(cases)} or {HEALTHY!r}")
    spec = cases[case]
    length = float(cfg["damage"]["length"])
    if isinstance(spec, Mapping):
        length = float(spec.get("length", length))
        spec = spec["centre"]
    centres = list(spec) if isinstance(spec, list | tuple) else [spec]
    return [float(c) for c in centres], length


def damage_zones(cfg: Mapping[str, Any], case: str, severity: float) -> list[DamageZone]:
    """The damage state of (case, severity): one zone per centre of the case."""
    if case == HEALTHY:
        return []
    centres, length = case_geometry(cfg, case)
    return [DamageZone(c, length, float(severity)) for c in centres]


def apply_overrides(cfg: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of ``cfg`` with dotted keys replaced (``{"simulation.noise_ratio": 0.05}``)."""
    import copy

    out = copy.deepcopy(dict(cfg))
    for dotted, value in overrides.items():
        *parents, leaf = dotted.split(".")
        node = out
        for key in parents:
            if not isinstance(node.get(key), dict):
                raise ParameterError("grid", dotted, "a dotted key of an existing config section")
            node = node[key]
        node[leaf] = value
    return out


GRID_SECTIONS = ("bridge", "vehicle", "roughness", "simulation")


def grid_cells(cfg: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """Cell label -> overrides for every combination of the ``grid`` values.

    Without a grid the study is one cell, ``nominal``. Labels read like
    ``noise_ratio=0.05,speed_variation=0.1`` (the last part of each key).
    """
    import itertools

    grid = cfg.get("grid") or {}
    if not grid:
        return {"nominal": {}}
    keys = list(grid)
    for key in keys:
        if key.split(".")[0] not in GRID_SECTIONS or "." not in key:
            raise ParameterError("grid", key, f"a dotted key in one of {GRID_SECTIONS}")
    cells = {}
    for combo in itertools.product(*(grid[k] for k in keys)):
        label = ",".join(f"{k.split('.')[-1]}={v:g}" for k, v in zip(keys, combo, strict=True))
        cells[label] = dict(zip(keys, combo, strict=True))
    return cells


def states(cfg: Mapping[str, Any]) -> list[tuple[str, float]]:
    """(case, severity) of every tested state: the healthy one first."""
    out = [(HEALTHY, 0.0)]
    for case in cfg["damage"]["cases"]:
        out.extend((case, float(s)) for s in cfg["damage"]["severities"])
    return out


def validate(cfg: Mapping[str, Any]) -> None:
    """Build every object a study needs, so a bad config fails before any job runs.

    Raises
    ------
    ParameterError
        Naming the key and the allowed values.
    """
    cells = grid_cells(cfg)
    for overrides in cells.values():
        passage_setup(apply_overrides(cfg, overrides))
    setup = passage_setup(cfg)
    spec = arima_spec(cfg)
    cases = cfg["damage"]["cases"]
    if HEALTHY in cases:
        raise ParameterError("damage.cases", HEALTHY, f"a case name other than {HEALTHY!r} (reserved)")
    for name in cases:
        if not str(name).replace("_", "").replace("-", "").isalnum():
            raise ParameterError("damage.cases", name, "a name of letters, digits, '_' or '-'")
    severities = [float(s) for s in cfg["damage"]["severities"]]
    if len(set(severities)) != len(severities):
        raise ParameterError("damage.severities", severities, "distinct values")
    for s in severities:
        if not 0 < s < 1:
            raise ParameterError("damage.severities", s, "in (0, 1)")
    for case in cases:
        zones = damage_zones(cfg, case, severities[0] if severities else 0.5)
        try:
            damaged = damaged_length(setup.bridge, zones)
        except ParameterError as exc:
            raise ParameterError(f"damage.cases.{case}", cases[case], exc.allowed) from None
        requested = sum(z.length for z in zones)
        if abs(damaged - requested) > 1e-6 * requested:
            import warnings

            warnings.warn(
                f"damage.cases.{case}: {requested:g} m requested but {damaged:g} m of girder is "
                f"damaged (every element whose centre lies in the zone; elements are "
                f"{setup.bridge.element_length:g} m). Align the zone edges with element "
                "boundaries, e.g. with bridge.n_elements.",
                stacklevel=2,
            )
    n_coef = len(spec.terms)
    obs = cfg["observations"]
    if obs["baseline"] <= n_coef:
        raise ParameterError(
            "observations.baseline",
            obs["baseline"],
            f"more than the {n_coef} ARIMA coefficients, or the covariance is singular",
        )
    det = cfg["detection"]
    in_sample = det.get("reference", "baseline") == "in_sample" or det.get("also_in_sample", False)
    if in_sample and obs["test"] <= n_coef:
        raise ParameterError(
            "observations.test",
            obs["test"],
            f"more than the {n_coef} ARIMA coefficients for the in-sample reference",
        )
    if float(det["existence_sensor"]) not in setup.sensors:
        raise ParameterError(
            "detection.existence_sensor",
            det["existence_sensor"],
            f"one of sensors {list(setup.sensors)}",
        )


def check_duplicate_keys(path: str) -> None:
    """Refuse a YAML file that repeats a key (e.g. two damage cases of one name).

    PyYAML keeps the last of repeated keys silently; a study would then lose a
    case without a word.
    """
    import yaml

    class Strict(yaml.SafeLoader):
        pass

    def construct(loader, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = loader.construct_object(key_node, deep=deep)
            if key in seen:
                raise ParameterError(
                    f"{path} line {key_node.start_mark.line + 1}", key, "a key that appears once"
                )
            seen.add(key)
        return yaml.SafeLoader.construct_mapping(loader, node, deep)

    Strict.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, construct)
    with open(path) as fh:
        yaml.load(fh, Loader=Strict)
