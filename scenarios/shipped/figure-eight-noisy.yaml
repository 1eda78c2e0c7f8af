# A figure-eight written as pilots think of it: a full left turn, then a full
# right one, each ending where it has turned 360 degrees (no durations to
# compute). Positive bank turns left (scenarios/README.md, "Axes and signs").
name: figure-eight-noisy
description: "Figure-eight: a 360-degree left turn and a 360-degree right turn at 35 degrees of bank, written as heading changes. Noisy sensor: 0.5 m Gaussian, 5 % missing in bursts of 3."
seed: 1
source:
  type: uav3dof
  initial: {x: 0, y: 0, z: 1000, v: "60 kt", theta: 0, psi: 0}
  maneuvers:
    - {maneuver: level, duration: "5 s"}
    - {maneuver: turn, bank: "35 deg", heading_change: "360 deg"}   # left
    - {maneuver: turn, bank: "-35 deg", heading_change: "360 deg"}  # right
    - {maneuver: level, duration: "5 s"}
sampling: {interval: "0.2 s"}
sensor:
  gaussian: {sigma: "0.5 m"}
  dropout: {missing_fraction: 0.05, burst: 3}   # 5 % of the samples missing, in bursts of 3
predictors:
  - {type: persistence}
  - {type: cv-kalman, label: cv-kalman, process_noise: 3.0, measurement_noise: 0.5}
  - {type: ca-kalman, label: ca-kalman, process_noise: 1.0, measurement_noise: 0.5}
  - {type: imm, measurement_noise: 0.5}  # CV + coordinated turn
metrics: {warmup: 20, threshold: 1.0, block: 20, horizons: [1, 5, 25]}  # horizons in samples: 0.2, 1 and 5 s
# What this scenario gives today (seed 1), with a 20 % margin: a change that
# makes it worse fails `chaostrack run` (exit 3).
expect:
  - {predictor: imm, metric: rmse_3d, max: 0.97}   # 0.8110 m today
