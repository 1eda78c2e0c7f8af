# For the image snapshots: a mixture whose members also run alone, so that
# weights.png and the video's weight bars draw each member in its own
# predictor's colour. A level turn of 30 degrees of bank after 8 s.
name: mixture-snapshot
seed: 3
source:
  type: uav3dof
  initial: {x: 0, y: 0, z: 500, v: 25, theta: 0, psi: 0}
  maneuvers:
    - {maneuver: level, duration: 8}
    - {maneuver: turn, duration: 16, bank: 30}
sampling: {interval: 0.2}
sensor: {gaussian: {sigma: 1.0}, dropout: {probability: 0.03, burst: 2}}
predictors:
  - {type: cv-kalman, label: cv-kalman, process_noise: 3.0, measurement_noise: 1.0}
  - {type: ca-kalman, label: ca-kalman, process_noise: 1.0, measurement_noise: 1.0}
  - type: mixture
    members:
      - {type: cv-kalman, label: cv-kalman, process_noise: 3.0, measurement_noise: 1.0}
      - {type: ca-kalman, label: ca-kalman, process_noise: 1.0, measurement_noise: 1.0}
      - {type: persistence}
metrics: {warmup: 20, threshold: 1.0, block: 20, horizons: [1, 5]}
