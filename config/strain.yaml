# Strain gauges beside the displacement sensors: the default study's bridge, damage, road and
# passages, with a gauge at every sensor on the girder's soffit and the strain family
# strain_lines (the gauges' quasi-static lines) beside ARIMA and the deflection family. On one
# simple span the moment does not depend on the stiffness: a gauge sees a zone only where it
# stands in it (D1 at the 25 m gauge), not between gauges (D2, D3). docs/findings.md, strain.
# Every key: config/README.md.
study: strain
bridge:
  span: 50.0
  flexural_rigidity: 6.96e+10
  mass_per_length: 6818.5
  damping_ratio: 0.05
  n_elements: 100             # 0.5 m elements: every 1 m zone covers exactly 1 m
  n_modes: 4                   # every mode below the record's 40 Hz pass band (f4 = 32 Hz)
vehicle:
  model: half_car              # AASHTO H20-44
  speed: 10.0
  speed_variation: 0.05        # a test truck held at 10 m/s by its driver: +-5 %
  mass_variation: 0.02         # the same truck: fuel and driver, +-2 %
  body_mass: 16337.0
  pitch_inertia: 24791.0
  axle_masses: [700.0, 1100.0]
  suspension_stiffness: [4.0e+5, 1.0e+6]
  suspension_damping: [1.0e+4, 2.0e+4]
  tyre_stiffness: [1.75e+6, 3.5e+6]
  axle_distances: [3.502, 0.765]
roughness:
  k: 3                         # ISO 8608 A/B boundary, as the paper
  spatial_frequency: [0.02, 4.0]
  approach_length: 20.0
  per_passage: false           # one road for the whole study
simulation:
  time_step: 0.001
  sampling_rate: 100.0
  free_vibration: 0.0
  noise_ratio: 0.05            # a mid-grade accelerometer on a 0.03 m/s2 RMS response
  displacement_noise_ratio: 0.02  # 0.07 mm on a 3.5 mm RMS deflection: between a laser sensor and a camera
  strain_gauge_depth: 1.0      # the soffit 1 m below the neutral axis (an assumed section: the lines' shape, not their scale, is detected)
  strain_noise_ratio: 0.02     # a foil gauge: about 0.5 microstrain on the 25 microstrain midspan peak
sensors: [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0]
damage:
  length: 1.0
  cases: {D1: 25.0, D2: 12.5, D3: 37.5}
  severities: [0.2, 0.4, 0.6]
observations:
  baseline: 20
  test: 10
  seed: 2024
features:
  arima: {order: [3, 0, 2], trend: c, engine: kalman}
  deflection: {enabled: true, source: displacement, cutoff: 1.0, position_step: 0.5, speed_error: 0.0}
  plugins:
    strain: {family: strain_lines, params: {cutoff: 1.0, position_step: 0.5}}  # the gauges' lines
detection:
  existence_sensor: 25.0
  reference: baseline
  covariance: sample
  threshold: {method: f, level: 0.99}
