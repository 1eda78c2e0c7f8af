# Straight and level flight at 30 m/s.
name: straight-level
description: "Straight and level flight at 30 m/s."
seed: 1
source:
  type: uav3dof
  initial: {x: 0, y: 0, z: 1000, v: 30, theta: 0, psi: 0}   # m, m/s, deg
  maneuvers:        # angles in degrees, durations in s
    - {maneuver: level, duration: 60}
sampling: {interval: 0.2}
predictors:
  - {type: persistence}
  - {type: cv-kalman, label: cv-kalman, process_noise: 3.0, measurement_noise: 0.01}
  - {type: ca-kalman, label: ca-kalman, process_noise: 1.0, measurement_noise: 0.01}
  - {type: imm, measurement_noise: 0.01}  # CV + coordinated turn
metrics: {warmup: 20, threshold: 1.0, block: 20, horizons: [1, 5, 25]}  # horizons in samples: 0.2, 1 and 5 s
# Noise-free straight flight is predicted exactly up to rounding (1e-9 m);
# a change that makes it worse fails `chaostrack run` (exit 3).
expect:
  - {predictor: imm, metric: rmse_3d, max: 1e-09}   # 1.148e-13 m today
