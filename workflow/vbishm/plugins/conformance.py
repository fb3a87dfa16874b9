"""The conformance suite for plug-in authors: ``check_family(func)``, ``check_detector(cls)``.

Each check states what it asks of a plug-in; the first that fails raises
:class:`ConformanceError` naming the plug-in and the check. The built-in families and
detector pass it (``tests/test_plugins.py``), and so must a user's before it is registered
(``docs/extending.md``)::

    from vbishm.plugins.conformance import check_family
    check_family(my_family)            # synthetic passages, or give your own records
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace
from types import MappingProxyType
from typing import Any

import numpy as np

from vbishm.plugins.contract import Features, PluginError, Records
from vbishm.plugins.run import check_features, compute, info_of, under_global_seed


class ConformanceError(AssertionError):
    """A plug-in failed a check of the contract; the message names the plug-in and the check."""


def synthetic_records(n: int = 3, seconds: float = 20.0, rate: float = 100.0) -> list[Records]:
    """``n`` passages of three sensors: decaying 2 Hz and 8 Hz modes and white noise, from a
    fixed seed (the suite's own records; a family may need its own, given to the checks)."""
    rng = np.random.default_rng(8608)
    t = np.arange(0.0, seconds, 1.0 / rate)
    x = np.array([12.5, 25.0, 37.5])
    out = []
    for i in range(n):
        shape = np.sin(np.pi * x / 50.0)[:, None]
        acc = shape * (
            np.exp(-0.6 * t) * np.cos(2 * np.pi * 2.0 * t)
            + 0.3 * np.exp(-1.0 * t) * np.cos(2 * np.pi * 8.0 * t)
        )
        acc = acc + 0.02 * rng.standard_normal(acc.shape)
        disp = -acc / (2 * np.pi * 2.0) ** 2
        strain = 2e-5 * acc  # a gauge's m/m, of a bending record's shape
        # under the front wheel at 10 m/s: a point load's quasi-static line, x^2 (L - x)^2 in shape
        a = np.clip(10.0 * t, 0.0, 50.0)
        wheel = -1e-8 * a**2 * (50.0 - a) ** 2 + 1e-5 * np.random.default_rng([8608, i]).standard_normal(
            t.size
        )
        attrs = MappingProxyType({"observations.seed": 1, "role": "test", "seed": i, "bridge.span": 50.0})
        out.append(Records(t, x, acc, disp, 10.0, 50.0, attrs, strain=strain, wheel_deflection=wheel))
    return out


def _fail(name: str, check: str, why: str) -> None:
    raise ConformanceError(f"{name}: fails '{check}': {why}")


def _same(a: Features, b: Features) -> bool:
    return a.names == b.names and np.array_equal(a.values, b.values, equal_nan=True)


def check_family(
    family: Callable[..., Features],
    records: Sequence[Records] | None = None,
    params: dict[str, Any] | None = None,
) -> list[str]:
    """Run every check of the family contract on ``family``; the checks passed, in order.

    Parameters
    ----------
    family : callable
        A function declared with :func:`~vbishm.plugins.contract.feature_family`.
    records : sequence of Records, optional
        Passages to check it on (at least 2); :func:`synthetic_records` by default.
    params : dict, optional
        Its parameters, as ``features.plugins.<name>.params`` would give them.

    Raises
    ------
    ConformanceError
        At the first check that fails, naming it and why.
    """
    records, params = list(records or synthetic_records()), dict(params or {})
    name = getattr(getattr(family, "vbishm_family", None), "name", repr(family))
    passed = []
    try:
        info = info_of(family, name)
    except PluginError as exc:
        _fail(name, "declared", str(exc))
    passed.append("declared")
    first = []
    for i, rec in enumerate(records):
        try:
            first.append(compute(family, _with_channels(rec, info.channels), params, f"passage {i}"))
        except PluginError as exc:
            _fail(name, "shapes and names", str(exc))
    passed.append("shapes and names")
    if all(np.isnan(f.values).all() for f in first):
        _fail(name, "not NaN for every passage", "every value of every passage is NaN")
    passed.append("not NaN for every passage")
    passed += _check_randomness(family, _with_channels(records[0], info.channels), params, name)
    reversed_ = [compute(family, _with_channels(r, info.channels), params, "reversed") for r in records[::-1]]
    if not all(_same(a, b) for a, b in zip(first, reversed_[::-1], strict=True)):
        _fail(
            name,
            "invariance to passage order",
            "a passage's features depend on the passages computed before it",
        )
    passed.append("invariance to passage order")
    passed.append(_check_nan(family, info, records[0], params, first[0], name))
    if info.locate is not None:
        passed.append(_check_locator(family, info, params, name))
    return passed


LOCATOR_PASSAGES = (8, 4)
"""The locator check's baseline and test passages of the suite's records (a strain family's
locator needs more baseline passages than gauges + 1)."""


def _check_locator(family, info, params, name: str) -> str:
    """'locator answers every state': a declared ``locate`` gives one answer per state, as
    :class:`~vbishm.detection.strain.zone.StrainZone` fields (an established flag, a centre
    inside its interval where it has one, severities in [0, 1] in order, a note), the same
    answers from the same context (its draws are the context seed's), and for a state without
    passages an answer that establishes nothing, not an exception."""
    from dataclasses import fields

    from vbishm.detection.strain.zone import StrainZone
    from vbishm.plugins.locators import LocateContext
    from vbishm.simulation.bridge.girder import Bridge

    n_b, n_t = LOCATOR_PASSAGES
    recs = [_with_channels(r, info.channels) for r in synthetic_records(n_b + n_t)]
    features = [compute(family, r, params, f"passage {i}") for i, r in enumerate(recs)]
    values, names = np.array([f.values for f in features]), features[0].names
    test = np.stack([values[n_b:], np.full_like(values[n_b:], np.nan)])
    labels = ("healthy", "none/0")
    context = LocateContext(
        recs[0].sensor_x, names, labels, Bridge(span=recs[0].span), 1.0, 0.95, 0.05, 1, name
    )
    try:
        answers = [list(info.locate(values[:n_b], test, context)) for _ in range(2)]
    except Exception as exc:  # noqa: BLE001 - whatever a user's locator raises is the finding
        _fail(name, "locator answers every state", f"it raised {type(exc).__name__}: {exc}")
    first, again = answers
    if len(first) != len(labels):
        _fail(name, "locator answers every state", f"{len(first)} answers for {len(labels)} states")
    wanted = {f.name for f in fields(StrainZone)}
    for label, z, z2 in zip(labels, first, again, strict=True):
        missing = {m for m in wanted if not hasattr(z, m)}
        if missing:
            _fail(name, "locator answers every state", f"state {label}: no {sorted(missing)}")
        if repr(z) != repr(z2):
            _fail(name, "locator answers every state", f"state {label}: another answer from the same context")
        _check_answer(z, label, name)
    if bool(first[1].established):
        _fail(name, "locator answers every state", "a state without passages was given a zone")
    return "locator answers every state"


def _check_answer(z, label: str, name: str) -> None:
    """One answer's own consistency (NaN where it has none)."""

    def ordered(*v: float) -> bool:
        finite = [x for x in v if np.isfinite(x)]
        return finite == sorted(finite)

    severities = [z.severity_low, z.severity, z.severity_high]
    if not ordered(z.centre_low_m, z.centre_m, z.centre_high_m) or not ordered(*severities):
        _fail(name, "locator answers every state", f"state {label}: a value outside its interval")
    if any(np.isfinite(v) and not 0 <= v <= 1 for v in severities):
        _fail(name, "locator answers every state", f"state {label}: a severity outside [0, 1]")
    if not isinstance(z.note, str):
        _fail(name, "locator answers every state", f"state {label}: its note is not text")


def _check_randomness(family, one: Records, params, name: str) -> list[str]:
    """The same records give the same features, whatever numpy's and Python's global random
    state: a family draws only from its passage's own stream (``records.rng()``)."""
    a, b, c = (
        under_global_seed(seed, lambda: compute(family, one, params, "passage 0")) for seed in (1, 1, 2)
    )
    if not _same(a, b):
        _fail(name, "seeded determinism", "the same records gave other features on a second call")
    if not _same(a, c):
        _fail(
            name, "no unseeded random numbers", "its features follow numpy's or Python's global random state"
        )
    return ["seeded determinism", "no unseeded random numbers"]


def _with_channels(rec: Records, channels: Sequence[str]) -> Records:
    return replace(
        rec,
        acceleration=rec.acceleration if "acceleration" in channels else None,
        displacement=rec.displacement if "displacement" in channels else None,
        vehicle_acceleration=rec.vehicle_acceleration if "vehicle_acceleration" in channels else None,
        strain=rec.strain if "strain" in channels else None,
        wheel_deflection=rec.wheel_deflection if "wheel_deflection" in channels else None,
    )


def _check_nan(family, info, rec: Records, params, clean: Features, name: str) -> str:
    """A sensor whose record is NaN: the family neither raises nor returns inf, and gives the
    other sensors what it gave them before (a passage's sensors are independent records). A
    channel of one record per passage (the wheel's deflection) is NaN where its first sensor's
    would be: the whole record."""
    broken = {c: getattr(rec, c).copy() for c in info.channels}
    for values in broken.values():
        values[0 if values.ndim == 2 else ...] = np.nan
    try:
        out = family(replace(_with_channels(rec, info.channels), **broken), **params)
        out = check_features(out, info, len(rec.sensor_x), "a passage with one NaN record")
    except Exception as exc:
        _fail(name, "NaN handling", f"one sensor's NaN record: {exc}")
    per_sensor = info.per == "sensor" and all(getattr(rec, c).ndim == 2 for c in info.channels)
    if per_sensor and not np.array_equal(out.values[1:], clean.values[1:], equal_nan=True):
        _fail(name, "NaN handling", "one sensor's NaN record changed the other sensors' features")
    return "NaN handling"


def check_detector(detector: type, params: dict[str, Any] | None = None, features: int = 3) -> list[str]:
    """Run every check of the detector contract on the class ``detector``; the checks passed.

    Parameters
    ----------
    detector : type
        ``detector(**params)`` with ``fit(baseline)``, ``score(x)``, ``threshold(level)``.
    params : dict, optional
        Its parameters.
    features : int
        Columns of the synthetic feature vectors.

    Raises
    ------
    ConformanceError
        At the first check that fails, naming it and why.
    """
    name, params = getattr(detector, "__name__", repr(detector)), dict(params or {})
    rng = np.random.default_rng(2000)
    baseline = rng.standard_normal((60, features))
    healthy = rng.standard_normal((200, features))
    outlier = np.full((1, features), 6.0)
    passed = []
    try:
        fitted = detector(**params).fit(baseline.copy())
        scores = np.asarray(fitted.score(healthy), dtype=float)
    except Exception as exc:
        _fail(name, "fit and score", f"{type(exc).__name__}: {exc}")
    if scores.shape != (len(healthy),) or not np.all(np.isfinite(scores)):
        _fail(name, "fit and score", f"score gave shape {scores.shape} or non-finite values for finite rows")
    passed.append("fit and score")
    if not float(fitted.score(outlier)[0]) > float(np.max(scores)):
        _fail(name, "a planted outlier scores higher", "a row 6 standard deviations out scored no higher")
    passed.append("a planted outlier scores higher")
    again = detector(**params).fit(baseline.copy())
    if not np.array_equal(again.score(healthy), scores):
        _fail(name, "seeded determinism", "two fits on the same baseline scored differently")
    passed.append("seeded determinism")
    fitted.score(rng.standard_normal((50, features)) + 3.0)
    if not np.array_equal(fitted.score(healthy), scores):
        _fail(
            name,
            "fits on the baseline only",
            "scoring new passages changed later scores (it learnt from them)",
        )
    passed.append("fits on the baseline only")
    shuffled = detector(**params).fit(baseline[::-1].copy())
    if not np.allclose(shuffled.score(healthy), scores, rtol=1e-9, atol=1e-12):
        _fail(name, "invariance to passage order", "the baseline's order changed the scores")
    passed.append("invariance to passage order")
    passed.append(_check_threshold(fitted, scores, name))
    row = healthy[:2].copy()
    row[0, 0] = np.nan
    with_nan = np.asarray(fitted.score(row), dtype=float)
    if not (np.isnan(with_nan[0]) and np.isfinite(with_nan[1])):
        _fail(name, "NaN handling", "a row with a NaN must score NaN, and the others as before")
    passed.append("NaN handling")
    return passed


def _check_threshold(fitted, scores: np.ndarray, name: str) -> str:
    """Thresholds that grow with the level, and healthy rows above the 0.95 one at most at
    their rate (three binomial standard deviations over 5 %)."""
    limits = [float(fitted.threshold(level)) for level in (0.9, 0.95, 0.99)]
    if not all(np.isfinite(limits)) or not limits[0] <= limits[1] <= limits[2]:
        _fail(
            name, "threshold at a stated level", f"thresholds {limits} at 0.90, 0.95, 0.99 are not increasing"
        )
    exceed = float(np.mean(scores > limits[1]))
    if exceed > 0.05 + 3 * np.sqrt(0.05 * 0.95 / len(scores)):
        _fail(name, "threshold at a stated level", f"{exceed:.3f} of healthy rows exceed its 0.95 threshold")
    return "threshold at a stated level"
