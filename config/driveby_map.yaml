# The drive-by detectability map: config/driveby.yaml's bridge, truck, sensors and families (the
# bridge's ARIMA and deflection families beside the truck's three) over the two axes that decide
# drive-by, the truck's speed and the road's ISO 8608 class: each cell's detection, and each
# family's map of rate, AUC and location error over speed x road (results/driveby_map/
# detectability.nc and plugins/<name>/detectability.nc; docs/findings.md). Every key: config/README.md.
study: driveby_map
bridge:
  span: 50.0
  flexural_rigidity: 6.96e+10
  mass_per_length: 6818.5
  damping_ratio: 0.05
  n_elements: 100             # 0.5 m elements: every 1 m zone covers exactly 1 m
  n_modes: 4                   # every mode below the record's 40 Hz pass band (f4 = 32 Hz)
vehicle:
  model: half_car              # AASHTO H20-44
  speed: 5.7                   # the grid's (5.7 m/s: f_b d / v = 1.5, the bridge at the axle residual's peak)
  speed_variation: 0.05        # a test truck held at its speed by its driver: +-5 %
  mass_variation: 0.02         # the same truck: fuel and driver, +-2 %
  body_mass: 16337.0
  pitch_inertia: 24791.0
  axle_masses: [700.0, 1100.0]
  suspension_stiffness: [4.0e+5, 1.0e+6]
  suspension_damping: [1.0e+4, 2.0e+4]
  tyre_stiffness: [1.75e+6, 3.5e+6]
  axle_distances: [3.502, 0.765]
roughness:
  k: 2.5                       # the grid's (2.5 and 3.5: ISO 8608 classes A and B, their geometric means)
  spatial_frequency: [0.02, 4.0]
  approach_length: 20.0
  per_passage: true            # a road each: on one road the drive-by estimate locks (docs/findings.md)
simulation:
  time_step: 0.001
  sampling_rate: 100.0
  free_vibration: 0.0
  noise_ratio: 0.05            # a mid-grade accelerometer on a 0.03 m/s2 RMS response
  displacement_noise_ratio: 0.02  # 0.07 mm on a 3.5 mm RMS deflection: between a laser sensor and a camera
  vehicle_channels: [body_bounce, body_pitch, front_axle, rear_axle]  # the instrumented truck
  vehicle_noise_ratio: 0.01    # its accelerometers: 1 % of each record's RMS
  wheel_deflection: true       # and a deflectometer at its front wheel (a TSD's or laser vibrometer's record)
  wheel_deflection_noise_ratio: 0.02  # 0.07 mm on its 3.5 mm deflection, as the bridge's displacement sensors
sensors: [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0]
damage:
  length: 1.0
  cases: {D1: 25.0}            # the existence sensor's zone: one case keeps the map's six cells in minutes
  severities: [0.2, 0.4, 0.6]
observations:
  baseline: 20
  test: 10
  seed: 2024
features:
  arima: {order: [3, 0, 2], trend: c, engine: kalman}
  deflection: {enabled: true, source: displacement, cutoff: 1.0, position_step: 0.5, speed_error: 0.0}
  plugins:
    driveby: {family: driveby_frequency, params: {band: [1.2, 3.0]}}  # the truck's view
    # the seed's method from the truck: ARIMA(3,0,2) of its body's accelerometer (of the contact
    # point's response the fit lands at other optima on other CPUs: docs/findings.md)
    truck_arima: {family: driveby_arima, params: {order: [3, 0, 2], response: channel, channel: body_bounce}}
    # the deck's flexibility under the truck's wheel, at the sensors' stations: the line's
    # quasi-static part (rolled off to zero at 0.9 Hz, below the truck's body bounce at 1.24 Hz)
    # over the truck's weight, weighed within 0.5 % before each run
    wheel: {family: driveby_deflection, params: {cutoff: 0.6, weight_error: 0.005}}
detection:
  existence_sensor: 25.0
  reference: baseline
  covariance: sample
  threshold: {method: f, level: 0.99}
grid:
  vehicle.speed: [5.7, 10.0, 15.0]  # 5.7 and 15 m/s near the residual's peaks, 10 m/s near its null
  roughness.k: [2.5, 3.5]           # ISO 8608 classes A and B (Gd(n0) = 16e-6 and 64e-6 m^3)
