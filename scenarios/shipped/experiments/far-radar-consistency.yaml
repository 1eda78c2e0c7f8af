# Which filters' stated uncertainty stays honest at long range with large
# angle errors? 400 runs of the far-radar flight, each its own straight
# truth (position, heading) and noise (vary: all): per horizon the fraction
# of samples at which the NEES averaged over the 400 runs lies inside
# chi2(400 x 3) / 400 (anees_inside in horizons.csv), and the fraction of
# runs whose own mean NEES lies in its 95 % interval. Run it with
#   chaostrack experiment comparison scenarios/shipped/experiments/far-radar-consistency.yaml
experiment: comparison
name: far-radar-consistency
description: "Consistency of the converted, unbiased converted, EKF and UKF filters 50 km from a radar of 0.5 deg angle errors, over 400 runs."
scenario: ../sensors/far-radar.yaml
runs: 400
seed: 1
vary: all
