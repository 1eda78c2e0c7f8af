# The shipped two-uavs-crossing (scenarios/shipped/tracking) with a Python
# predictor tracking beside the built-in ones:
#   chaostrack run examples/python/two-uavs-crossing-python.yaml --python examples/python/cv_kalman.py
# Two UAVs whose paths cross while they turn, under a radar in clutter: the
# same detections tracked by each predictor in a tracker of its own, so that
# predicting a target's own dynamics better can be seen to associate better
# (predictor/tracking/README.md, "Any predictor").
name: two-uavs-crossing-python
description: "Two UAVs at 30 m/s, 30 m apart in height, crossing near the origin with a 60-90 deg turn each just before; a radar 5 km south (10 m in range, 0.1 deg in angle), Pd 0.9, 20 false alarms a scan over its field of view; one scan a second for 150 s."
seed: 1
targets:
  - id: east
    source:
      type: waypoints
      initial: {x: -2500, y: -300, z: 1000, v: 30, theta: 0, psi: 0}
      points: [{x: -600, y: -300, z: 1000}, {x: 300, y: 600, z: 1000}, {x: 300, y: 2500, z: 1000}]
  - id: north
    source:
      type: waypoints
      initial: {x: 300, y: -2500, z: 1030, v: 30, theta: 0, psi: 90}
      points: [{x: 300, y: -600, z: 1030}, {x: -300, y: 300, z: 1030}, {x: -2500, y: 400, z: 1030}]
sampling: {interval: 1, duration: 150}
sensor:
  radar:
    site: [0, -5000, 0]
    range_sigma: 10 m
    azimuth_sigma: 0.1 deg
    elevation_sigma: 0.1 deg
    detection_probability: 0.9
    max_range: 10 km
    half_width: 60 deg
    boresight: 90 deg
    min_elevation: 0 deg
    max_elevation: 30 deg
  clutter: {rate: 20}
tracker: {association: gnn, gate_probability: 0.99, max_speed: 60}
predictors:
  - {type: cv-kalman, process_noise: 1, measurement_noise: 10}
  - {type: imm, measurement_noise: 10}
  - {type: otp-ssct-robust}
  - {type: analog}
  - {type: cv-kalman-py, process_noise: 1, measurement_noise: 10}  # examples/python/cv_kalman.py
metrics: {horizons_s: [1, 5, 10]}
