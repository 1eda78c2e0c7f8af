experiment: sweep
name: seed
scenarios: [turn-30.yaml]
grid: {sigma: [0, 0.5, 1], outlier_rate: [0, 0.05], dropout: [0, 0.1]}
seeds: {from: 1, count: 3}
dropout_burst: 3
predictors:
  - {type: cv-kalman, process_noise: 3, measurement_noise: sigma}
  - {type: persistence}
expect:
  - {predictor: cv-kalman, metric: rmse_3d, max: 2, sigma: 1}
