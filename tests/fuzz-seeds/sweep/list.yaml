experiment: sweep
name: seed-list
scenarios: [turn-30.yaml]
list: [{sigma: 0.1}, {sigma: 1, outlier_rate: 0.05}, {sigma: 3, dropout: 0.1}]
seeds: [1, 2]
predictors: [{type: imm, measurement_noise: sigma}]
