# A study that runs in seconds, for the workflow tests.
study: tiny
bridge: {n_elements: 20, n_modes: 2}
vehicle: {model: half_car, speed: 25.0}
roughness: {k: 3, approach_length: 5.0, per_passage: true}
simulation: {time_step: 0.002, sampling_rate: 100.0, noise_ratio: 0.05}
sensors: [12.5, 25.0, 37.5]
damage: {length: 2.5, cases: {D1: 25.0}, severities: [0.4]}
observations: {baseline: 4, test: 2, seed: 7}
features:
  arima: {order: [1, 0, 1]}
  order_selection: {records: 1, max_p: 1, max_q: 1, d: [0]}
detection: {existence_sensor: 25.0}
plots: {dpi: 60, width: 4.0, height: 3.0}
# passages_per_job is left at its default (auto: a state's passages a job), as a user's study
# runs; tests/test_workflow.py's PER_PASSAGE (one job a passage) is for the tests that follow
# single passages' jobs, logs and reruns
