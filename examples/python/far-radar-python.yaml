# The shipped far radar (scenarios/shipped/sensors/far-radar.yaml) with a
# UKF written in Python on the radar's own readings beside the built-in one:
#   chaostrack run examples/python/far-radar-python.yaml \
#       --python examples/python/radar_ukf.py --out DIR
name: far-radar-python
description: "A straight flight 50 km from a radar of 0.5 deg angle errors: the Python cv-ukf-py beside the built-in cv-ukf."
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
    covariance: true
predictors:
  - {type: cv-ukf-py, process_noise: 0.1, calibrate: false}
  - {type: cv-ukf, process_noise: 0.1, calibrate: false}
metrics: {warmup: 100, horizons: [1, 5]}
outputs: {video: false}
