# When does the method work? A detectability map over damage severity x damage length x
# sensor noise, for midspan damage, on one road with operational variability.
# Grid dimensions are wildcards: growing any of them reruns only the new cells/states.
study: detectability
bridge:
  n_elements: 100              # 0.5 m elements: 1, 2 and 5 m zones are exact
  n_modes: 4
vehicle:
  model: half_car
  speed: 10.0
  speed_variation: 0.05
  mass_variation: 0.02
roughness:
  k: 3
  per_passage: false
simulation:
  time_step: 0.001
  sampling_rate: 100.0
  noise_ratio: 0.05            # overridden by the grid
sensors: [12.5, 25.0, 37.5]
damage:
  cases:
    L1: {centre: 25.0, length: 1.0}
    L2: {centre: 25.0, length: 2.0}
    L5: {centre: 25.0, length: 5.0}
  severities: [0.1, 0.2, 0.4, 0.6]
observations:
  baseline: 20
  test: 20
  seed: 2024
features:
  arima: {order: [3, 0, 2], trend: c, engine: kalman}
detection:
  existence_sensor: 25.0
  reference: baseline
  threshold: {method: f, level: 0.99}
grid:
  simulation.noise_ratio: [0.01, 0.05, 0.2]
