# Experiment 2 of the paper (Section 6.2, Table 3): the x coordinate of the
# Lorenz system (sigma 10, r 28, b 8/3) from (1, 0, 0) by RK4 with step 0.02,
# 700 samples; the first 200 are the initial window, the last 500 are
# predicted one step ahead and scored. The paper counts errors above 0.2.
name: paper-lorenz-x
description: "Paper experiment 2: Lorenz-X, RK4 step 0.02, 700 samples, last 500 scored."
seed: 1
source:
  type: lorenz
  sigma: 10
  r: 28
  b: 2.6666666666666665
  initial: [1, 0, 0]
  observe: x
  integrator: {method: rk4, step: 0.02}
sampling: {interval: 0.02, samples: 700}
predictors:
  - {type: persistence}
  - {type: cv-kalman, process_noise: 200, measurement_noise: 0.01}
  - {type: ca-kalman, process_noise: 100, measurement_noise: 0.01}
  - {type: otp-ssct, tau: 8, m: 5, order: 3, window: 200}      # the paper's method (PSO)
  - {type: otp-ssct-wls, tau: 8, m: 5, order: 3, window: 200}  # the same fitness, solved exactly
metrics: {warmup: 200, threshold: 0.2, block: 50}
# What this scenario gives today (seed 1), with a 20 % margin: a change that
# makes it worse fails `chaostrack run` (exit 3).
expect:
  - {predictor: otp-ssct, metric: rmse_3d, max: 0.46}   # 0.3812 m today
