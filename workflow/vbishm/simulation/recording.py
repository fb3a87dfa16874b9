"""What a passage keeps of its integration: the bridge's sensor records and the vehicle's own.

All are filtered and decimated from the integration's steps to the sampling rate
(:mod:`vbishm.simulation.sampling`); the sensors' records get their noise here.

A strain gauge's record is the curvature at its section times its distance from the neutral
axis. Summed over a few modes, the curvature under a moving load converges slowly (the moment's
kink under each axle needs every mode: ten modes miss 4 % of a midspan load's moment), so it is
taken by the mode-acceleration method [1]_: the exact static curvature under the contacts'
forces at each step (the FE model's moment lines over the section's EI), plus the modes'
dynamic part, each mode's coordinate less its static share. The deflection under the crossing
vehicle's front wheel (a traffic-speed-deflectometer-like record [2]_ [3]_) is taken the same way.

References
----------
.. [1] R. R. Craig and A. J. Kurdila, *Fundamentals of Structural Dynamics*, 2nd ed., Wiley,
   2006, sec. 14.6 (the mode-acceleration method).
.. [2] E. J. OBrien and J. Keenahan, "Drive-by damage detection in bridges using the
   apparent profile", *Struct. Control Health Monit.* 22, 813-825, 2015.
.. [3] A. Malekjafarian, D. Martinez and E. J. OBrien, "The feasibility of using laser
   Doppler vibrometer measurements from a passing vehicle for bridge damage detection",
   *Shock Vib.* 2018, 9385171.
"""

from __future__ import annotations

import numpy as np

from vbishm.records import VehicleRecords
from vbishm.simulation.sampling import add_noise, decimate, filter_half_length


def sensor_records(setup, modes, response, start: int, count: int, noise_rng):
    """The sensors' accelerations (m s^-2) and displacements (m), decimated to the sampling rate
    from the integration's modal response, with their noise.

    Parameters
    ----------
    setup : PassageSetup
        The passage's set-up: its simulation's rates and noise ratios, and the sensors (m).
    modes : Modes
        The bridge's modes in the passage's state.
    response : Response
        The event's integration (:func:`vbishm.simulation.interaction.integrate_event`).
    start : int
        The step of the record's first sample (the front contact's arrival).
    count : int
        Samples recorded.
    noise_rng : numpy.random.Generator or None
        The sensor noise's stream (:mod:`vbishm.streams`); None for noise-free records.
    """
    sim = setup.simulation
    factor = sim.decimation
    half = filter_half_length(factor)
    # the bridge is at rest until the front contact arrives, so zeros are its true past
    lead = max(0, half - start)
    modal = np.concatenate([response.modal_displacement, response.modal_acceleration], axis=1)
    modal = np.concatenate([np.zeros((lead, modal.shape[1])), modal], axis=0)
    modal_rec = decimate(modal, start + lead, count, factor)  # (count, 2 n_modes)
    nm = modes.frequencies.size
    shapes = modes.shape(np.asarray(setup.sensors))  # (sensor, mode)
    displacement = shapes @ modal_rec[:, :nm].T
    acceleration = shapes @ modal_rec[:, nm:].T
    if sim.noise_ratio > 0 or sim.displacement_noise_ratio > 0:
        if noise_rng is None:
            raise ValueError("sensor noise needs a noise stream")
        # accelerometers first, then displacement sensors, from the passage's one noise stream
        acceleration = add_noise(acceleration, sim.noise_ratio, noise_rng)
        displacement = add_noise(displacement, sim.displacement_noise_ratio, noise_rng)
    return acceleration, displacement


def strain_records(
    setup, modes, response, loads, lines, rigidity: np.ndarray, start: int, count: int
) -> np.ndarray:
    """The sensors' strains (m/m, tension positive) at the sampling rate, noise-free.

    Parameters
    ----------
    setup : PassageSetup
        The passage's set-up: the sensors (m), the rates and ``simulation.strain_gauge_depth``
        (m below the neutral axis; negative above it).
    modes : Modes
        The bridge's modes in the passage's state.
    response : Response
        The event's integration (:func:`vbishm.simulation.interaction.integrate_event`).
    loads : ContactLoads
        The contacts' downward forces on the deck (N) and the modes under them
        (:func:`~vbishm.simulation.contacts.contact_loads`).
    lines : MomentLines
        The sensors' moment influence lines in this state
        (:func:`~vbishm.simulation.bridge.statics.moment_lines`).
    rigidity : ndarray (sensor,)
        EI at each sensor's section in this state, N m^2.
    start, count : int
        The step of the record's first sample, and the samples recorded.
    """
    sim = setup.simulation
    factor = sim.decimation
    half = filter_half_length(factor)
    pos = response.contact_position
    moment = np.einsum("ksj,sj->sk", lines(pos), loads.forces)  # sagging, N m: (steps, sensor)
    q_static = loads.static_share(modes)
    curvature_shapes = modes.shape(np.asarray(setup.sensors, float), derivative=2)  # (sensor, mode)
    curvature = moment / rigidity + (response.modal_displacement - q_static) @ curvature_shapes.T
    lead = max(0, half - start)
    curvature = np.concatenate([np.zeros((lead, curvature.shape[1])), curvature], axis=0)
    return sim.strain_gauge_depth * decimate(curvature, start + lead, count, factor).T


def wheel_deflection_record(setup, modes, response, loads, flex, start: int, count: int) -> np.ndarray:
    """The deck's deflection under the crossing vehicle's front contact (m, upward positive) at
    the sampling rate, noise-free: what a traffic speed deflectometer's lasers give once the
    road's profile is differenced out [2]_, or a laser vibrometer's integrated velocity [3]_.

    By the mode-acceleration method as the strains: the static deflection there under every
    contact's force (the FE model's flexibility, exact), plus the modes' dynamic part. 0 while
    the contact is off the deck.

    Parameters
    ----------
    setup : PassageSetup
        The passage's set-up (its rates).
    modes : Modes
        The bridge's modes in the passage's state.
    response : Response
        The event's integration (:func:`vbishm.simulation.interaction.integrate_event`); its
        contact 0 is the crossing vehicle's front contact.
    loads : ContactLoads
        The contacts' downward forces on the deck (N) and the modes under them, from the
        record's first step less the decimation filter's reach on
        (:func:`~vbishm.simulation.contacts.contact_loads`).
    flex : Flexibility
        The FE model's flexibility in this state (:func:`~vbishm.simulation.bridge.flexibility.flexibility`).
    start, count : int
        The step of the record's first sample, and the samples recorded.
    """
    factor = setup.simulation.decimation
    half = filter_half_length(factor)
    # before the front contact's arrival (less the filter's reach) it is off the deck: w = 0
    first = loads.from_step
    pos, forces = response.contact_position[first:], loads.forces[first:]
    # the flexibility between the wheels, continuous and smooth as they roll, at every
    # sample's step and linearly between (the forces, which are not smooth, at every step)
    steps = np.arange(pos.shape[0])
    coarse = np.unique(np.r_[steps[::factor], steps[-1]])
    g = flex.under(pos[coarse], 0)
    g = np.stack([np.interp(steps, coarse, column) for column in g.T], axis=1)
    static = np.einsum("sj,sj->s", g, forces)
    dynamic = (response.modal_displacement - loads.static_share(modes))[first:]
    lead = max(0, half - start)
    w = np.zeros(response.contact_position.shape[0] + lead)
    w[w.size - pos.shape[0] :] = static + np.einsum("sm,sm->s", loads.shapes[:, 0], dynamic)
    return decimate(w[:, None], start + lead, count, factor)[:, 0]


def vehicle_records(vsys, response, start: int, count: int, factor: int) -> VehicleRecords:
    """The crossing vehicle's own DOFs (the event's first vehicle) at the sampling rate, filtered
    and decimated as the bridge's records are, and its contacts' positions.

    Parameters
    ----------
    vsys : VehicleSystem
        The crossing vehicle's system (its DOFs come first in the event's).
    response : Response
        The event's integration (:func:`vbishm.simulation.interaction.integrate_event`).
    start : int
        The step of the record's first sample (the front contact's arrival).
    count : int
        Samples recorded.
    factor : int
        Integration steps per sample.
    """
    nv = vsys.n_dof
    both = np.concatenate(
        [response.vehicle_displacement[:, :nv], response.vehicle_acceleration[:, :nv]], axis=1
    )
    half = filter_half_length(factor)
    # before the record the vehicle rides the approach: its own past, not zeros
    lead = max(0, half - start)
    both = np.concatenate([np.repeat(both[:1], lead, axis=0), both], axis=0)
    rec = decimate(both, start + lead, count, factor)
    picks = start + factor * np.arange(count)
    return VehicleRecords(
        dof_names=tuple(vsys.dof_names),
        displacement=rec[:, :nv].T,
        acceleration=rec[:, nv:].T,
        contact_position=response.contact_position[picks, : vsys.offsets.size].T,
    )


def measured_channels(
    own: VehicleRecords, channels: tuple[str, ...], noise_ratio: float, noise_rng
) -> VehicleRecords:
    """The vehicle's records with its instrumented DOFs' accelerometer records, noise added.

    The noise comes after the bridge's sensors' from the passage's one noise stream, so that a
    study without vehicle channels draws every bridge record's noise as before.

    Parameters
    ----------
    own : VehicleRecords
        The vehicle's noise-free records (:func:`vehicle_records`).
    channels : tuple of str
        The instrumented DOFs (``simulation.vehicle_channels``).
    noise_ratio : float
        Noise std as a fraction of each record's RMS.
    noise_rng : numpy.random.Generator or None
        The passage's noise stream; None for noise-free records.
    """
    from dataclasses import replace

    rows = [own.dof_names.index(c) for c in channels]
    measured = own.acceleration[rows]
    if noise_ratio > 0:
        if noise_rng is None:
            raise ValueError("sensor noise needs a noise stream")
        measured = add_noise(measured, noise_ratio, noise_rng)
    return replace(own, channels=tuple(channels), measured=measured)
