# A target flying straight 50 km from a radar of large angle errors: 5 m
# in range, 0.5 deg in azimuth and elevation (440 m across), so
# r sigma_theta^2 / sigma_r is 0.76, above Lerro and Bar-Shalom's 0.4
# (1993), where the conversion to x, y, z is biased by r (1 - e^{-s^2/2})
# (1.9 m in range, which the filter's averaging makes large against its own
# range error) and its covariance, linearised at the noisy reading, is wrong.
# The truth is drawn from the filters' own constant-velocity model, so only
# the measurement model can be at fault. Its 400-run consistency table:
# experiments/far-radar-consistency.yaml.
name: far-radar
description: "Straight flight 50 km from a radar with 5 m range and 0.5 deg angle errors: the converted-measurement filter against the EKF, UKF and unbiased converted filters."
seed: 1
source: {type: kinematic, model: cv, process_noise: 0.1, position: [50000, 2000, 3000], velocity: [20, 60, 0]}
sampling: {interval: 1, samples: 300}
sensor:
  radar:
    site: [0, 0, 0]
    range_sigma: 5 m
    azimuth_sigma: 0.5 deg
    elevation_sigma: 0.5 deg
    range_rate_sigma: 0.5 m/s
    max_range: 100 km
    min_elevation: -90 deg
    covariance: true   # each measurement's linearised J diag(s^2) J^T to the filters
# calibrate: false: the covariances the filters state are what is tested.
predictors:
  - {type: cv-kalman, label: cv-kalman, process_noise: 0.1, measurement_noise: 5, calibrate: false}
  - {type: cv-ekf, label: converted, measurement: converted, process_noise: 0.1, calibrate: false}
  - {type: cv-ekf, label: unbiased, measurement: unbiased, process_noise: 0.1, calibrate: false}
  - {type: cv-ekf, label: ekf, range_rate: false, process_noise: 0.1, calibrate: false}
  - {type: cv-ukf, label: ukf, range_rate: false, process_noise: 0.1, calibrate: false}
metrics: {warmup: 100, horizons: [1, 5]}
outputs: {video: false}
