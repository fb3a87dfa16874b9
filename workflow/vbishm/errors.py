"""Errors raised for bad input: each names the parameter and the offending value."""

from __future__ import annotations


class StudyError(ValueError):
    """A study that must not start; the message says why and what to do."""


class ParameterError(ValueError):
    """A physical or study parameter is out of its allowed range.

    Parameters
    ----------
    name : str
        Dotted config key, e.g. ``"bridge.span"``.
    value : object
        The offending value.
    allowed : str
        What would have been accepted, in words.
    """

    def __init__(self, name: str, value: object, allowed: str):
        self.name = name
        self.value = value
        self.allowed = allowed
        super().__init__(f"{name} = {value!r} is invalid: must be {allowed}")


def require_positive(name: str, value: float) -> None:
    """Raise :class:`ParameterError` unless ``value`` is a finite number > 0."""
    try:
        ok = float(value) > 0 and float(value) < float("inf")
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ParameterError(name, value, "a finite number > 0")


def require_nonnegative(name: str, value: float) -> None:
    """Raise :class:`ParameterError` unless ``value`` is a finite number >= 0."""
    try:
        ok = float(value) >= 0 and float(value) < float("inf")
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ParameterError(name, value, "a finite number >= 0")
