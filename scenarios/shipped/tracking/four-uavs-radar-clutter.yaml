# Four UAVs flying waypoints through one another's paths, seen by a radar in
# clutter uniform over its field of view: the second scenario tracked by
# chaostrack and Stone Soup on the same detections
# (predictor/tracking/README.md, "Against Stone Soup").
name: four-uavs-radar-clutter
description: "Four UAVs (30-35 m/s, 1000-1060 m up) whose paths cross near the middle, two of them turning; a radar 5 km south, 10 m in range and 0.1 deg in angle (about 9 m across at 5 km), Pd 0.9, 20 false alarms a scan uniform in range (to 10 km), azimuth (+-60 deg) and elevation (0-30 deg)."
seed: 1
targets:
  - id: east
    source:
      type: waypoints
      initial: {x: -2000, y: 0, z: 1000, v: 30, theta: 0, psi: 0}
      points: [{x: 2000, y: 0, z: 1000}]
  - id: north
    source:
      type: waypoints
      initial: {x: 0, y: -2000, z: 1040, v: 30, theta: 0, psi: 90}
      points: [{x: 0, y: 2000, z: 1040}]
  - id: dogleg
    start: 10
    source:
      type: waypoints
      initial: {x: -1500, y: 1500, z: 1020, v: 35, theta: 0, psi: -45}
      points: [{x: -200, y: 200, z: 1020}, {x: 1500, y: 600, z: 1020}]
  - id: hook
    source:
      type: waypoints
      initial: {x: 1500, y: 1500, z: 1060, v: 30, theta: 0, psi: -135}
      points: [{x: 200, y: 100, z: 1060}, {x: -500, y: -1500, z: 1060}]
sampling: {interval: 1, duration: 130}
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
tracker: {association: gnn, gate_probability: 0.99, max_speed: 60, confirm_hits: 3, confirm_scans: 4, delete_misses: 3}
predictors:
  - {type: cv-kalman, process_noise: 2, measurement_noise: 10, calibrate: false}
metrics: {horizons: [1]}
