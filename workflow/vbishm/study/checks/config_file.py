"""A config file's checks before the schema: its size, its YAML, every value, the implied keys.

Run while Snakemake parses the workflow, before the schema and the cross-key checks
(:mod:`vbishm.study.checks.cross_keys`); each failure names the file and line or the key.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from vbishm.errors import ParameterError, StudyError


def check_values(tree: Any, key: str = "") -> None:
    """Every number of a config finite, and every name and text exactly what it looks like.

    YAML reads ``.nan`` and ``.inf`` as numbers, which the schema's ranges let through (NaN
    compares false with every bound), and a quoted ``"D1\\n"`` or a study name with a trailing
    newline as a name, which the schema's patterns let through (``$`` matches before a final
    newline): refused here, naming the key, before any job.
    """
    import math
    import unicodedata

    def shown(text: str) -> bool:
        return text == text.strip() and not any(unicodedata.category(c) == "Cc" for c in text)

    if isinstance(tree, bool):
        return
    if isinstance(tree, float) and not math.isfinite(tree):
        raise ParameterError(key, tree, "a finite number")
    if isinstance(tree, str) and not shown(tree):
        raise ParameterError(key, tree, "text without control characters or surrounding spaces")
    if isinstance(tree, Mapping):
        for name, value in tree.items():
            inner = f"{key}.{name}" if key else str(name)
            if isinstance(name, str) and not shown(name):
                raise ParameterError(
                    key or "(a top-level key)",
                    name,
                    "a name without control characters or surrounding spaces",
                )
            check_values(value, inner)
    elif isinstance(tree, list | tuple):
        for i, value in enumerate(tree):
            check_values(value, f"{key}[{i}]")


MAX_CONFIG_BYTES = 1 << 20
"""A config file's largest size, bytes: the shipped ones are 1-8 kB; a 36 MB sensor list took
Snakemake's schema check minutes (its uniqueness test is quadratic)."""


MAX_CONFIG_NODES = 100_000
"""The most YAML nodes a config may hold once its aliases are expanded: nine nested lists of
nine aliases each (a "billion laughs") are 387 million, and the schema's message alone would
print them for hours."""


def check_config_bounds(path: str) -> None:
    """Refuse a config file too large, or whose aliases expand it beyond reason, before anything
    reads it further (the schema, Snakemake's messages): its size, then its node tree composed
    once (aliases shared, so in linear time) and counted as expanded."""
    import os

    import yaml

    size = os.path.getsize(path)
    if size > MAX_CONFIG_BYTES:
        raise ParameterError(path, f"{size:,} bytes", f"a config file of at most {MAX_CONFIG_BYTES:,} bytes")
    with open(path, "rb") as fh:
        root = yaml.compose(fh, Loader=yaml.SafeLoader)
    counted: dict[int, int] = {}

    def nodes(node) -> int:
        if id(node) in counted:
            return counted[id(node)]
        counted[id(node)] = 1  # a node that contains itself counts once
        if isinstance(node, yaml.SequenceNode):
            n = 1 + sum(nodes(v) for v in node.value)
        elif isinstance(node, yaml.MappingNode):
            n = 1 + sum(nodes(k) + nodes(v) for k, v in node.value)
        else:
            n = 1
        counted[id(node)] = n
        return n

    if root is not None and (n := nodes(root)) > MAX_CONFIG_NODES:
        raise ParameterError(
            path, f"{n:,} YAML nodes once its aliases (*name) are expanded", f"at most {MAX_CONFIG_NODES:,}"
        )


def check_duplicate_keys(path: str) -> None:
    """Refuse a YAML file that repeats a key (e.g. two damage cases of one name).

    PyYAML keeps the last of repeated keys silently; a study would then lose a
    case without a word. Tags that would build Python objects are refused by
    the safe loader; the message says so.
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
        try:
            yaml.load(fh, Loader=Strict)
        except yaml.constructor.ConstructorError as exc:
            mark = exc.problem_mark
            where = f"{path} line {mark.line + 1}" if mark else path
            raise ParameterError(
                where,
                exc.problem,
                "plain YAML (numbers, strings, lists, mappings): tags such as !!python/object are refused",
            ) from None


def check_config_file(path: str) -> None:
    """Duplicate keys and Python tags in a config file, before Snakemake reads it further."""
    try:
        check_config_bounds(path)
        check_duplicate_keys(path)
    except ParameterError as exc:
        raise StudyError(f"Invalid config: {exc}") from None


TOP_LEVEL_BOOLEANS = ("keep_records",)
"""Top-level switches, meant to be set with ``--config <key>=true|false``."""


def prepare_config(cfg: dict[str, Any]) -> None:
    """What a config implies before the schema fills its defaults (a measured study's sensors),
    and a campaign start written as a bare YAML date (``2025-06-01``), which YAML reads as a date,
    taken as the ISO text it is."""
    import datetime

    from vbishm.measured.study import prepare

    campaign = (cfg.get("environment") or {}).get("campaign") or {}
    if isinstance(campaign.get("start"), datetime.date):
        campaign["start"] = campaign["start"].isoformat()
    # --config keep_records=false arrives as text (Snakemake parses numbers there, not booleans)
    for key in TOP_LEVEL_BOOLEANS:
        if str(cfg.get(key)).lower() in ("true", "false"):
            cfg[key] = str(cfg[key]).lower() == "true"
    try:
        prepare(cfg)
    except ParameterError as exc:
        raise StudyError(f"Invalid config: {exc}") from None


def check_schema(cfg: dict[str, Any], schema: str) -> None:
    """The JSON schema's check, its defaults filled in, its errors as :func:`schema_error` gives them."""
    from snakemake.utils import validate

    from vbishm.study.checks.messages import schema_error

    try:
        validate(cfg, schema, set_default=True)
    except Exception as err:
        raise schema_error(err) from None
