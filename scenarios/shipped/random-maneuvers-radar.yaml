# The random-maneuver flight seen by a radar at a fixed site.
name: random-maneuvers-radar
description: "Seeded random maneuvers watched by a radar 3 km off the start: 5 m in range, 0.1 deg in azimuth and elevation (about 5 m across at 3 km, growing with range), 0.5 m/s range rate, 90 % detection. The filters are given each measurement's converted covariance."
seed: 1
source:
  type: uav3dof
  initial: {x: 0, y: 0, z: 1000, v: 30, theta: 0, psi: 0}   # m, m/s, deg
  maneuvers:
    - {maneuver: random, duration: 60, seed: 7}
sampling: {interval: 0.2}
sensor:
  radar:
    site: [1500, -2500, 0]         # m
    range_sigma: 5 m
    azimuth_sigma: 0.1 deg          # from the x axis towards y
    elevation_sigma: 0.1 deg
    range_rate_sigma: 0.5 m/s       # recorded in trajectory.csv
    detection_probability: 0.9      # a missed detection is a missing sample
    max_range: 20 km
    min_elevation: 0 deg
    covariance: true                # each measurement's J diag(s^2) J^T to the filters
predictors:
  - {type: persistence}
  - {type: cv-kalman, label: cv-kalman, process_noise: 3.0, measurement_noise: 5.0}
  - {type: ca-kalman, label: ca-kalman, process_noise: 1.0, measurement_noise: 5.0}
  - {type: imm, measurement_noise: 5.0}  # CV + coordinated turn
  - {type: otp-ssct-robust}
metrics: {warmup: 20, threshold: 5.0, block: 20, horizons: [1, 5, 25]}
# What this scenario gives today (seed 1), with a 20 % margin: a change that
# makes it worse fails `chaostrack run` (exit 3).
expect:
  - {predictor: imm, metric: rmse_3d, max: 8.4}     # 6.951 m today
  - {predictor: ca-kalman, metric: rmse_3d, max: 8.5} # 7.077 m today
