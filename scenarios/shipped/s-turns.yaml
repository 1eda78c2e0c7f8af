# S-turns: alternating 45-degree banked turns, 10 s each.
name: s-turns
description: "S-turns: alternating 45-degree banked turns, 10 s each."
seed: 1
source:
  type: uav3dof
  initial: {x: 0, y: 0, z: 1000, v: 30, theta: 0, psi: 0}   # m, m/s, deg
  maneuvers:        # angles in degrees, durations in s
    - {maneuver: level, duration: 5}
    - {maneuver: turn, duration: 10, bank: 45}
    - {maneuver: turn, duration: 10, bank: -45}
    - {maneuver: turn, duration: 10, bank: 45}
    - {maneuver: turn, duration: 10, bank: -45}
    - {maneuver: turn, duration: 10, bank: 45}
    - {maneuver: level, duration: 5}
sampling: {interval: 0.2}
predictors:
  - {type: persistence}
  - {type: cv-kalman, label: cv-kalman, process_noise: 3.0, measurement_noise: 0.01}
  - {type: ca-kalman, label: ca-kalman, process_noise: 1.0, measurement_noise: 0.01}
  - {type: imm, measurement_noise: 0.01}  # CV + coordinated turn
metrics: {warmup: 20, threshold: 1.0, block: 20, horizons: [1, 5, 25]}  # horizons in samples: 0.2, 1 and 5 s
# What this scenario gives today (seed 1), with a 20 % margin: a change that
# makes it worse fails `chaostrack run` (exit 3).
expect:
  - {predictor: imm, metric: rmse_3d, max: 0.094}   # 0.07764 m today
