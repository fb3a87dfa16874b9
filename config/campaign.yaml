# A small simulated monitoring campaign, to be exported as measured records (the README's worked
# example of a measured study): snakemake -j2 --configfile config/campaign.yaml, then
#   python -m vbishm.measured.export results/campaign data/campaign --config config/campaign.yaml \
#       --monitor healthy/0:6 D1/0.4:6
#   snakemake -j2 --configfile data/campaign/config.yaml
# The smoke study's coarse bridge (20 elements, 2 modes) and three sensors, so that it runs in
# about a minute; 12 test passages per state: the export keeps 6 of each state as known
# test records and monitors the other 6 healthy, then the other 6 damaged, as unknown records.
study: campaign
bridge: {n_elements: 20, n_modes: 2}
vehicle: {model: half_car, speed: 25.0}
roughness: {k: 3, approach_length: 5.0, per_passage: true}
simulation: {time_step: 0.002, sampling_rate: 100.0, noise_ratio: 0.05}
sensors: [12.5, 25.0, 37.5]
damage: {length: 2.5, cases: {D1: 25.0}, severities: [0.4]}
observations: {baseline: 10, test: 12, seed: 11}
features:
  arima: {order: [1, 0, 1]}
  order_selection: {records: 1, max_p: 1, max_q: 1, d: [0]}
detection: {existence_sensor: 25.0}
plots: {dpi: 80, width: 5.0, height: 3.5}
