# Ablation of OTP-SSCT on experiment 2 (Lorenz-X): each part switched off in
# turn, for the faithful (PSO) and the exact (WLS) identification.
name: paper-lorenz-x-ablation
description: "OTP-SSCT parts switched off in turn on the paper's Lorenz-X run."
seed: 1
source:
  type: lorenz
  initial: [1, 0, 0]
  observe: x
  integrator: {method: rk4, step: 0.02}
sampling: {interval: 0.02, samples: 700}
predictors:
  - {type: otp-ssct, label: pso-all, tau: 8, m: 5, window: 200}
  - {type: otp-ssct, label: pso-no-window, tau: 8, m: 5, window: 200, dynamic_window: false}
  - {type: otp-ssct, label: pso-no-weights, tau: 8, m: 5, window: 200, spatiotemporal_weights: false}
  - {type: otp-ssct, label: pso-no-compensation, tau: 8, m: 5, window: 200, residual_compensation: false}
  - {type: otp-ssct-wls, label: wls-all, tau: 8, m: 5, window: 200}
  - {type: otp-ssct-wls, label: wls-no-window, tau: 8, m: 5, window: 200, dynamic_window: false}
  - {type: otp-ssct-wls, label: wls-no-weights, tau: 8, m: 5, window: 200, spatiotemporal_weights: false}
  - {type: otp-ssct-wls, label: wls-no-compensation, tau: 8, m: 5, window: 200, residual_compensation: false}
  - {type: otp-ssct-wls, label: wls-none, tau: 8, m: 5, window: 200, dynamic_window: false, spatiotemporal_weights: false, residual_compensation: false}
  - {type: otp-ssct-wls, label: wls-auto-embedding, window: 200}
metrics: {warmup: 200, threshold: 0.2, block: 50}
# What this scenario gives today (seed 1), with a 20 % margin: a change that
# makes it worse fails `chaostrack run` (exit 3).
expect:
  - {predictor: pso-all, metric: rmse_3d, max: 0.64}   # 0.5274 m today
