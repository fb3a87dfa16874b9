"""The vehicle's own records against Yang, Lin & Yau's closed form, its contact-point response
(Yang et al. 2018), and the bridge frequency one crossing gives with its resolution v / L."""

import numpy as np
import pytest

from vbishm.features.driveby import contact_acceleration, first_frequency
from vbishm.simulation.bridge.girder import Bridge
from vbishm.simulation.passage import Operation, PassageSetup, Simulation, simulate_on_road
from vbishm.simulation.roughness import RoadProfile, Roughness
from vbishm.simulation.vehicle import SprungMass

# Yang, Lin & Yau (2004), J. Sound Vib. 272: their beam and vehicle
L, EI, MASS = 25.0, 27.5e9 * 0.12, 4800.0
M_V, K_V = 1200.0, 500.0e3
SMOOTH = RoadProfile(np.array([0.1, 0.2]), np.zeros(2), np.zeros(2))
RATE = 200.0


def _passage(speed, vehicle_mass=M_V, rate=RATE, modes=1, damping=0.0):
    """The sprung mass over the beam on a smooth road, every vehicle frequency kept at f_v."""
    vehicle = SprungMass(mass=vehicle_mass, stiffness=K_V * vehicle_mass / M_V, damping=0.0)
    setup = PassageSetup(
        bridge=Bridge(
            span=L,
            flexural_rigidity=EI,
            mass_per_length=MASS,
            damping_ratio=damping,
            n_elements=50,
            n_modes=modes,
        ),
        vehicle=vehicle,
        operation=Operation(speed=speed),
        roughness=Roughness(approach_length=5.0),
        simulation=Simulation(
            time_step=1e-3,
            sampling_rate=rate,
            noise_ratio=0.0,
            displacement_noise_ratio=0.0,
            vehicle_channels=("mass",),
        ),
        sensors=(12.5,),
    )
    return simulate_on_road(setup, [], SMOOTH, speed), vehicle


def _closed_form(t, speed, vehicle_mass, f_b):
    """The sprung mass's acceleration on the beam's first mode, uncoupled (the light-vehicle
    limit): the contact follows u_c = q(t) sin(Omega t), q the moving load's first-mode response
    from rest, and the undamped mass u'' + w_v^2 u = w_v^2 u_c from rest (Yang et al. 2004)."""
    w_b, w_v, big = 2 * np.pi * f_b, np.sqrt(K_V / M_V), np.pi * speed / L
    s = big / w_b
    static = 2 * vehicle_mass * 9.80665 * L**3 / (np.pi**4 * EI)
    c = static / (1 - s**2)
    terms = [(-c / 2, 0.0), (c / 2, 2 * big), (c * s / 2, w_b - big), (-c * s / 2, w_b + big)]
    return sum(
        a * w_v**2 / (w_v**2 - w**2) * (w_v**2 * np.cos(w_v * t) - w**2 * np.cos(w * t)) for a, w in terms
    )


def test_the_bridge_and_vehicle_frequencies_are_the_papers():
    p, vehicle = _passage(10.0)
    assert p.natural_frequency[0] == pytest.approx(2.084, abs=5e-4)
    assert np.sqrt(vehicle.stiffness / vehicle.mass) / (2 * np.pi) == pytest.approx(3.249, abs=5e-4)


def test_the_vehicles_acceleration_tends_to_the_closed_form_as_the_mass_ratio_falls():
    """Coupled against uncoupled: the difference falls with the vehicle's mass ratio, by a decade
    a decade (the coupling is first order in m_v / m_b)."""
    differences = []
    for vehicle_mass in (M_V, M_V / 10, M_V / 100):
        p, _ = _passage(10.0, vehicle_mass, rate=1000.0)
        on = p.time <= L / 10.0
        exact = _closed_form(p.time[on], 10.0, vehicle_mass, p.natural_frequency[0])
        got = p.vehicle_records.acceleration[0, on]
        differences.append(np.max(np.abs(got - exact)) / np.max(np.abs(exact)))
    ratios = np.array(differences[:-1]) / np.array(differences[1:])
    assert differences[-1] < 0.005, differences
    assert np.all((ratios > 8) & (ratios < 12)), (differences, ratios)


def _line(record, rate, at, speed) -> float:
    """The Hann-windowed spectrum at ``at`` over its largest in the bridge's band (1.5-2.7 Hz)."""
    n = record.size
    spectrum = np.abs(np.fft.rfft((record - record.mean()) * np.hanning(n), 64 * n))
    f = np.fft.rfftfreq(64 * n, 1 / rate)
    return spectrum[np.argmin(np.abs(f - at))] / spectrum[(f > 1.5) & (f < 2.7)].max()


@pytest.mark.parametrize("speed", [5.0, 10.0])
def test_the_contact_point_response_has_no_line_at_the_vehicles_frequency(speed):
    """The body's spectrum carries the vehicle's line at f_v (0.13 of its bridge line at 5 m/s,
    0.26 at 10 m/s); the contact point's keeps less than a tenth of that (0.006 and 0.022 here):
    what remains is the deck's own motion in the coupled system's vehicle-like mode (the mass
    ratio is 1 %) and, at 10 m/s, the bridge lobe's tail 2.9 resolutions away."""
    p, vehicle = _passage(speed)
    on = p.time <= L / speed
    body = p.vehicle_records.acceleration
    contact = contact_acceleration(vehicle.system(), body, RATE, 20.0)[0]
    f_v = np.sqrt(vehicle.stiffness / vehicle.mass) / (2 * np.pi)
    own = _line(body[0, on], RATE, f_v, speed)
    assert own > 0.1
    assert _line(contact[on], RATE, f_v, speed) < 0.1 * own


@pytest.mark.parametrize("speed", [5.0, 10.0])
def test_the_contact_point_response_is_the_decks_motion_under_the_wheel(speed):
    """Independently of the vehicle: on a smooth road the contact rides the deck, so its
    acceleration is d^2/dt^2 of the bridge's own deflection under the wheel, from the modal
    response and the mode shapes (finite differences at the 1 ms step), within 0.1 % of its
    peak half a second from the record's ends (where the roll-off's ringing from the wheel's
    arrival has died)."""
    from vbishm.simulation.bridge.modes import modal_analysis
    from vbishm.simulation.interaction import integrate

    bridge = Bridge(
        span=L, flexural_rigidity=EI, mass_per_length=MASS, damping_ratio=0.0, n_elements=50, n_modes=2
    )
    modes = modal_analysis(bridge)
    vehicle = SprungMass(mass=M_V, stiffness=K_V, damping=0.0).system()
    dt = 1e-3
    n = int(round(L / speed / dt)) + 1
    r = integrate(modes, vehicle, SMOOTH, speed, dt, 0, n)
    deck = np.einsum("tm,tm->t", modes.shape(r.contact_position[:, 0]), r.modal_displacement)
    deck = np.gradient(np.gradient(deck, dt), dt)
    contact = contact_acceleration(vehicle, r.vehicle_acceleration.T, 1 / dt, 40.0)[0]
    mid = slice(int(0.5 / dt), n - int(0.5 / dt))
    assert np.max(np.abs(contact[mid] - deck[mid])) < 1e-3 * np.max(np.abs(deck[mid]))


@pytest.mark.parametrize(("speed", "within"), [(5.0, 0.01), (10.0, None)])
def test_one_crossing_gives_the_first_frequency_within_its_resolution(speed, within):
    """The contact point's spectrum peak against the FE model's first frequency, with its
    resolution v / L stated: within 1 % at 5 m/s for a light vehicle; at 10 m/s one crossing
    resolves 0.4 Hz (19 % of f_b), and the estimate is within that, not within 1 %."""
    p, vehicle = _passage(speed, M_V / 100)
    on = p.time <= L / speed
    contact = contact_acceleration(vehicle.system(), p.vehicle_records.acceleration, RATE, 20.0)[0]
    est = first_frequency(contact[on], RATE, (1.2, 3.0))
    assert est.resolution_hz >= speed / L * (1 - 1e-9)
    assert abs(est.frequency_hz - p.natural_frequency[0]) < est.resolution_hz
    if within is not None:
        assert abs(est.frequency_hz / p.natural_frequency[0] - 1) < within


def test_a_moving_force_has_no_contact_point_to_reconstruct():
    from vbishm.errors import ParameterError
    from vbishm.simulation.vehicle import MovingForce

    system = MovingForce().system()
    with pytest.raises(ParameterError, match="vehicle.model"):
        contact_acceleration(system, np.zeros((max(system.n_dof, 1), 10)), RATE, 20.0)


def _tiny(tmp_path, name, **simulation):
    from helpers.workflow import TINY, make_workdir

    cfg = {**TINY, "simulation": {**TINY["simulation"], **simulation}}
    return make_workdir(tmp_path / name, cfg)


def test_a_study_stores_the_instrumented_vehicles_records_beside_the_bridges(tmp_path):
    """simulation.vehicle_channels, as a user runs it: each passage file has the instrumented
    DOFs' accelerations with their noise (the noise-free records plus noise of the stated ratio),
    and the bridge's records are those of the same study without them, to the bit (their noise
    is drawn first)."""
    from helpers.workflow import snakemake

    from vbishm.files.passage_file import read_passage
    from vbishm.simulation import from_config
    from vbishm.simulation.passage import simulate

    plain = _tiny(tmp_path, "plain")
    driveby = _tiny(
        tmp_path, "driveby", vehicle_channels=["body_bounce", "front_axle"], vehicle_noise_ratio=0.1
    )
    for wd in (plain, driveby):
        snakemake(wd, "-j2", "detection", timeout=600)
    passage = "results/tiny/passages/nominal/healthy/0/test/000.nc"
    got = read_passage(driveby / passage, ("acceleration", "vehicle_acceleration"))
    assert got["vehicle_channels"] == ["body_bounce", "front_axle"]
    assert got["acceleration"].tobytes() == read_passage(plain / passage)["acceleration"].tobytes()
    import yaml
    from snakemake.utils import validate

    cfg = yaml.safe_load((driveby / "config/config.yaml").read_text())
    validate(cfg, str(driveby / "workflow/schemas/config.schema.yaml"), set_default=True)
    own = simulate(
        from_config.passage_setup(cfg), study_seed=cfg["observations"]["seed"], role="test", index=0
    )
    clean = own.vehicle_records.acceleration[[0, 2]]
    noise = got["vehicle_acceleration"] - clean
    ratio = noise.std(axis=1) / np.sqrt(np.mean(clean**2, axis=1))
    assert np.all(np.abs(ratio - 0.1) < 0.02), ratio
    # and the scrub calls every file of the study good, as a user runs it
    import subprocess
    import sys

    from helpers.workflow import REPO, env_with_path

    out = subprocess.run(
        [sys.executable, "-m", "vbishm.verify", "results/tiny"], cwd=driveby, capture_output=True, text=True,
        timeout=300, env=env_with_path(REPO / "workflow"),
    )  # fmt: skip
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]


@pytest.mark.parametrize(
    ("vehicle", "channels", "said"),
    [
        ({"model": "moving_force"}, ["mass"], "none: it has no DOFs to instrument"),
        ({}, ["axle"], "one of its DOFs: body_bounce, body_pitch, front_axle, rear_axle"),
    ],
    ids=["moving force", "no such DOF"],
)
def test_a_vehicle_channel_the_model_lacks_is_refused_before_any_job(tmp_path, vehicle, channels, said):
    from helpers.workflow import TINY, make_workdir, snakemake

    cfg = {
        **TINY,
        "vehicle": {**TINY["vehicle"], **vehicle},
        "simulation": {**TINY["simulation"], "vehicle_channels": channels},
    }
    wd = make_workdir(tmp_path / "bad", cfg)
    out = snakemake(wd, "-n", check=False, timeout=120)
    text = out.stdout + out.stderr
    assert out.returncode != 0 and "simulation.vehicle_channels[0]" in text and said in text, text[-1500:]


def _driveby_records(n, smooth=False):
    """``n`` passages of the default study with every DOF of its half car instrumented, as the
    plug-in stage hands them to a family (a passage file's attributes among them)."""
    import yaml
    from helpers.workflow import REPO
    from snakemake.utils import validate

    from vbishm.files.store import flatten
    from vbishm.plugins.contract import Records
    from vbishm.simulation import from_config
    from vbishm.simulation.passage import simulate

    cfg = yaml.safe_load((REPO / "config/config.yaml").read_text())
    cfg["simulation"]["vehicle_channels"] = ["body_bounce", "body_pitch", "front_axle", "rear_axle"]
    if smooth:
        cfg["roughness"] = {"smooth": True}
        cfg["simulation"]["noise_ratio"] = 0.0
    validate(cfg, str(REPO / "workflow/schemas/config.schema.yaml"), set_default=True)
    setup = from_config.passage_setup(cfg)
    out = []
    for i in range(n):
        p = simulate(setup, study_seed=2024, role="baseline", index=i)
        attrs = {**flatten({k: cfg[k] for k in ("bridge", "vehicle")}), "seed": i, "role": "baseline"}
        own = p.vehicle_records
        out.append(
            Records(
                p.time,
                p.sensor_x,
                p.acceleration,
                p.displacement,
                p.speed,
                setup.bridge.span,
                attrs,
                own.measured,
                own.channels,
            )  # fmt: skip
        )
    return out, p.natural_frequency[0]


def test_the_driveby_family_passes_the_plugin_contracts_conformance_suite():
    from vbishm.plugins.conformance import check_family
    from vbishm.plugins.driveby import bridge_frequency

    records, _ = _driveby_records(3)
    passed = check_family(bridge_frequency, records)
    assert "NaN handling" in passed, passed


def test_the_driveby_family_reads_the_first_frequency_within_its_resolution_on_a_smooth_road():
    """The default bridge (2.007 Hz) seen from the default truck's contact point at 10 m/s: one
    crossing of 5 s resolves 0.2 Hz, and the estimate is within it (the vehicle is 10 % of the
    bridge's modal mass, which shifts the coupled frequency by more than 1 %)."""
    from vbishm.plugins.driveby import bridge_frequency

    records, f_b = _driveby_records(2, smooth=True)
    for rec in records:
        out = bridge_frequency(rec, band=(1.2, 3.0))
        f, res = float(out.values[0, 0]), out.notes["resolution_hz"]
        assert res == pytest.approx(rec.speed / rec.span, rel=0.02)
        assert abs(f - f_b) < res, (f, f_b, res)


def test_a_study_runs_the_driveby_family_beside_the_bridge_families(tmp_path):
    """The drive-by family as a user declares it (its installed name), through the workflow:
    its features and detection beside the built-in families', each passage's resolution kept."""
    import csv

    from helpers.workflow import TINY, make_workdir, snakemake

    cfg = {
        **TINY,
        "simulation": {
            **TINY["simulation"],
            "vehicle_channels": ["body_bounce", "body_pitch", "front_axle", "rear_axle"],
        },
        "features": {
            **TINY["features"],
            "plugins": {"driveby": {"family": "driveby_frequency", "params": {"band": [1.0, 4.0]}}},
        },
    }
    wd = make_workdir(tmp_path / "study", cfg)
    snakemake(wd, "-j2", timeout=600)
    rows = list(csv.DictReader(open(wd / "results/tiny/plugins/driveby/summary.csv")))
    assert [r["case"] for r in rows] == ["healthy", "D1"] and all(r["detection_rate"] for r in rows)


def _rough(speed, n=12):
    """``n`` default passages at ``speed`` over ISO 8608 class A roads (a road each), every DOF of
    the half car instrumented (1 % accelerometer noise)."""
    import yaml
    from helpers.workflow import REPO
    from snakemake.utils import validate

    from vbishm.simulation import from_config
    from vbishm.simulation.passage import simulate

    cfg = yaml.safe_load((REPO / "config/config.yaml").read_text())
    cfg["vehicle"]["speed"] = speed
    cfg["roughness"] = {"k": None, "iso_class": "A", "per_passage": True}
    cfg["simulation"]["vehicle_channels"] = ["body_bounce", "body_pitch", "front_axle", "rear_axle"]
    cfg["simulation"]["vehicle_noise_ratio"] = 0.01
    validate(cfg, str(REPO / "workflow/schemas/config.schema.yaml"), set_default=True)
    setup = from_config.passage_setup(cfg)
    return setup, [simulate(setup, study_seed=7, role="baseline", index=i) for i in range(n)]


def test_the_axle_residual_cancels_the_road_and_is_blind_at_k_v_over_d():
    """Synthetic contacts: a road the front sees at t and the rear at t + d / v cancels; a bridge
    line both see alike vanishes at f = v / d and survives between (weight 2 |sin(pi f d / v)|)."""
    from vbishm.features.driveby import axle_residual, blind_frequencies

    rate, speed, d = 200.0, 10.0, 4.267
    t = np.arange(0.0, 8.0, 1 / rate)
    road = lambda s: np.sin(2 * np.pi * 0.31 * s) + 0.5 * np.cos(2 * np.pi * 0.73 * s + 1.0)  # noqa: E731
    inside = (t > 1.0) & (t < 6.0)
    residual = axle_residual(road(speed * t), road(speed * t - d), d, speed, rate)
    assert np.max(np.abs(residual[inside])) < 1e-3
    blind = blind_frequencies(d, speed, 5.0)
    assert blind[0] == pytest.approx(speed / d) and blind.size == 2
    for f, weight in ((blind[0], 0.0), (0.5 * blind[0], 2.0)):
        line = np.sin(2 * np.pi * f * t)
        kept = axle_residual(line, line, d, speed, rate)
        assert np.max(np.abs(kept[inside])) == pytest.approx(weight, abs=5e-3)


def test_on_a_rough_road_the_axle_residual_finds_the_frequency_that_the_contact_alone_misses():
    """ISO class A, 5 m/s, the same twelve passages: the front contact's response alone peaks at
    the road's excitation (its frequency error tens of percent); the axle residual's error is a
    third of it or less (measured here: 0.76 Hz RMS against 0.13)."""
    from vbishm.features.driveby import axle_residual, contact_acceleration, first_frequency

    setup, passages = _rough(5.0)
    system = setup.vehicle.system()
    d = float(system.offsets[0] - system.offsets[-1])
    alone, residual = [], []
    for p in passages:
        on = p.time <= setup.bridge.span / p.speed
        c = contact_acceleration(system, p.vehicle_records.measured, 100.0, 20.0)
        alone.append(first_frequency(c[0][on], 100.0, (1.2, 3.0)).frequency_hz)
        r = axle_residual(c[0], c[-1], d, p.speed, 100.0)
        residual.append(first_frequency(r[on], 100.0, (1.2, 3.0)).frequency_hz)
    f_b = passages[0].natural_frequency[0]
    rms = [float(np.sqrt(np.mean((np.array(x) - f_b) ** 2))) for x in (alone, residual)]
    assert rms[1] < rms[0] / 3, rms
    assert abs(np.mean(residual) / f_b - 1) < 0.05, np.mean(residual)


def test_a_crossing_too_short_to_part_the_bridge_from_the_vehicle_is_said_before_any_job(tmp_path):
    """The tiny study's half car at 25 m/s over 50 m: one crossing resolves 0.5 Hz, and the half
    car's own 2.15 Hz mode lies 0.14 Hz from the bridge's 2.01 Hz; the dry run says so, with the
    numbers."""
    from helpers.workflow import snakemake

    wd = _tiny(tmp_path, "short", vehicle_channels=["body_bounce"])
    out = snakemake(wd, "-n", timeout=120)
    text = out.stdout + out.stderr
    assert "simulation.vehicle_channels: one crossing at" in text and "resolves 0.5" in text, text[-1500:]
