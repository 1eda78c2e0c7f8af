# Does the range rate help? 50 crossing flights (vary: all), the UKF and EKF
# with and without it, each row tested against the best at its horizon over the runs.
#   chaostrack experiment comparison scenarios/shipped/experiments/crossing-range-rate.yaml
experiment: comparison
name: crossing-range-rate
description: "UKF and EKF with and without the range rate on 50 crossing flights."
scenario: ../sensors/crossing-range-rate.yaml
runs: 50
seed: 1
vary: all
