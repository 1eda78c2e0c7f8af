# Ablation of OTP-SSCT on experiment 3: each part switched off in turn, for
# the faithful (PSO) and the exact (WLS) identification.
name: paper-uav-ablation
description: "OTP-SSCT parts switched off in turn on the paper's UAV run."
seed: 1
source:
  type: uav3dof
  initial: {x: 0, y: 0, z: 1000, v: 30, theta: 0, psi: 0}
  maneuvers:
    - {maneuver: random, duration: 59.8, seed: 2022}
sampling: {interval: 0.2, samples: 300}
predictors:
  - {type: otp-ssct, label: pso-all, tau: [5, 6, 6], m: 2, window: 20}
  - {type: otp-ssct, label: pso-no-window, tau: [5, 6, 6], m: 2, window: 20, dynamic_window: false}
  - {type: otp-ssct, label: pso-no-weights, tau: [5, 6, 6], m: 2, window: 20, spatiotemporal_weights: false}
  - {type: otp-ssct, label: pso-no-compensation, tau: [5, 6, 6], m: 2, window: 20, residual_compensation: false}
  - {type: otp-ssct, label: pso-none, tau: [5, 6, 6], m: 2, window: 20, dynamic_window: false, spatiotemporal_weights: false, residual_compensation: false}
  - {type: otp-ssct-wls, label: wls-all, tau: [5, 6, 6], m: 2, window: 20}
  - {type: otp-ssct-wls, label: wls-no-window, tau: [5, 6, 6], m: 2, window: 20, dynamic_window: false}
  - {type: otp-ssct-wls, label: wls-no-weights, tau: [5, 6, 6], m: 2, window: 20, spatiotemporal_weights: false}
  - {type: otp-ssct-wls, label: wls-no-compensation, tau: [5, 6, 6], m: 2, window: 20, residual_compensation: false}
  - {type: otp-ssct-wls, label: wls-none, tau: [5, 6, 6], m: 2, window: 20, dynamic_window: false, spatiotemporal_weights: false, residual_compensation: false}
  - {type: otp-ssct-wls, label: wls-auto-embedding, window: 20}
metrics: {warmup: 20, threshold: 1.0, block: 20, horizons: [1, 5, 25]}  # horizons in samples: 0.2, 1 and 5 s
# What this scenario gives today (seed 1), with a 20 % margin: a change that
# makes it worse fails `chaostrack run` (exit 3).
expect:
  - {predictor: pso-all, metric: rmse_3d, max: 2.4}   # 1.968 m today
