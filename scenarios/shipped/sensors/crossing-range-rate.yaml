# A target passing 1 km from a radar whose angles are coarse
# (1 deg: 17-50 m across at 1-3 km) but whose range rate is fine (0.2 m/s):
# across the line of sight the range rate carries the velocity the angles
# give only slowly. The UKF and EKF with the range rate against without it.
#   chaostrack experiment comparison scenarios/shipped/experiments/crossing-range-rate.yaml
name: crossing-range-rate
description: "A target passing 1 km from a radar of 1 deg angles and 0.2 m/s range rate: UKF and EKF with and without the range rate."
seed: 1
source: {type: kinematic, model: cv, process_noise: 1, position: [1000, -3000, 300], velocity: [0, 50, 0]}
sampling: {interval: 1, samples: 120}
sensor:
  radar:
    site: [0, 0, 0]
    range_sigma: 5 m
    azimuth_sigma: 1 deg
    elevation_sigma: 1 deg
    range_rate_sigma: 0.2 m/s
    max_range: 100 km
    min_elevation: -90 deg
    covariance: true
predictors:
  - {type: cv-ukf, label: ukf-range-rate, process_noise: 1}
  - {type: cv-ukf, label: ukf, range_rate: false, process_noise: 1}
  - {type: cv-ekf, label: ekf-range-rate, process_noise: 1}
  - {type: cv-ekf, label: ekf, range_rate: false, process_noise: 1}
  - {type: cv-kalman, process_noise: 1, measurement_noise: 50}
metrics: {warmup: 10, horizons: [1, 5, 10]}
outputs: {video: false}
