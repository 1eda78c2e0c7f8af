# Three targets on the CV Kalman filter's own motion model, in clutter: the
# case Stone Soup's tutorials track, for comparing trackers on the same
# detections (predictor/tracking/README.md, "Against Stone Soup").
name: three-cv-targets-clutter
description: "Three white-noise-acceleration targets (q = 0.5 m/s^2), a and b crossing at t = 100 s (c passes their meeting point at 140 s), seen every 1 s for 200 s with 5 m noise, Pd 0.9 and 10 false alarms a scan uniform in the truths' box widened by 200 m."
seed: 1
targets:
  - id: a
    source: {type: kinematic, model: cv, process_noise: 0.5, position: [0, 0, 1000], velocity: [20, 10, 0]}
  - id: b
    source: {type: kinematic, model: cv, process_noise: 0.5, position: [0, 2000, 1020], velocity: [20, -10, 0]}
  - id: c
    start: 40
    end: 180
    source: {type: kinematic, model: cv, process_noise: 0.5, position: [4000, 1000, 1000], velocity: [-20, 0, 0]}
sampling: {interval: 1, samples: 201}
sensor:
  gaussian: {sigma: 5}
  dropout: {missing_fraction: 0.1}
  clutter: {rate: 10, margin: 200}
tracker: {association: gnn, gate_probability: 0.99, max_speed: 60, confirm_hits: 3, confirm_scans: 4, delete_misses: 3}
predictors:
  - {type: cv-kalman, process_noise: 0.5, measurement_noise: 5, calibrate: false}
metrics: {horizons: [1]}
