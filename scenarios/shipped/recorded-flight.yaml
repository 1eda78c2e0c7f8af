# A recorded flight from a CSV file of t,lat,lon,alt (WGS-84), converted to a
# local east-north-up frame about its first sample. Its timestamps jitter by
# up to 30 ms and it has a 2 s gap: the 0.2 s grid interpolates between
# recorded samples at most 0.2 s apart, and the gap becomes missing samples.
# The recording is the truth; the sensor adds 0.5 m of noise on top.
name: recorded-flight
description: "A recorded flight (t,lat,lon,alt) with irregular timestamps and a 2 s gap."
seed: 1
source:
  type: csv
  file: tracks/recorded-flight.csv
  columns: geodetic
sampling: {interval: 0.2}
sensor:
  gaussian: {sigma: 0.5}
predictors:
  - {type: persistence}
  - {type: cv-kalman, process_noise: 3.0, measurement_noise: 0.5}
  - {type: ca-kalman, process_noise: 1.0, measurement_noise: 0.5}
  - {type: imm, measurement_noise: 0.5}  # CV + coordinated turn
metrics: {warmup: 20, threshold: 1.0, block: 20, horizons: [1, 5, 25]}  # horizons in samples: 0.2, 1 and 5 s
# What this scenario gives today (seed 1), with a 20 % margin: a change that
# makes it worse fails `chaostrack run` (exit 3).
expect:
  - {predictor: imm, metric: rmse_3d, max: 1.3}   # 1.014 m today
