"""The plug-in contracts: the conformance suite passes the built-ins and fails each broken
plug-in for its stated reason; discovery refuses what it cannot trust; the modal family's
first frequency against the FE model's."""

import copy
from dataclasses import replace

import numpy as np
import pytest
import yaml
from helpers.workflow import REPO

from vbishm.errors import ParameterError
from vbishm.plugins import discovery
from vbishm.plugins.builtin import arima_coefficients
from vbishm.plugins.conformance import ConformanceError, check_detector, check_family, synthetic_records
from vbishm.plugins.contract import Features, Records, feature_family
from vbishm.plugins.detectors import Mahalanobis
from vbishm.plugins.run import records_of

MODAL = REPO / "examples/vbishm-modal/src"


def test_the_builtin_family_and_detector_pass_the_conformance_suite():
    assert check_family(arima_coefficients)[-1] == "NaN handling"
    assert len(check_detector(Mahalanobis)) == 7


def _peak(records: Records) -> np.ndarray:
    return np.abs(records.acceleration).max(axis=1, initial=0.0, where=np.isfinite(records.acceleration))


@feature_family("peak", "1")
def good(records: Records) -> Features:
    return Features(("peak",), ("m s-2",), _peak(records)[:, None])


def undeclared(records):
    return good(records)


@feature_family("raises", "1")
def raises(records):
    raise RuntimeError("boom")


@feature_family("shape", "1")
def wrong_shape(records):
    return Features(("peak",), ("m s-2",), _peak(records)[None, :])


@feature_family("nans", "1")
def all_nan(records):
    return Features(("peak",), ("m s-2",), np.full((len(records.sensor_x), 1), np.nan))


@feature_family("unseeded", "1")
def unseeded(records):
    return Features(("peak",), ("m s-2",), _peak(records)[:, None] + np.random.rand())  # noqa: NPY002


@feature_family("seeded", "1", deterministic=False)
def seeded(records):
    return Features(("peak",), ("m s-2",), _peak(records)[:, None] + records.rng().random())


_calls = []


@feature_family("stateful", "1")
def stateful(records):
    _calls.append(1)
    return Features(("peak",), ("m s-2",), _peak(records)[:, None] * (1 + 0 * len(_calls)) + len(_calls) % 2)


@feature_family("mixes", "1")
def mixes_sensors(records):
    total = np.sum(records.acceleration)  # one NaN record makes every sensor's feature NaN
    return Features(("peak",), ("m s-2",), _peak(records)[:, None] + 0 * total)


@pytest.mark.parametrize(
    "family, reason",
    [
        (undeclared, "declared"),
        (raises, "shapes and names"),
        (wrong_shape, "shapes and names"),
        (all_nan, "not NaN for every passage"),
        (unseeded, "no unseeded random numbers"),
        (stateful, "seeded determinism"),
        (mixes_sensors, "NaN handling"),
    ],
)
def test_each_broken_family_fails_the_suite_for_its_stated_reason(family, reason):
    with pytest.raises(ConformanceError, match=f"fails '{reason}'"):
        check_family(family)


def _answer(
    established=False, centre=float("nan"), low=float("nan"), high=float("nan"), severity=float("nan")
):
    from vbishm.detection.strain.zone import StrainZone

    nan = float("nan")
    return StrainZone(established, centre, low, high, severity, nan, nan, 0.0, 1.0)


def _one_answer(baseline, test, context):
    return [_answer()]


def _zone_everywhere(baseline, test, context):
    return [_answer(True, 25.0, 24.0, 26.0, 0.3) for _ in context.labels]


def _centre_outside(baseline, test, context):
    return [_answer(True, 30.0, 24.0, 26.0, 0.3), _answer()]


def _raises(baseline, test, context):
    raise KeyError("area")


@pytest.mark.parametrize("locate", [_one_answer, _zone_everywhere, _centre_outside, _raises])
def test_each_broken_locator_fails_the_suite(locate):
    """A family's declared locator is checked too: one answer per state, none for a state without
    passages, a centre inside its interval, no exception."""

    @feature_family("located", "1", locate=locate)
    def located(records):
        return good(records)

    with pytest.raises(ConformanceError, match="fails 'locator answers every state'"):
        check_family(located)


def test_a_family_that_draws_from_its_passages_stream_passes():
    assert "no unseeded random numbers" in check_family(seeded)
    a, b = synthetic_records(2)
    assert a.rng().random() == a.rng().random() != b.rng().random()


class Blind(Mahalanobis):
    def score(self, x):
        return np.zeros(len(x))


class Learns(Mahalanobis):
    def score(self, x):
        out = super().score(x)
        self.mean_ = 0.5 * (self.mean_ + np.nanmean(x, axis=0))
        return out


class Falling(Mahalanobis):
    def threshold(self, level):
        return 1.0 / level


class NanBlind(Mahalanobis):
    def score(self, x):
        return super().score(np.nan_to_num(x))


@pytest.mark.parametrize(
    "detector, reason",
    [
        (Blind, "a planted outlier scores higher"),
        (Learns, "fits on the baseline only"),
        (Falling, "threshold at a stated level"),
        (NanBlind, "NaN handling"),
    ],
)
def test_each_broken_detector_fails_the_suite_for_its_stated_reason(detector, reason):
    with pytest.raises(ConformanceError, match=f"fails '{reason}'"):
        check_detector(detector)


def test_a_family_that_is_not_installed_is_refused_naming_the_key_and_what_is_installed():
    with pytest.raises(ParameterError, match=r"features.plugins.x.family.*installed: ") as err:
        discovery.load("nosuch", discovery.FAMILIES_GROUP, "features.plugins.x.family")
    assert "module:name" in str(err.value)


def test_a_module_outside_an_installed_package_or_the_study_folder_is_refused_unless_allowed(
    tmp_path, monkeypatch
):
    code = tmp_path / "elsewhere" / "myfamily.py"
    code.parent.mkdir()
    code.write_text("def f(records):\n    return None\n")
    monkeypatch.syspath_prepend(str(code.parent))
    study = tmp_path / "study"
    study.mkdir()
    with pytest.raises(ParameterError, match="allow_any_module"):
        discovery.load("myfamily:f", discovery.FAMILIES_GROUP, "k", folder=study)
    assert callable(discovery.load("myfamily:f", discovery.FAMILIES_GROUP, "k", folder=study, allow_any=True))
    assert callable(discovery.load("myfamily:f", discovery.FAMILIES_GROUP, "k", folder=code.parent))
    with pytest.raises(ParameterError, match="importable"):
        discovery.load("not_a_module_here:f", discovery.FAMILIES_GROUP, "k", folder=study)


def _config(plugins, **features):
    cfg = yaml.safe_load((REPO / "tests/data/tiny.yaml").read_text())
    cfg["features"] = {**cfg["features"], "plugins": plugins, **features}
    return cfg


def test_config_refusals_name_the_key(tmp_path, monkeypatch):
    from vbishm.study.checks.plugins import check_plugins

    monkeypatch.syspath_prepend(str(REPO / "tests"))
    here = REPO / "tests"
    with pytest.raises(ParameterError, match="features.plugins.arima"):
        check_plugins(_config({"arima": {"family": "test_plugins:good"}}), ("acceleration",), here)
    with pytest.raises(ParameterError, match=r"features.plugins.p.family.*declared"):
        check_plugins(_config({"p": {"family": "test_plugins:undeclared"}}), ("acceleration",), here)
    with pytest.raises(ParameterError, match=r"features.plugins.p.params"):
        check_plugins(
            _config({"p": {"family": "test_plugins:good", "params": {"bands": 1}}}), ("acceleration",), here
        )
    check_plugins(_config({"p": {"family": "test_plugins:good"}}), ("acceleration",), here)


def test_a_family_needing_a_channel_the_records_lack_is_refused_naming_it():
    from vbishm.study.checks.plugins import check_plugins

    @feature_family("wants_displacement", "1", channels=("displacement",))
    def f(records):
        return None

    import importlib.machinery
    import sys
    import types

    module = types.ModuleType("wants_displacement_mod")
    module.__spec__ = importlib.machinery.ModuleSpec("wants_displacement_mod", None)
    module.f = f
    sys.modules["wants_displacement_mod"] = module
    cfg = _config({"w": {"family": "wants_displacement_mod:f"}}, allow_any_module=True)
    with pytest.raises(
        ParameterError, match=r"'wants_displacement' needs \['displacement'\].*\['acceleration'\]"
    ):
        check_plugins(cfg, ("acceleration",))


def _passage(free_vibration: float, noise: float):
    from vbishm.simulation import from_config
    from vbishm.simulation.passage import simulate

    cfg = copy.deepcopy(yaml.safe_load((REPO / "config/config.yaml").read_text()))
    cfg["simulation"].update(free_vibration=free_vibration, noise_ratio=noise)
    setup = from_config.passage_setup(cfg)
    p = simulate(setup, (), study_seed=1, role="baseline", index=0)
    attrs = {"passage_speed": p.speed, "bridge.span": setup.bridge.span}
    passage = {"time": p.time, "sensor_x": p.sensor_x, "acceleration": p.acceleration, "attrs": attrs}
    return p, records_of(passage, ("acceleration",))


def test_the_modal_familys_first_frequency_is_the_fe_models_within_1_percent(monkeypatch):
    """Noise-free records of the default bridge with 10 s of free vibration: every sensor's f1
    within 1 % of the FE model's first frequency; 2 s recorded after the exit are too few, and
    the passage notes the resolution its record allows (1 / T)."""
    monkeypatch.syspath_prepend(str(MODAL))
    from vbishm_modal.family import modal_frequencies

    p, records = _passage(10.0, 0.0)
    out = modal_frequencies(records, bands=((1.0, 3.5),))
    assert out.names == ("f1",) and out.units == ("Hz",)
    assert np.max(np.abs(out.values[:, 0] / p.natural_frequency[0] - 1)) < 0.01
    assert out.notes["resolution_hz"] == pytest.approx(1 / out.notes["free_vibration_s"])
    _, short = _passage(2.0, 0.0)
    brief = modal_frequencies(short, bands=((1.0, 3.5),))
    assert np.isnan(brief.values).all() and brief.notes["resolution_hz"] > 0.5


def test_the_modal_family_passes_the_conformance_suite(monkeypatch):
    monkeypatch.syspath_prepend(str(MODAL))
    from vbishm_modal.family import modal_frequencies

    assert check_family(modal_frequencies, params={"bands": [[1.0, 3.5]]})[-1] == "NaN handling"


def test_a_records_channels_are_only_those_declared():
    rec = synthetic_records(1)[0]
    passage = {"time": rec.time, "sensor_x": rec.sensor_x, "acceleration": rec.acceleration,
               "displacement": rec.displacement, "attrs": dict(rec.attrs)}  # fmt: skip
    assert records_of(passage, ("acceleration",)).displacement is None
    assert replace(rec, acceleration=None).acceleration is None


def test_two_installed_packages_registering_one_name_are_refused_naming_both(tmp_path, monkeypatch):
    for dist in ("one", "two"):
        info = tmp_path / f"{dist}-1.0.dist-info"
        info.mkdir()
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 1.0\n")
        (info / "entry_points.txt").write_text(f"[vbishm.families]\nclash = {dist}_module:family\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(ParameterError, match=r"(one|two)_module:family, (one|two)_module:family"):
        discovery.load("clash", discovery.FAMILIES_GROUP, "features.plugins.x.family")


class NotADetector:
    def fit(self, baseline):
        return self


def test_a_detector_that_is_not_one_or_takes_other_parameters_is_refused_naming_the_key():
    from vbishm.study.checks.plugins import check_plugins

    here = REPO / "tests"
    entry = {"family": "test_plugins:good", "detector": "test_plugins:NotADetector"}
    with pytest.raises(ParameterError, match=r"features.plugins.p.detector.*fit\(baseline\), score\(x\)"):
        check_plugins(_config({"p": entry}), ("acceleration",), here)
    entry = {"family": "test_plugins:good", "detector": "test_plugins:Blind", "detector_params": {"x": 1}}
    with pytest.raises(ParameterError, match=r"features.plugins.p.detector_params"):
        check_plugins(_config({"p": entry}), ("acceleration",), here)
    with pytest.raises(ParameterError, match=r"vbishm.detectors entry point"):
        check_plugins(
            _config({"p": {"family": "test_plugins:good", "detector": "nosuch"}}), ("acceleration",), here
        )
