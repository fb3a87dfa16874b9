"""The deflection under the truck's wheel (a traffic-speed-deflectometer-like record): the FE
flexibility against closed forms and pycba, the simulated record against statics by virtual work
and a many-mode sum, and the drive-by flexibility family."""

import functools

import numpy as np
import pytest
import yaml
from helpers.beams import elastic_two_spans, pycba_two_spans
from helpers.workflow import REPO

from vbishm.errors import ParameterError
from vbishm.simulation.bridge.flexibility import flexibility
from vbishm.simulation.bridge.girder import Bridge, DamageZone
from vbishm.simulation.passage import PassageSetup, Simulation, simulate_on_road
from vbishm.simulation.roughness import RoadProfile
from vbishm.simulation.vehicle import HalfCar, MovingForce

FLAT = RoadProfile(np.zeros(1), np.zeros(1), np.zeros(1))
EI, L = 6.96e10, 50.0
QUIET = Simulation(wheel_deflection=True, wheel_deflection_noise_ratio=0.0, displacement_noise_ratio=0.0)


def _virtual_work(a: np.ndarray, zone: DamageZone | None) -> np.ndarray:
    """The simple span's deflection under a unit load at a (upward, m/N): minus the integral of
    m(xi; a)^2 / EI(xi) over the span (unit-load method), by fine trapezoidal quadrature."""
    xi = np.linspace(0.0, L, 20001)
    ei = np.full_like(xi, EI)
    if zone is not None:
        inside = np.abs(xi - zone.centre) <= zone.length / 2
        ei[inside] *= 1 - zone.severity
    out = []
    for load in np.atleast_1d(a):
        m = np.where(xi <= load, xi * (L - load) / L, load * (L - xi) / L)
        out.append(-np.trapezoid(m**2 / ei, xi))
    return np.array(out)


@functools.cache
def _crawl(damage=(), n_modes=10):
    setup = PassageSetup(
        bridge=Bridge(n_modes=n_modes, n_elements=100),
        vehicle=MovingForce(),
        simulation=QUIET,
        sensors=(25.0,),
    )
    return setup, simulate_on_road(setup, damage, FLAT, 1.0)


def test_the_flexibility_of_a_simple_span_is_the_closed_form():
    a = np.linspace(0.4, 49.6, 47)
    g = flexibility(Bridge(n_elements=100))(a, a)
    np.testing.assert_allclose(g, -(a**2) * (L - a) ** 2 / (3 * EI * L), rtol=1e-3)
    off = flexibility(Bridge())(np.array([-1.0, 25.0]), np.array([25.0, 51.0]))
    assert np.all(off == 0)


def test_the_flexibility_of_an_elastic_two_span_girder_matches_pycba():
    flex = flexibility(elastic_two_spans(EI))
    for a in (3.3, 25.7, 45.9):
        x, _, theirs = pycba_two_spans(a, [EI, EI])
        x, theirs = x[::9], theirs[::9]
        np.testing.assert_allclose(flex(x, np.full_like(x, a)), theirs, atol=1e-4 * np.abs(theirs).max())


def test_a_crawling_wheels_deflection_is_the_static_deflection_under_it():
    """At 1 m/s a moving force is a static load at each instant: -P a^2 (L - a)^2 / (3 EI L)."""
    setup, p = _crawl()
    weight = setup.vehicle.system().static_loads[0]
    a = p.time
    on = a <= L
    expected = -weight * a**2 * (L - a) ** 2 / (3 * EI * L)
    assert np.abs(p.wheel_deflection[on] - expected[on]).max() < 1e-3 * np.abs(expected).max()
    assert np.all(p.wheel_deflection[~on] == 0)


def test_a_zone_raises_the_wheels_deflection_as_virtual_work_says():
    """A 40 % zone at 25 m (0.5 m elements, so that the FE zone is the 1 m the integral softens):
    the crawl's line against the unit-load integral with the softened EI,
    within 0.2 % of the peak, and the rise is largest with the wheel over the zone."""
    zone = DamageZone(25.0, 1.0, 0.4)
    setup, p = _crawl((zone,))
    _, healthy = _crawl()
    weight = setup.vehicle.system().static_loads[0]
    a = p.time[(p.time > 0.5) & (p.time < L - 0.5)]
    w = np.interp(a, p.time, p.wheel_deflection)
    expected = weight * _virtual_work(a, zone)
    assert np.abs(w - expected).max() < 2e-3 * np.abs(expected).max()
    rise = w / np.interp(a, healthy.time, healthy.wheel_deflection)
    assert abs(a[np.argmax(rise)] - 25.0) < 0.5
    assert rise.max() == pytest.approx((expected / _virtual_work(a, None) / weight).max(), rel=2e-3)


def test_four_modes_with_the_static_part_match_a_sixty_mode_sum_at_speed():
    """At 20 m/s under a half car, the mode-acceleration record with 4 modes against the plain
    modal sum of 60 modes (whose truncation is under 0.1 % of a deflection)."""
    from vbishm.simulation.bridge.modes import modal_analysis
    from vbishm.simulation.interaction import Crossing, integrate_event

    kw = dict(vehicle=HalfCar(), simulation=QUIET, sensors=(12.3,))
    few = simulate_on_road(PassageSetup(bridge=Bridge(n_modes=4, n_elements=100), **kw), (), FLAT, 20.0)
    bridge = Bridge(n_modes=60, n_elements=100)
    modes = modal_analysis(bridge)
    start = int(round(20.0 / (20.0 * 0.001)))
    n = start + (few.time.size - 1) * 10 + 200
    response = integrate_event(modes, (Crossing(HalfCar().system(), FLAT, 20.0, start),), 0.001, n)
    front = response.contact_position[:, 0]
    plain = np.einsum("sm,sm->s", modes.shape(front), response.modal_displacement)
    plain = plain[start : start + 10 * few.time.size : 10]
    peak = np.abs(plain).max()
    on = few.time < L / 20.0 - 0.05
    assert np.abs(few.wheel_deflection[on] - plain[on]).max() < 5e-3 * peak


def test_the_deflectometer_leaves_every_other_record_as_it_was():
    base = PassageSetup(
        simulation=Simulation(noise_ratio=0.05, vehicle_channels=("front_axle",)), vehicle=HalfCar()
    )
    both = PassageSetup(
        simulation=Simulation(noise_ratio=0.05, vehicle_channels=("front_axle",), wheel_deflection=True),
        vehicle=HalfCar(),
    )
    a = simulate_on_road(base, (), FLAT, 10.0, np.random.default_rng(3))
    b = simulate_on_road(both, (), FLAT, 10.0, np.random.default_rng(3))
    assert a.wheel_deflection is None and b.wheel_deflection.shape == b.time.shape
    for name in ("acceleration", "displacement"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    np.testing.assert_array_equal(a.vehicle_records.measured, b.vehicle_records.measured)


def test_the_family_passes_the_conformance_suite_and_names_the_zones_station():
    """Its features are the closed form's flexibility a^2 (L - a)^2 / (3 EI L) averaged over each
    station (within 1 % at 5 m/s) and its slope there; a zone raises its own station's most, and
    every station's some."""
    from types import MappingProxyType

    from vbishm.plugins.conformance import check_family
    from vbishm.plugins.contract import Records
    from vbishm.plugins.driveby import wheel_flexibility

    assert "NaN handling" in check_family(wheel_flexibility)
    sensors = (5.0, 15.0, 25.0, 35.0, 45.0)
    attrs = MappingProxyType({"vehicle.model": "moving_force"})
    flex = []
    for damage in ((), (DamageZone(15.0, 1.0, 0.3),)):
        setup = PassageSetup(
            bridge=Bridge(n_modes=4), vehicle=MovingForce(), simulation=QUIET, sensors=sensors
        )
        p = simulate_on_road(setup, damage, FLAT, 5.0)
        r = Records(p.time, p.sensor_x, None, None, p.speed, L, attrs, wheel_deflection=p.wheel_deflection)
        flex.append(wheel_flexibility(r, weight_error=0.0).values)
    healthy, damaged = flex
    a = np.arange(0.25, L, 0.5)
    station = np.clip(np.searchsorted([0.0, 10.0, 20.0, 30.0, 40.0, L], a, side="right") - 1, 0, 4)
    line = -(a**2) * (L - a) ** 2 / (3 * EI * L)
    np.testing.assert_allclose(healthy[:, 0], [line[station == i].mean() for i in range(5)], rtol=0.01)
    slopes = [np.polyfit(a[station == i], line[station == i], 1)[0] for i in range(5)]
    np.testing.assert_allclose(healthy[:, 1], slopes, atol=0.02 * np.abs(slopes).max())
    rise = damaged[:, 0] / healthy[:, 0] - 1
    assert sensors[int(np.argmax(rise))] == 15.0 and np.all(rise > 0)


def test_the_passage_file_keeps_the_record_and_finds_it_corrupt(tmp_path):
    import netCDF4

    from vbishm.files.passage_file import read_passage, write_passage
    from vbishm.files.store import CorruptFileError

    _, p = _crawl()
    path = tmp_path / "p.nc"
    write_passage(path, p, {"case": "healthy", "severity": 0.0, "role": "test", "seed": 0, "bridge.span": L})
    np.testing.assert_array_equal(
        read_passage(path, ("wheel_deflection",))["wheel_deflection"], p.wheel_deflection
    )
    with netCDF4.Dataset(path, "a") as ds:
        ds["wheel_deflection"][7] = 80.0  # more than the span
    with pytest.raises(CorruptFileError, match="wheel_deflection"):
        read_passage(path, ("wheel_deflection",))


def _checked(name: str, change) -> None:
    """A shipped config changed, through the schema's defaults, then the checks run before any job."""
    from snakemake.utils import validate as with_defaults

    from vbishm.study.checks.cross_keys import validate

    cfg = yaml.safe_load((REPO / f"config/{name}.yaml").read_text())
    change(cfg)
    with_defaults(cfg, str(REPO / "workflow/schemas/config.schema.yaml"), set_default=True)
    validate(cfg)


def test_a_wheel_family_without_the_deflectometer_is_refused_before_any_job():
    def wheel(deflectometer):
        def change(cfg):
            cfg["features"]["plugins"] = {"wheel": {"family": "driveby_deflection"}}
            cfg["simulation"]["wheel_deflection"] = deflectometer

        return change

    with pytest.raises(ParameterError, match=r"driveby_deflection.*wheel_deflection"):
        _checked("config", wheel(False))
    _checked("config", wheel(True))


def test_a_deflectometer_in_a_fleet_or_not_a_boolean_is_refused_naming_the_key():
    with pytest.raises(ParameterError, match="simulation.wheel_deflection"):
        Simulation(wheel_deflection="yes")
    with pytest.raises(ParameterError, match="simulation.wheel_deflection"):
        _checked("traffic", lambda cfg: cfg["simulation"].update(wheel_deflection=True))
