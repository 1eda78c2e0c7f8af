# A predictor written in Python (examples/python/cv_kalman.py) on the shipped
# radar run with latency, gated in CI like a built-in one:
#   chaostrack run examples/python/radar-latency-python.yaml \
#       --python examples/python/cv_kalman.py --junit junit.xml --out DIR
#   chaostrack compare DIR BASE_DIR       (a regression exits 3)
# The source and sensor are random-maneuvers-radar-latency's.
name: radar-latency-python
description: "random-maneuvers-radar-latency with a constant-velocity Kalman filter in Python beside the built-in one and the IMM, at 1, 5 and 25 samples ahead."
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
  - {type: cv-kalman-py, process_noise: 3.0, measurement_noise: 5.0}
  # The same filter's region calibrated from its own errors, in place of its
  # own covariance (too small here: process_noise 3 for random maneuvers).
  - {type: cv-kalman-py, label: cv-kalman-py-calibrated, process_noise: 3.0,
     measurement_noise: 5.0, calibrate: {coverage: 0.95, window: 200}}
  - {type: cv-kalman, process_noise: 3.0, measurement_noise: 5.0}
  - {type: imm, measurement_noise: 5.0}
metrics: {warmup: 20, threshold: 5.0, block: 20, horizons: [1, 5, 25]}
outputs: {video: false}
# What it gives today (seed 1), with a 20 % margin; and the full radar
# covariance no worse than the built-in filter's diagonal of it.
expect:
  - {predictor: cv-kalman-py, metric: rmse_3d, max: 28.7}               # 23.89 m today
  - {predictor: cv-kalman-py, metric: rmse_3d, horizon: 5, max: 47.6}   # 39.64 m
  - {predictor: cv-kalman-py, metric: rmse_3d, horizon: 25, max: 183.7} # 153.1 m
  - {predictor: cv-kalman-py, metric: rmse_3d, max_ratio: 1.0, of: cv-kalman} # 0.963 today
  # Its calibrated region covers the measurement 95 % of the time (0.956,
  # 0.959 and 0.927 today; its own covariance 0.345 to 0.389).
  - {predictor: cv-kalman-py-calibrated, metric: coverage_95, min: 0.93}
  - {predictor: cv-kalman-py-calibrated, metric: coverage_95, horizon: 5, min: 0.93}
  - {predictor: cv-kalman-py-calibrated, metric: coverage_95, horizon: 25, min: 0.9}
