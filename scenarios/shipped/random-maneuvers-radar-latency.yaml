# The radar run with 0.5 s of jittered latency: each measurement
# arrives 0.4-0.6 s after it was taken (uniform), so they often overtake one
# another. The filters re-filter from their stored history; the window
# predictors insert into their window.
name: random-maneuvers-radar-latency
description: "random-maneuvers-radar with each measurement arriving 0.4 to 0.6 s late (uniform jitter), out of order; scored at the prediction times as ever."
seed: 1
source:
  type: uav3dof
  initial: {x: 0, y: 0, z: 1000, v: 30, theta: 0, psi: 0}
  maneuvers:
    - {maneuver: random, duration: 60, seed: 7}
sampling: {interval: 0.2}
sensor:
  radar:
    site: [1500, -2500, 0]
    range_sigma: 5 m
    azimuth_sigma: 0.1 deg
    elevation_sigma: 0.1 deg
    range_rate_sigma: 0.5 m/s
    detection_probability: 0.9
    max_range: 20 km
    min_elevation: 0 deg
    covariance: true
  latency: {delay: 0.4 s, jitter: 0.2 s, distribution: uniform}
predictors:
  - {type: persistence}
  - {type: cv-kalman, label: cv-kalman, process_noise: 3.0, measurement_noise: 5.0}
  - {type: ca-kalman, label: ca-kalman, process_noise: 1.0, measurement_noise: 5.0}
  - {type: imm, measurement_noise: 5.0}
  - {type: otp-ssct-robust}
metrics: {warmup: 20, threshold: 5.0, block: 20, horizons: [1, 5, 25]}
# What this scenario gives today (seed 1), with a 20 % margin.
expect:
  - {predictor: imm, metric: rmse_3d, max: 12.9}             # 10.72 m today
  - {predictor: otp-ssct-robust, metric: rmse_3d, max: 18.6} # 15.48 m today
