# The plugin's line-fit predictor (line_fit.cpp) beside the built-in filters on
# a noisy 30-degree turn:
#   chaostrack run examples/plugin/line-fit.yaml --plugin build/plugin/line_fit.so
# (or name the plugin here: plugins: [../../build/plugin/line_fit.so]).
name: plugin-line-fit
description: "The shipped turn-30-noisy with a least-squares line from a run-time plugin."
seed: 1
source:
  type: uav3dof
  initial: {x: 0, y: 0, z: 1000, v: 30, theta: 0, psi: 0}
  maneuvers:
    - {maneuver: level, duration: 10}
    - {maneuver: turn, duration: 50, bank: 30}
sampling: {interval: 0.2}
sensor:
  gaussian: {sigma: 1.0}
  outliers: {model: contamination, rate: 0.02, scale: 10}
  dropout: {probability: 0.02, burst: 3}
predictors:
  - {type: line-fit, samples: 8}
  - {type: cv-kalman, process_noise: 3.0, measurement_noise: 1.0}
  - {type: persistence}
metrics: {warmup: 20, horizons: [1, 5, 25]}
outputs: {video: false}
