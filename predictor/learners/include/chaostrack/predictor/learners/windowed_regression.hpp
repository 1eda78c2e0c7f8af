#pragma once
// Room learners: experiment 3's machine-learning baselines on OTP-SSCT's window.
// Experiment 3's baselines (paper Section 6.3): the mapping f of Eq. 2,
// x(n + 1) = f(X(n)) on the delay vector X(n) = (x(n - (m-1) tau), ..., x(n)),
// learnt by a regressor instead of the Volterra model, on the same dynamic
// split window as OTP-SSCT (Eqs. 5-13), refit at every step.
//
// Every regressor sees the window normalised like OTP-SSCT's and
// standardised targets (zero mean, unit variance over the window). By default
// the targets are the increments x(n + 1) - x(n), i.e. f(X) = x(n) + g(X):
// a kernel machine cannot extrapolate a position that leaves the window's
// range (a target in straight flight always does), an increment it can.
// `increments: false` learns x(n + 1) itself, the paper's literal reading.
// A horizon iterates the fitted mapping on its own predictions (Eq. 2), each
// iterate guarded as a prediction is. No variance.
#include "chaostrack/predictor/otp_ssct/dynamic_split_window.hpp"
#include "chaostrack/predictor/otp_ssct/window_support.hpp"
#include "chaostrack/predictor/predictor.hpp"
#include "chaostrack/predictor/registry.hpp"

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace chaostrack::predictor {

// The learnt mapping: fit on the window's phase points (rows of X) and
// standardised targets, then predict at the newest phase point.
class WindowRegressor {
public:
  virtual ~WindowRegressor() = default;
  virtual void fit(const Eigen::Ref<const Eigen::MatrixXd> &X,
                   const Eigen::Ref<const Eigen::VectorXd> &y) = 0;
  virtual double predict(const Eigen::Ref<const Eigen::RowVectorXd> &x) = 0;
  virtual std::vector<std::pair<std::string, double>> counters() const { return {}; }
};

// OTP-SSCT's embedding and window settings (min_window 0 = span + 5) and the target.
struct WindowedRegressionOptions : WindowSettings {
  bool increments = true;
  void validate() const; // throws ParameterError naming the key
  static const ParameterTable<WindowedRegressionOptions> &parameters();
};

class WindowedRegressionPredictor final : public WindowPredictor {
public:
  WindowedRegressionPredictor(WindowedRegressionOptions options,
                              std::unique_ptr<WindowRegressor> regressor);
  // fits, fallbacks, window, tau, m, and the regressor's own.
  std::vector<std::pair<std::string, double>> counters() const override;
  bool forecast(const std::vector<double> &times, ScalarForecast &out) override;

  int fallbacks() const { return fallbacks_; }
  const Embedding &embedding() const { return embedding_; }
  WindowRegressor &regressor() { return *regressor_; }

private:
  void start() override;
  double fit_and_predict() override;

  WindowedRegressionOptions o_;
  std::unique_ptr<WindowRegressor> regressor_;
  Embedding embedding_;
  int fallbacks_ = 0;
  long fits_ = 0;
  Eigen::MatrixXd X_;
  Eigen::VectorXd y_, z_;
  Eigen::RowVectorXd newest_;
  // The last fit: the step's times, the window's normalisation, the targets'
  // mean and sd (fitted_ false: every target was the mean).
  double target_mean_ = 0, target_sd_ = 1;
  bool fitted_ = false;
  Normalisation norm_;
  std::vector<double> iterates_;
};

// klms, krls, svr, lstm: the learners of experiment 3 as predictor types.
void register_learners(PredictorRegistry &registry);

} // namespace chaostrack::predictor
