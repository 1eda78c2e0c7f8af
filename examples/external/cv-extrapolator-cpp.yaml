# A predictor in C++ (examples/external/cv_extrapolator.cpp, built as the
# README says into build/cv_extrapolator) beside the
# built-in filters on a noisy 30-degree turn: `chaostrack run` on this file.
name: external-cv-extrapolator-cpp
description: "The shipped turn-30-noisy with a constant-velocity extrapolator in another process, in C++."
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
  - {type: external, label: cv-extrapolator-cpp, command: [../../build/cv_extrapolator], parameters: {sigma: 1.0}}
  - {type: cv-kalman, process_noise: 3.0, measurement_noise: 1.0}
  - {type: persistence}
metrics: {warmup: 20, horizons: [1, 5, 25]}
outputs: {video: false}
