# The radar run (random-maneuvers-radar) over detection probability x
# latency: Pd in {1, 0.9, 0.7, 0.5} x delay in {0, 0.2, 0.5, 1} s (plus the
# scenario's jitter: none) x 10 seeds x 4 predictors (640 cases). sigma is the
# radar's range sigma; its angle sigmas scale with it (here: as given).
#   chaostrack sweep scenarios/shipped/sweeps/radar-detection-delay.yaml
experiment: sweep
name: radar-detection-delay
description: "The radar run over detection probability and latency."
scenarios: [../random-maneuvers-radar.yaml]
grid:
  sigma: [5]
  detection_probability: [1, 0.9, 0.7, 0.5]
  delay: [0, 0.2, 0.5, 1.0]
seeds: {from: 1, count: 10}
predictors:
  - {type: persistence}
  - {type: cv-kalman, process_noise: 3.0, measurement_noise: 5.0}
  - {type: imm, measurement_noise: 5.0}
  - {type: otp-ssct-robust}
