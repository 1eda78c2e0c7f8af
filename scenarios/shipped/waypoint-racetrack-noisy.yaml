# A racetrack flown by waypoints, as a holding pattern is briefed: two laps of
# two 1 km straights, the second lap 50 m higher, the last waypoint at a time.
# The guidance law turns within 45 degrees of bank and climbs within 15
# (sim/README.md, "Waypoints"); metrics.json lists how close each waypoint was
# passed, and a waypoint the model cannot reach is a warning.
name: waypoint-racetrack-noisy
description: "Racetrack by waypoints: two laps of two 1 km straights 400 m apart, the second 50 m higher, arriving at the last waypoint at t = 200 s. Noisy sensor: 0.5 m Gaussian, 5 % missing in bursts of 3."
seed: 1
source:
  type: waypoints
  initial: {x: 0, y: 0, z: 1000, v: 30, theta: 0, psi: 0}
  max_bank: "45 deg"
  max_gamma: "15 deg"
  capture_radius: "10 m"
  points:
    - {x: "1 km", y: 0, z: 1000}
    - {x: "1 km", y: 400, z: 1000}
    - {x: 0, y: 400, z: 1000}
    - {x: 0, y: 0, z: 1000}
    - {x: "1 km", y: 0, z: 1050, v: 35}   # second lap, climbing
    - {x: "1 km", y: 400, z: 1050}
    - {x: 0, y: 400, z: 1050}
    - {x: 0, y: 0, z: 1050, t: 200}       # arrive at 200 s
sampling: {interval: "0.2 s"}
sensor:
  gaussian: {sigma: "0.5 m"}
  dropout: {missing_fraction: 0.05, burst: 3}
predictors:
  - {type: persistence}
  - {type: cv-kalman, label: cv-kalman, process_noise: 3.0, measurement_noise: 0.5}
  - {type: ca-kalman, label: ca-kalman, process_noise: 1.0, measurement_noise: 0.5}
  - {type: imm, measurement_noise: 0.5}  # CV + coordinated turn
metrics: {warmup: 20, threshold: 1.0, block: 20, horizons: [1, 5, 25]}
# What this scenario gives today (seed 1), with a 20 % margin: a change that
# makes it worse fails `chaostrack run` (exit 3).
expect:
  - {predictor: imm, metric: rmse_3d, max: 0.89}   # 0.7398 m today
