# Is the stated uncertainty honest? 400 runs of a truth drawn from the
# CA Kalman filter's own model, each run its own truth and noise (vary: all):
# per horizon, the fraction of runs whose mean NEES lies in its own 95 %
# interval (for the run's effective sample count), and the Monte Carlo test
# (the NEES averaged over the runs at each sample against chi2(400 d) / 400).
# A consistent filter lands in both about 95 % of the time. Run it with
#   chaostrack experiment comparison scenarios/shipped/experiments/consistency-ca.yaml
experiment: comparison
name: consistency-ca
description: "Consistency of the CA Kalman filter on its own model, matched and with q / 10, over 400 runs."
scenario: consistency/kinematic-ca.yaml
runs: 400
seed: 1
vary: all
