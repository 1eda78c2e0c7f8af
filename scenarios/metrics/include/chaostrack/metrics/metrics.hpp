#pragma once
// The metrics room: scores any predictor's one-step predictions against a
// reference; it knows nothing of predictors (target chaostrack::metrics).
// Accuracy metrics of one-step predictions (the paper's Section 6: MSE, RMSE,
// MAPE as a fraction, R2; Fig. 13/16: MAE per block of steps) plus the
// tracking engineer's 3-D RMSE, largest 3-D error and exceedance fraction.
#include <Eigen/Core>

#include <optional>
#include <vector>

namespace chaostrack::metrics {

struct MetricOptions {
  int warmup = 0;           // samples before this index are not scored
  double threshold = 1.0;   // for the fraction of 3-D errors above it
  int block = 20;           // steps per MAE block
  double mape_floor = 1e-6; // |reference| below this is left out of MAPE
  void validate() const;
};

struct AxisMetrics {
  double mse = 0, rmse = 0, mae = 0;
  std::optional<double> mape; // none if every |reference| < mape_floor
  std::optional<double> r2;   // none if the reference is constant
};

struct PredictionMetrics {
  std::size_t scored = 0; // samples with a prediction and a valid reference, from warmup on
  std::vector<AxisMetrics> axes;
  double rmse_3d = 0;                              // sqrt(mean |e|^2) over the axes together
  double max_error_3d = 0;                         // largest |e|
  double fraction_above = 0;                       // of |e| > threshold
  std::vector<double> block_mae_3d;                // mean |e| per block of scored steps
  std::vector<std::vector<double>> block_mae_axis; // [axis][block] mean |e_axis|
};

// Rows are samples; `predicted[k]` says whether row k of `prediction` holds a
// prediction, `reference_valid[k]` whether row k of `reference` is known.
// Throws std::invalid_argument on mismatched sizes or non-finite values.
PredictionMetrics evaluate(const Eigen::MatrixXd &prediction, const std::vector<bool> &predicted,
                           const Eigen::MatrixXd &reference,
                           const std::vector<bool> &reference_valid, const MetricOptions &options);

struct TimingSummary {
  double median = 0, p95 = 0, mean = 0, max = 0;
};
// Linear-interpolated percentiles (type 7); empty input gives zeros.
TimingSummary summarise_times(std::vector<double> samples);

} // namespace chaostrack::metrics
