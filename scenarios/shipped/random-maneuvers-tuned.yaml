# Baselines declared tuned: the Kalman filters and the IMM fitted before the
# run (`tune:`) for their 1 s RMSE on training seeds 101-105, beside each its
# twin at the shipped settings. The seeds draw the sensor noise: the
# training runs fly the same random maneuvers (their schedule has a seed of
# its own) under other noise than the scored seed 1. The tuned values are
# in scenario.resolved.yaml and, with what they were tuned on, in
# metrics.json.
name: random-maneuvers-tuned
description: "Random maneuvers, 1 m sensor noise; the CV, CA and IMM baselines tuned on seeds 101-105 beside their shipped settings."
seed: 1
source:
  type: uav3dof
  initial: {x: 0, y: 0, z: 1000, v: 30, theta: 0, psi: 0}
  maneuvers:
    - {maneuver: random, duration: 60}
sampling: {interval: 0.2}
sensor:
  gaussian: {sigma: 1.0}
predictors:
  - {type: persistence}
  - {type: cv-kalman, process_noise: 3.0, measurement_noise: 1.0}
  - {type: cv-kalman, label: cv-kalman-tuned, process_noise: 3.0, measurement_noise: 1.0,
     tune: {params: [process_noise, measurement_noise], objective: rmse_3d@5, train_seeds: "101-105", budget: 30}}
  - {type: ca-kalman, process_noise: 1.0, measurement_noise: 1.0}
  - {type: ca-kalman, label: ca-kalman-tuned, process_noise: 1.0, measurement_noise: 1.0,
     tune: {params: [process_noise, measurement_noise], objective: rmse_3d@5, train_seeds: "101-105", budget: 30}}
  - {type: imm, measurement_noise: 1.0}
  - {type: imm, label: imm-tuned, measurement_noise: 1.0,
     tune: {params: [measurement_noise, cv_process_noise, turn_rate_noise], objective: rmse_3d@5, train_seeds: "101-105", budget: 30}}
  - {type: otp-ssct-robust}
metrics: {warmup: 20, threshold: 1.0, block: 20, horizons: [1, 5, 25]}
# What it gives today (seed 1), with a 20 % margin, and each tuned filter no
# worse at 1 s than its shipped twin.
expect:
  - {predictor: imm-tuned, metric: rmse_3d, horizon: 5, max: 4.64}   # 3.863 m today
  - {predictor: imm-tuned, metric: rmse_3d, horizon: 5, max_ratio: 1.0, of: imm}                # 0.907
  - {predictor: cv-kalman-tuned, metric: rmse_3d, horizon: 5, max_ratio: 1.0, of: cv-kalman}    # 0.740
  - {predictor: ca-kalman-tuned, metric: rmse_3d, horizon: 5, max_ratio: 1.01, of: ca-kalman}   # 1.000
