"""Strain gauges: the moment lines against closed forms and pycba, the contact forces against the
bridge's own equation, the simulated strain against a static closed form, and the strain family."""

import numpy as np
import pytest
from helpers.beams import elastic_two_spans, pycba_two_spans

from vbishm.errors import ParameterError
from vbishm.simulation.bridge.girder import Bridge, DamageZone
from vbishm.simulation.bridge.modes import modal_analysis
from vbishm.simulation.bridge.statics import moment_lines
from vbishm.simulation.contacts import contact_loads
from vbishm.simulation.interaction import Crossing, integrate_event
from vbishm.simulation.passage import PassageSetup, Simulation, simulate_on_road
from vbishm.simulation.roughness import RoadProfile
from vbishm.simulation.vehicle import HalfCar, MovingForce

FLAT = RoadProfile(np.zeros(1), np.zeros(1), np.zeros(1))
DEPTH = 0.8
SENSORS = (5.0, 12.3, 25.0, 31.7)


def _simple_span_moment(x, a, span):
    """Sagging moment at x for a unit load at a on one simple span (0 off the span)."""
    m = np.where(a <= x, a * (span - x) / span, x * (span - a) / span)
    return np.where((a >= 0) & (a <= span), m, 0.0)


def test_moment_lines_of_a_simple_span_are_the_closed_form():
    bridge = Bridge(n_elements=40)
    a = np.linspace(-2.0, 52.0, 217)
    lines = moment_lines(bridge, SENSORS)(a)
    for row, x in zip(lines, SENSORS, strict=True):
        np.testing.assert_allclose(row, _simple_span_moment(x, a, 50.0), atol=1e-9 * 50)


def test_moment_lines_of_an_indeterminate_damaged_girder_match_pycba():
    """Two spans on an elastic pier with a whole span softened: pycba takes the EI per span."""
    ei = 6.96e10
    bridge = elastic_two_spans(ei)
    damage = [DamageZone(37.5, 25.0, 0.4)]
    for a in (3.3, 25.7, 45.9):
        x, theirs, _ = pycba_two_spans(a, [ei, 0.6 * ei])
        x, theirs = x[::7], theirs[::7]
        ours = moment_lines(bridge, x, damage)(np.array([a]))[:, 0]
        scale = np.abs(theirs).max()
        np.testing.assert_allclose(ours, theirs, atol=1e-6 * scale)
        healthy = moment_lines(bridge, x)(np.array([a]))[:, 0]
        assert (
            np.abs(healthy - theirs).max() > 1e-3 * scale
        )  # the damage moves an indeterminate girder's moments


@pytest.mark.parametrize("model", [HalfCar(), MovingForce()], ids=["half car", "moving force"])
def test_contact_forces_satisfy_the_bridges_modal_equations(model):
    """q'' + 2 zeta omega q' + omega^2 q = -sum_j phi(x_j) P_j at every step, on a rough road."""
    modes = modal_analysis(Bridge(n_modes=6))
    road = RoadProfile(np.array([0.05, 0.2, 0.5]), np.array([3e-3, 1e-3, 3e-4]), np.array([0.3, 2.0, 4.1]))
    system = model.system()
    crossing = (Crossing(system, road, 15.0, 200),)
    n = 200 + int((50.0 + system.length) / 15.0 / 0.001) + 300
    response = integrate_event(modes, crossing, 0.001, n)
    forces = contact_loads(modes, crossing, response).forces
    om = modes.angular_frequencies
    lhs = (
        response.modal_acceleration
        + 2 * modes.damping_ratio * om * response.modal_velocity
        + om**2 * response.modal_displacement
    )
    rhs = -np.einsum("sjm,sj->sm", modes.shape(response.contact_position), forces)
    assert np.abs(lhs - rhs).max() < 1e-8 * np.abs(rhs).max()
    on = (response.contact_position >= 0) & (response.contact_position <= 50.0)
    assert np.all(forces[~on] == 0) and forces[on].min() > 0  # the wheels stay on the road


def _crawl(damage=(), sensors=SENSORS, n_modes=10):
    setup = PassageSetup(
        bridge=Bridge(n_modes=n_modes),
        vehicle=MovingForce(),
        simulation=Simulation(strain_gauge_depth=DEPTH, strain_noise_ratio=0.0, displacement_noise_ratio=0.0),
        sensors=sensors,
    )
    return setup, simulate_on_road(setup, damage, FLAT, 1.0)


def test_a_crawling_loads_strain_is_the_static_moment_times_the_depth_over_ei():
    """A moving force at 1 m/s is a static load at each instant: strain = c M(x; a) / EI within 1 %
    of its peak at every gauge, the load at the gauge included (where the modes alone miss most)."""
    setup, p = _crawl()
    weight = setup.vehicle.system().static_loads[0]
    a = 1.0 * p.time
    for row, x in zip(p.strain, SENSORS, strict=True):
        expected = DEPTH * weight * _simple_span_moment(x, a, 50.0) / 6.96e10
        assert np.abs(row - expected).max() < 0.01 * expected.max()


def test_the_modes_alone_would_miss_the_moment_under_the_load():
    """What the mode-acceleration method is for: ten modes' curvature misses the midspan peak by more
    than the 1 % the strain holds (the moment's kink under the load needs every mode)."""
    setup, p = _crawl(sensors=(25.0,))
    weight = setup.vehicle.system().static_loads[0]
    modes = modal_analysis(setup.bridge)
    a = np.linspace(0.0, 50.0, 501)
    modal_static = -weight * np.einsum(
        "am,m,m->a",
        modes.shape(a),
        modes.shape(np.array([25.0]), derivative=2)[0],
        1 / modes.angular_frequencies**2,
    )
    exact = weight * _simple_span_moment(25.0, a, 50.0) / 6.96e10
    assert np.abs(modal_static - exact).max() > 0.02 * exact.max()
    assert p.strain[0].max() == pytest.approx(DEPTH * exact.max(), rel=0.01)


def test_a_fast_passages_strain_converges_to_the_many_mode_sum():
    """At 20 m/s under a half car, the dynamic strain with 4 modes (mode acceleration) against the
    plain modal sum of 60 modes, an independent estimate whose truncation is under 2 % of the peak."""
    kw = dict(
        vehicle=HalfCar(),
        simulation=Simulation(strain_gauge_depth=DEPTH, strain_noise_ratio=0.0, displacement_noise_ratio=0.0),
        sensors=(12.3,),
    )
    few = simulate_on_road(PassageSetup(bridge=Bridge(n_modes=4, n_elements=100), **kw), (), FLAT, 20.0)
    bridge = Bridge(n_modes=60, n_elements=100)
    many = simulate_on_road(PassageSetup(bridge=bridge, **kw), (), FLAT, 20.0)
    # the 60-mode modal sum of the curvature, from the same passage's modes
    from vbishm.simulation.interaction import Crossing as C

    modes = modal_analysis(bridge)
    system = HalfCar().system()
    start = int(round(20.0 / (20.0 * 0.001)))
    n = start + (many.time.size - 1) * 10 + 200
    response = integrate_event(modes, (C(system, FLAT, 20.0, start),), 0.001, n)
    curvature = response.modal_displacement @ modes.shape(np.array([12.3]), derivative=2)[0]
    plain = DEPTH * curvature[start : start + 10 * many.time.size : 10]
    peak = np.abs(plain).max()
    assert np.abs(many.strain[0] - plain).max() < 0.02 * peak
    assert np.abs(few.strain[0] - many.strain[0]).max() < 0.01 * peak


def test_a_zone_changes_the_strain_only_at_a_gauge_inside_it_on_one_span():
    """Statics: a simple span's moment does not depend on EI, so a 40 % zone at 25 m raises the
    25 m gauge's strain by 1 / 0.6 and leaves the 12.3 m gauge's as it was."""
    _, healthy = _crawl()
    _, damaged = _crawl([DamageZone(25.0, 1.0, 0.4)])
    ratio = damaged.strain.max(axis=1) / healthy.strain.max(axis=1)
    at = SENSORS.index(25.0)
    assert ratio[at] == pytest.approx(1 / 0.6, rel=0.01)
    others = np.delete(ratio, at)
    np.testing.assert_allclose(others, 1.0, atol=0.005)


def test_a_gauge_on_the_neutral_axis_is_refused_naming_the_key():
    with pytest.raises(ParameterError, match="simulation.strain_gauge_depth"):
        Simulation(strain_gauge_depth=0.0)


def test_gauges_leave_every_other_record_as_it_was():
    """Adding gauges draws their noise last: the bridge's records are the same to the bit."""
    base = PassageSetup(simulation=Simulation(noise_ratio=0.05))
    gauged = PassageSetup(simulation=Simulation(noise_ratio=0.05, strain_gauge_depth=1.0))
    a = simulate_on_road(base, (), FLAT, 10.0, np.random.default_rng(3))
    b = simulate_on_road(gauged, (), FLAT, 10.0, np.random.default_rng(3))
    assert a.strain is None and b.strain.shape == b.displacement.shape
    np.testing.assert_array_equal(a.acceleration, b.acceleration)
    np.testing.assert_array_equal(a.displacement, b.displacement)


def test_the_strain_family_passes_the_conformance_suite():
    from vbishm.plugins.builtin import strain_lines
    from vbishm.plugins.conformance import check_family

    passed = check_family(strain_lines)
    assert "NaN handling" in passed and passed[-1] == "locator answers every state"


def test_the_passage_file_keeps_the_strain_and_finds_it_corrupt(tmp_path):
    from vbishm.files.passage_file import read_passage, write_passage
    from vbishm.files.store import CorruptFileError

    _, p = _crawl()
    path = tmp_path / "p.nc"
    write_passage(
        path, p, {"case": "healthy", "severity": 0.0, "role": "test", "seed": 0, "bridge.span": 50.0}
    )
    back = read_passage(path, ("strain",))
    np.testing.assert_array_equal(back["strain"], p.strain)
    import netCDF4

    with netCDF4.Dataset(path, "a") as ds:
        ds["strain"][1, 5] = 0.2  # beyond any material's strain
    with pytest.raises(CorruptFileError):
        read_passage(path, ("strain",))
