# A truth drawn from the CV Kalman filter's own model (white-noise
# acceleration, q = 1 m/s^2), measured with 1 m noise: the matched filter is
# consistent, one told a tenth of the process noise is overconfident. Run by
# consistency-cv.yaml, each run its own truth and noise.
name: kinematic-cv
description: "CV truth, q = 1 m/s^2, 1 m sensor noise: a matched CV filter and one with q / 10."
source: {type: kinematic, model: cv, process_noise: 1, position: [0, 0, 1000], velocity: [30, 5, 0]}
sampling: {interval: 0.2, samples: 1000}
sensor: {gaussian: {sigma: 1}}
# calibrate: false: the filters' own covariances as stated are what is tested
# (by default the calibration would replace q-tenth's once it proves
# overconfident).
predictors:
  - {type: cv-kalman, label: matched, process_noise: 1, measurement_noise: 1, calibrate: false}
  - {type: cv-kalman, label: q-tenth, process_noise: 0.1, measurement_noise: 1, calibrate: false}
metrics: {warmup: 50, horizons: [5, 25]}
outputs: {plots: false, video: false}
