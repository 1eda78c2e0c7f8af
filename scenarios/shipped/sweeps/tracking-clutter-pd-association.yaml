# The two UAVs crossing (tracking/two-uavs-crossing) over clutter rate x
# detection probability x association: 0, 20 and 60 false alarms a scan x
# Pd 0.9 and 0.7 x GNN and JPDA, 10 seeds, the CV Kalman filter and the IMM
# tracking (240 cases). sigma is the radar's range sigma (its angle sigmas
# as given). tracking.csv and summary.md have each tracker's GOSPA with its
# seed-level test against the best at that setting.
#   chaostrack sweep scenarios/shipped/sweeps/tracking-clutter-pd-association.yaml
experiment: sweep
name: tracking-clutter-pd-association
description: "Two UAVs crossing under a radar, over clutter rate, detection probability and association."
scenarios: [../tracking/two-uavs-crossing.yaml]
grid:
  sigma: [10]
  detection_probability: [0.9, 0.7]
  clutter_rate: [0, 20, 60]
  association: [gnn, jpda]
seeds: {from: 1, count: 10}
predictors:
  - {type: cv-kalman, process_noise: 1, measurement_noise: 10}
  - {type: imm, measurement_noise: 10}
expect:
  # Median GOSPA over the seeds at every setting, with a 20 % margin over
  # today's worst (25.3 m: the CV filter under JPDA at Pd 0.7 and 60 false alarms).
  - {predictor: "*", metric: gospa, max: 30.4}
