# A pair in formation, 40 m apart (inside each other's gates at first), that
# splits after 60 s, one turning left and one right, under a radar in
# clutter: whether each track stays on its own aircraft while they are
# close, and through the split.
name: formation-split
description: "Two UAVs in formation 40 m apart for 60 s, then splitting 90 deg apart; a radar 4 km south (5 m, 0.1 deg), Pd 0.9, 10 false alarms a scan; a scan a second for 120 s."
seed: 1
targets:
  - id: lead
    source:
      type: waypoints
      initial: {x: -1800, y: 0, z: 1000, v: 30, theta: 0, psi: 0}
      points: [{x: 0, y: 0, z: 1000}, {x: 900, y: 900, z: 1000}, {x: 1500, y: 1700, z: 1000}]
  - id: wing
    source:
      type: waypoints
      initial: {x: -1800, y: -40, z: 1000, v: 30, theta: 0, psi: 0}
      points: [{x: 0, y: -40, z: 1000}, {x: 900, y: -940, z: 1000}, {x: 1500, y: -1700, z: 1000}]
sampling: {interval: 1, duration: 120}
sensor:
  radar:
    site: [0, -4000, 0]
    range_sigma: 5 m
    azimuth_sigma: 0.1 deg
    elevation_sigma: 0.1 deg
    detection_probability: 0.9
    max_range: 8 km
    half_width: 60 deg
    boresight: 90 deg
    min_elevation: 0 deg
    max_elevation: 30 deg
  clutter: {rate: 10}
tracker: {association: jpda, max_speed: 60}
predictors:
  - {type: cv-kalman, process_noise: 1, measurement_noise: 5}
  - {type: imm, measurement_noise: 5}
metrics: {horizons_s: [1, 5]}
