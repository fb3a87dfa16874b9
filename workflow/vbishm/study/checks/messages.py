"""A refused config's message in a few lines: the key, the nearest valid key, the allowed range.

The JSON schema's own message (through Snakemake) is the schema and the config dumped, about a
thousand lines, with the key on line four; :func:`schema_error` makes it the key, the value and
what is allowed, and keeps the full message in :data:`SCHEMA_LOG`.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from vbishm.errors import StudyError

SCHEMA_LOG = Path(".snakemake") / "vbishm" / "schema_error.txt"
"""Where a refused config's full schema message (the schema and the config dumped, about a
thousand lines) is kept, so that the terminal shows the key, the nearest valid key and the range."""


def schema_error(err: Exception) -> Exception:
    """The schema's error in at most ten lines: the key, the value, what is allowed (the nearest
    valid key for a misspelt one, the range for a number out of it), the full message kept in
    :data:`SCHEMA_LOG`; for a number YAML 1.1 read as text (``1.6e5``, an exponent without its
    sign), how to write it, where the schema's own message would only say that a string is not a
    number."""
    import re

    # Snakemake's error keeps the schema's as the exception it was raised during
    cause = err.__context__ if hasattr(err.__context__, "absolute_path") else None
    if cause is None:
        return err
    text = getattr(cause, "instance", None)
    if isinstance(text, str) and re.fullmatch(r"[-+]?(\d+\.?\d*|\.\d+)[eE]\d+", text.strip()):
        mantissa, exponent = re.split("[eE]", text.strip())
        return StudyError(
            f"Invalid config: {dotted(cause.absolute_path)} = {text!r} is text to YAML 1.1, not a number: "
            f"write {mantissa}e+{exponent} (an exponent with its sign) or {float(text):.1f}"
        )
    kept = ""
    try:
        SCHEMA_LOG.parent.mkdir(parents=True, exist_ok=True)
        SCHEMA_LOG.write_text(str(err))
        kept = f"\n  (the schema's full message: {SCHEMA_LOG})"
    except OSError:
        pass
    return StudyError(f"Invalid config: {describe_schema_error(cause)}{kept}")


def dotted(path) -> str:
    """A config key's path as a user writes it: ``damage.severities[1]``."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else f"{'.' if out else ''}{part}"
    return out or "(the config itself)"


def allowed_range(schema: Mapping[str, Any]) -> str:
    """A number's bounds in a schema as an interval: ``(0, 0.9]``, ``>= 1``."""
    low = schema.get("exclusiveMinimum", schema.get("minimum"))
    high = schema.get("exclusiveMaximum", schema.get("maximum"))
    left = "(" if "exclusiveMinimum" in schema else "["
    right = ")" if "exclusiveMaximum" in schema else "]"
    if low is not None and high is not None:
        return f"in {left}{low:g}, {high:g}{right}"
    if low is not None:
        return f"{'>' if left == '(' else '>='} {low:g}"
    return f"{'<' if right == ')' else '<='} {high:g}"


def _short(value: Any, width: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= width else text[: width - 3] + "..."


def describe_schema_error(cause) -> str:
    """One schema error (``jsonschema.ValidationError``) in a few lines a person reads."""
    import difflib

    key, kind, schema, value = dotted(cause.absolute_path), cause.validator, cause.schema, cause.instance
    if kind == "additionalProperties" and isinstance(value, Mapping):
        valid = sorted(schema.get("properties", {}))
        where = f" in {key}" if cause.absolute_path else ""
        lines = []
        for name in sorted(set(value) - set(valid), key=str):
            near = difflib.get_close_matches(str(name), valid, n=1, cutoff=0.6)
            lines.append(f"unknown key {name!r}{where}" + (f": did you mean {near[0]!r}?" if near else ""))
        listing = ", ".join(valid)
        if len(listing) > 200:
            listing = listing[:197] + "..."
        return "\n  ".join([*lines[:6], f"valid keys{where}: {listing}"])
    if kind in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
        why = f" ({schema['description']})" if schema.get("description") else ""
        return f"{key} = {_short(value)} is out of range: it must be {allowed_range(schema)}{why}"
    if kind == "enum":
        options = [str(o) for o in cause.validator_value]
        near = difflib.get_close_matches(str(value), options, n=1, cutoff=0.6)
        hint = f"; did you mean {near[0]!r}?" if near else ""
        return f"{key} = {_short(value)} is not one of {', '.join(options)}{hint}"
    if kind == "type":
        expected = cause.validator_value
        expected = " or ".join(expected) if isinstance(expected, list) else expected
        return f"{key} = {_short(value)} must be of type {expected}"
    if kind == "required":
        return f"{key}: {cause.message}"
    return f"{key} = {_short(value)}: {_short(cause.message, 300)}"
