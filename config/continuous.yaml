# Two continuous spans: a precast-beam deck of two 25 m spans made continuous over its pier, as
# Irish and British highway bridges of standard Y-beams are built, with the section of the
# standard 25 m Y-beam deck (Li 2006, Appendix A: E 35 GPa, I 1.3901 m^4, 18358 kg/m; the table
# VBI-2D's beam properties use). Damage in each span, 2 m from the pier (its hogging region),
# and a seized abutment bearing; the default study's truck, road, noise and passages. The
# deflection family's template, zone fit and bound come from the girder's own FE statics, and
# it asks of each state whether a bearing or a zone explains it. A strain gauge at every sensor
# and the strain family beside them: every zone lies between gauges, which one redundant lets
# the gauges detect but not place (docs/findings.md, strain). Every key: config/README.md.
study: continuous
bridge:
  span: 50.0
  spans: [25.0, 25.0]
  supports:                    # pinned abutments and pier, each on a rigid seat
    - {vertical: rigid, rotational: 0.0}
    - {vertical: rigid, rotational: 0.0}
    - {vertical: rigid, rotational: 0.0}
  flexural_rigidity: 4.865e+10 # E I = 3.5e10 N/m^2 x 1.3901 m^4 (Li 2006)
  mass_per_length: 18358.0     # Li 2006
  damping_ratio: 0.05          # as the default study
  n_elements: 100              # 0.5 m elements, 50 a span: every 1 m zone covers exactly 1 m
  n_modes: 5                   # every mode below the record's 40 Hz pass band (f5 = 36.8 Hz)
vehicle:
  model: half_car              # AASHTO H20-44
  speed: 10.0
  speed_variation: 0.05
  mass_variation: 0.02
  body_mass: 16337.0
  pitch_inertia: 24791.0
  axle_masses: [700.0, 1100.0]
  suspension_stiffness: [4.0e+5, 1.0e+6]
  suspension_damping: [1.0e+4, 2.0e+4]
  tyre_stiffness: [1.75e+6, 3.5e+6]
  axle_distances: [3.502, 0.765]
roughness:
  k: 3
  spatial_frequency: [0.02, 4.0]
  approach_length: 20.0
  per_passage: false
simulation:
  time_step: 0.001
  sampling_rate: 100.0
  free_vibration: 0.0
  noise_ratio: 0.05
  displacement_noise_ratio: 0.02
  strain_gauge_depth: 1.0      # a gauge at every sensor, 1 m below the neutral axis (as config/strain.yaml)
  strain_noise_ratio: 0.02
sensors: [5.0, 10.0, 15.0, 20.0, 30.0, 35.0, 40.0, 45.0]  # none on the pier (it does not deflect)
damage:
  length: 1.0
  cases:
    D1: 12.5                   # span 1, midspan
    D2: 37.5                   # span 2, midspan
    D3: 23.0                   # span 1, 2 m from the pier: hogging moment
    B1: {support: 0}           # the first abutment's bearing seized (fixity factor, config/README.md)
  severities: [0.2, 0.4]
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
  existence_sensor: 15.0
  reference: baseline
  covariance: sample
  threshold: {method: f, level: 0.99}
