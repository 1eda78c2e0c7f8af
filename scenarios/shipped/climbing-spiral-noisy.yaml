# Climbing spiral: 30-degree banked turn while climbing at 8 degrees.
name: climbing-spiral-noisy
description: "Climbing spiral: 30-degree banked turn while climbing at 8 degrees. Noisy sensor: 1 m Gaussian, 2 % outliers of 10 m, dropout bursts of 3 starting at 2 % of the samples (5.8 % missing)."
seed: 1
source:
  type: uav3dof
  initial: {x: 0, y: 0, z: 1000, v: 30, theta: 0, psi: 0}   # m, m/s, deg
  maneuvers:        # angles in degrees, durations in s
    - {maneuver: level, duration: 5}
    - {maneuver: maneuver, duration: 55, bank: 30, gamma: 8}
sampling: {interval: 0.2}
sensor:
  gaussian: {sigma: 1.0}                                  # m, per axis
  outliers: {model: contamination, rate: 0.02, scale: 10} # 2 % of samples get N(0, 10^2) more
  dropout: {probability: 0.02, burst: 3}                  # bursts of 3 missing samples
predictors:
  - {type: persistence}
  - {type: cv-kalman, label: cv-kalman, process_noise: 3.0, measurement_noise: 1.0}
  - {type: ca-kalman, label: ca-kalman, process_noise: 1.0, measurement_noise: 1.0}
  - {type: imm, measurement_noise: 1.0}  # CV + coordinated turn
metrics: {warmup: 20, threshold: 1.0, block: 20, horizons: [1, 5, 25]}  # horizons in samples: 0.2, 1 and 5 s
# What this scenario gives today (seed 1), with a 20 % margin: a change that
# makes it worse fails `chaostrack run` (exit 3).
expect:
  - {predictor: imm, metric: rmse_3d, max: 2.2}   # 1.814 m today
