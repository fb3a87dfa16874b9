# The weather study with a third feature family of a user's own: the bridge's first natural
# frequency identified from each passage's free vibration (examples/vbishm-modal, installed with
# pip as a user installs a plug-in), beside the ARIMA and deflection families under a year of
# weather (Z24 showed temperature moves the frequencies most). Every record runs 10 s past the
# truck's exit; otherwise config/weather.yaml's physics, passages and detection.
study: modal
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
  free_vibration: 10.0         # 10 s recorded after the truck leaves: the modal family needs the free vibration
  noise_ratio: 0.05            # a mid-grade accelerometer on a 0.03 m/s2 RMS response
  displacement_noise_ratio: 0.02  # 0.07 mm on a 3.5 mm RMS deflection: between a laser sensor and a camera
environment: {}               # a year from 2025-01-01; every key's default in config/README.md
sensors: [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0]
damage:
  length: 1.0
  cases: {D1: 25.0, D2: 12.5}
  severities: [0.4]
observations:
  baseline: 40                 # spread over the year: regression fits a slope per coefficient
  test: 20
  seed: 2024
features:
  arima: {order: [3, 0, 2], trend: c, engine: kalman}
  deflection: {enabled: true, source: displacement, cutoff: 1.0, position_step: 0.5, speed_error: 0.0}
  plugins:
    modal:                     # the third family, a separate package: pip install ./examples/vbishm-modal
      family: modal
      params: {bands: [[1.0, 3.5]], vehicle_m: 5.0}  # the first mode (2.01 Hz); the H20-44 is 4.3 m long
detection:
  existence_sensor: 25.0
  reference: baseline
  covariance: sample
  threshold: {method: f, level: 0.99}
  compensation: {method: regression}
