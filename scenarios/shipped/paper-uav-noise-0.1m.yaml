# Experiment 3 of the paper (Section 6.3, Table 4): a randomly generated
# maneuvering UAV trajectory, 300 samples at 0.2 s; the first 20 samples are
# the initial window, the latter 280 are predicted online and scored. The
# paper gives neither the initial state nor the maneuvers: ours are fixed by
# the seed (see README.md).
name: paper-uav-noise-0.1m
description: "Paper experiment 3: random UAV maneuvers, 300 samples at 0.2 s, sensor noise 0.1 m."
seed: 1
source:
  type: uav3dof
  initial: {x: 0, y: 0, z: 1000, v: 30, theta: 0, psi: 0}
  maneuvers:
    - {maneuver: random, duration: 59.8, seed: 2022}
sampling: {interval: 0.2, samples: 300}
sensor:
  gaussian: {sigma: 0.1}
predictors:
  - {type: persistence}
  - {type: cv-kalman, label: cv-kalman, process_noise: 3.0, measurement_noise: 0.1}
  - {type: ca-kalman, label: ca-kalman, process_noise: 1.0, measurement_noise: 0.1}
  - {type: imm, measurement_noise: 0.1}  # CV + coordinated turn
  - {type: lstm, tau: [5, 6, 6], m: 2, window: 20}  # experiment 3's learners on OTP-SSCT's window
  - {type: klms, tau: [5, 6, 6], m: 2, window: 20}
  - {type: krls, tau: [5, 6, 6], m: 2, window: 20}
  - {type: svr, tau: [5, 6, 6], m: 2, window: 20}
  - {type: otp-ssct, tau: [5, 6, 6], m: 2, order: 3, window: 20}       # the paper's method (PSO)
  - {type: otp-ssct-wls, tau: [5, 6, 6], m: 2, order: 3, window: 20}   # the same fitness, exact
metrics: {warmup: 20, threshold: 1.0, block: 20, horizons: [1, 5, 25]}  # horizons in samples: 0.2, 1 and 5 s
# What this scenario gives today (seed 1), with a 20 % margin: a change that
# makes it worse fails `chaostrack run` (exit 3).
expect:
  - {predictor: imm, metric: rmse_3d, max: 0.29}   # 0.24 m today
  - {predictor: otp-ssct, metric: rmse_3d, max: 4.4}   # 3.61 m today
