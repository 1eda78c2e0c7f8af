experiment: sweep
name: seed-radar
scenarios: [random-maneuvers-radar.yaml]
grid: {sigma: [5], detection_probability: [1, 0.5], delay: [0, 0.5]}
seeds: [1, 2]
predictors:
  - {type: cv-kalman, process_noise: 3, measurement_noise: 5}
