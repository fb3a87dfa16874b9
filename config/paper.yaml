# The seed paper's study (Hasan & Rana, ICCESD 2024) as far as its text allows.
# Stated by the paper: 2 modes, ARIMA(3,0,2), k = 3 roughness (ISO 8608 A/B), a new road
# for every passage, 40 % severity for existence and location, six observations per state,
# eight sensors, H20-44 half car, Teesta bridge, 5 % damping, damage cases at L/2, L/4, 3L/4.
# Chosen here where it is silent (see README): speed 10 m/s, 1 ms Newmark step, 100 Hz
# records, 20 m approach, no free vibration, no sensor noise, 1 m damage zones, sensor
# positions every 5 m from 5 to 40 m (midspan included), 20/60 % for the severity figure.
study: paper
bridge:
  span: 50.0
  flexural_rigidity: 6.96e+10
  mass_per_length: 6818.5
  damping_ratio: 0.05
  n_elements: 100             # 0.5 m elements: every 1 m zone covers exactly 1 m
  n_modes: 2
vehicle:
  model: half_car
  speed: 10.0
roughness:
  k: 3
  spatial_frequency: [0.02, 4.0]
  approach_length: 20.0
  per_passage: true
simulation:
  time_step: 0.001
  sampling_rate: 100.0
  free_vibration: 0.0
  noise_ratio: 0.0
sensors: [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0]
damage:
  length: 1.0
  cases: {D1: 25.0, D2: 12.5, D3: 37.5}
  severities: [0.2, 0.4, 0.6]
observations:
  baseline: 6
  test: 6
  seed: 2024
features:
  arima: {order: [3, 0, 2], trend: c, engine: kalman}
detection:
  existence_sensor: 25.0
  reference: baseline
  also_in_sample: true
  covariance: sample
  threshold: {method: f, level: 0.99}
