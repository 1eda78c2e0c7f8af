# The shipped recorded flight (../recorded-flight.yaml: t,lat,lon,alt with
# jittered timestamps and a 2 s gap) as a target in clutter: the recording is
# the truth, a position sensor adds 2 m of noise, misses 10 % of the samples
# and 15 false alarms a scan fall in the flight's box widened by 300 m.
name: recorded-flight-clutter
description: "A recorded flight tracked in clutter: 2 m noise, Pd 0.9, 15 false alarms a scan, one scan every 0.2 s."
seed: 1
targets:
  - id: recorded
    source: {type: csv, file: ../tracks/recorded-flight.csv, columns: geodetic}
sampling: {interval: 0.2}
sensor:
  gaussian: {sigma: 2}
  dropout: {missing_fraction: 0.1}
  clutter: {rate: 15, margin: 300}
tracker: {association: jpda, max_speed: 60}
predictors:
  - {type: cv-kalman, process_noise: 3.0, measurement_noise: 2}
  - {type: imm, measurement_noise: 2}
metrics: {horizons_s: [1, 5]}
