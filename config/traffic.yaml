# Real traffic: the default study's bridge, road and sensors under a fleet instead of one test
# truck. Three classes after EN 1991-2's fatigue lorries for long-distance traffic (two-axle
# rigid, three-axle rigid, five-axle tractor-semitrailer; config/README.md), each loaded or
# empty, gross weights over a factor of three, speeds 22 m/s +- 20 %. 1 m x 40 % damage at
# midspan and at a quarter span. The deflection family conditions each passage on its
# weigh-in-motion axles (features.deflection.conditioning: auto); README.md reports it beside
# the unconditioned run (the command in its traffic section).
study: traffic
bridge:
  span: 50.0
  flexural_rigidity: 6.96e+10
  mass_per_length: 6818.5
  damping_ratio: 0.05
  n_elements: 100             # 0.5 m elements: every 1 m zone covers exactly 1 m
  n_modes: 4                   # every mode below the record's 40 Hz pass band (f4 = 32 Hz)
traffic:
  speed: {mean: 22.0, std: 2.5, range: [17.6, 26.4]}    # 80 km/h, +- 20 %
  classes:
    two_axle:                  # AASHTO H20-44 half car, 178 kN nominal
      share: 0.2
      vehicle: {model: half_car}
      gross_weight:
        range: [6.0e+4, 1.8e+5]
        modes: [{share: 0.4, mean: 8.0e+4, std: 1.0e+4}, {share: 0.6, mean: 1.5e+5, std: 1.5e+4}]
    three_axle:                # FLM4 lorry 2, 310 kN nominal
      share: 0.1
      vehicle: {model: rigid_truck}
      gross_weight:
        range: [1.0e+5, 3.0e+5]
        modes: [{share: 0.4, mean: 1.3e+5, std: 1.5e+4}, {share: 0.6, mean: 2.5e+5, std: 2.0e+4}]
    five_axle:                 # VBI-2D's tractor-semitrailer, 392 kN nominal
      share: 0.7
      vehicle: {model: articulated_truck}
      gross_weight:
        range: [1.4e+5, 4.4e+5]
        modes: [{share: 0.35, mean: 1.6e+5, std: 1.5e+4}, {share: 0.65, mean: 3.8e+5, std: 3.0e+4}]
  flow:                        # heavy vehicles per hour and lane: another truck at times
    following: 150.0           # in the passage's lane, at least 2 s behind (front to front)
    opposing: 150.0            # in the other lane, from the far end
    min_headway: 2.0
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
  displacement_noise_ratio: 0.02  # of each record's RMS
sensors: [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0]
damage:
  length: 1.0
  cases: {D1: 25.0, D2: 12.5}
  severities: [0.4]
observations:
  baseline: 40
  test: 100                    # per state: false alarms near 1 % need more than 20 to be seen
  seed: 2024
features:
  arima: {order: [3, 0, 2], trend: c, engine: kalman}
  deflection:
    enabled: true
    source: displacement
    cutoff: 1.0
    position_step: 0.5
    speed_error: 0.01          # axle detectors: 1 %
    conditioning: auto         # influence lines from each passage's weigh-in-motion axles
    axle_load_error: 0.05      # weigh-in-motion per axle, 5 % (COST 323 class B(10); config/README.md)
detection:
  existence_sensor: 25.0
  reference: baseline
  covariance: sample
  threshold: {method: f, level: 0.99}
  # the deflection family tests what the healthy fleet's own leading patterns cannot explain
  # (a subspace detector: the fewest directions explaining 99 % of the baseline's scatter)
  deflection_nuisance: {components: auto, variance_explained: 0.99}
