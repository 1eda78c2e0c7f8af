# A truth drawn from the CA Kalman filter's own model (Wiener-process
# acceleration, q = 0.1 m/s^2 per step), measured with 1 m noise: the matched filter is
# consistent, one told a tenth of the process noise is overconfident. Run by
# consistency-ca.yaml, each run its own truth and noise.
name: kinematic-ca
description: "CA truth, q = 0.1 m/s^2 per step, 1 m sensor noise: a matched CA filter and one with q / 10."
source: {type: kinematic, model: ca, process_noise: 0.1, position: [0, 0, 1000], velocity: [30, 5, 0]}
sampling: {interval: 0.2, samples: 1000}
sensor: {gaussian: {sigma: 1}}
predictors:
  - {type: ca-kalman, label: matched, process_noise: 0.1, measurement_noise: 1}
  - {type: ca-kalman, label: q-tenth, process_noise: 0.01, measurement_noise: 1}
metrics: {warmup: 50, horizons: [5, 25]}
outputs: {plots: false, video: false}
