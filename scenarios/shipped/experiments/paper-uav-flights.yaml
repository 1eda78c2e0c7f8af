# The paper's UAV case over flights, not one: `vary: all` gives each of the 10
# runs its own random-maneuver flight, initial position (+-100 m) and heading
# (+-10 deg) as well as its own noise, so the deterministic baselines spread
# and the seed-level verdicts speak of flights and noise. Table 4 (one flight,
# one noise draw, `vary: predictors`) is the paper's protocol; this is the
# comparison a tracking engineer would trust. truths.png draws the flights.
#   chaostrack experiment comparison scenarios/shipped/experiments/paper-uav-flights.yaml
experiment: comparison
name: paper-uav-flights
description: "The paper's UAV case over 10 flights and noise draws: ours, the robust OTP-SSCT, the Kalman filters and the IMM."
scenario: ../paper-uav.yaml
runs: 10
seed: 1
vary: all
variation: {position: 100 m, heading: 10 deg}
predictors:
  - {type: otp-ssct, label: ours, tau: [5, 6, 6], m: 2, order: 3, window: 20}
  - {type: otp-ssct-robust}
  - {type: persistence}
  - {type: cv-kalman, process_noise: 3.0, measurement_noise: 0.01}
  - {type: ca-kalman, process_noise: 1.0, measurement_noise: 0.01}
  - {type: imm, measurement_noise: 0.01}
