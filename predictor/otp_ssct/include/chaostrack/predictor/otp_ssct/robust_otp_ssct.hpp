#pragma once
// Room otp_ssct: the paper's method (Algorithm 1) and the window it learns on.
// A robust OTP-SSCT (not the paper's; `otp-ssct` stays faithful): the same
// delay embedding and dynamic split window (Eqs. 5-13), with the Volterra
// map (Eq. 37, with h0) fitted to the increments x(n + 1) - x(n) by weighted
// ridge regression, the ridge chosen at every step by GCV or exact
// leave-one-out (ridge.hpp), so that strong regularisation shrinks toward
// persistence, not toward zero. By default the map's inputs are the phase
// point of the increments too (a velocity model, the same wherever the
// target is: a polynomial of levels extrapolates at the window's edge, where
// the newest sample always is); `inputs: levels` takes the paper's phase
// point of levels. The order p (1..order) and memory m (1..max(2, the
// embedding's m)) are chosen among these candidates by AICc or by the
// ridge's own cross-validation score, on the first window and every
// `reselect` samples after; every candidate is scored on the same rows
// (those of the longest span) with the same weights (Eq. 22's for the largest
// candidate, where on). No residual compensation (Eq. 25 would fit the errors
// the ridge has already traded off). A horizon h > 1 is, with `forecast:
// iterated`, the fitted map iterated (Eq. 2), guarded as the other window
// predictors; with `forecast: direct`, a ridge of its own on the same
// features with the target x(n + h) - x(n), on the window's rows whose
// h-ahead sample it holds (the ridge chosen by the same criterion), so that
// errors are not fed back; a horizon with fewer than max(10, 2 x features)
// such rows is iterated. No variance.
#include "chaostrack/predictor/identification/ridge.hpp"
#include "chaostrack/predictor/identification/volterra.hpp"
#include "chaostrack/predictor/otp_ssct/dynamic_split_window.hpp"
#include "chaostrack/predictor/otp_ssct/window_support.hpp"
#include "chaostrack/predictor/predictor.hpp"

#include <optional>
#include <string>
#include <vector>

namespace chaostrack::predictor {

struct RobustOtpSsctOptions : WindowSettings {
  RobustOtpSsctOptions() { window = 30; } // measured: predictor/README.md
  // The largest candidate order p. 1 (a linear map of the increments) by
  // default: orders 2 and 3 measured worse on every noisy shipped run.
  int order = 1;
  // Eq. 22's weights: off by default here (measured worse on every noisy
  // shipped run, predictor/README.md); on, they weigh as OTP-SSCT's.
  bool spatiotemporal_weights = false;
  int sigma = 3;
  double rho = 0.0;
  RidgeCriterion ridge = RidgeCriterion::loo;
  enum class Selection { aicc, cv } selection = Selection::aicc;
  // The map's inputs: the phase point of the increments x(n) - x(n - 1) (a
  // model of velocity, the same wherever the target is) or of the levels x(n).
  enum class Inputs { increments, levels } inputs = Inputs::increments;
  int reselect = 25; // samples between model selections; 0 = on the first window only
  // The outlier gate (WindowPredictor): a sample bending the track by this
  // many robust sd of the window's second differences is taken as missing; 0: off.
  double outlier_gate = 0;
  // iterated by default: direct measured worse on the shipped runs and the
  // real flights (predictor/README.md); a window of 30 holds few h-ahead rows.
  using Forecast = MultiHorizonFit;
  Forecast forecast = Forecast::iterated;
  void validate() const; // throws ParameterError naming the key
  static const ParameterTable<RobustOtpSsctOptions> &parameters();
};

class RobustOtpSsctPredictor final : public WindowPredictor {
public:
  explicit RobustOtpSsctPredictor(RobustOtpSsctOptions options);
  // fits, selections, fallbacks, window, tau, m and p in force, the last
  // ridge's degrees of freedom.
  std::vector<std::pair<std::string, double>> counters() const override;
  bool forecast(const std::vector<double> &times, ScalarForecast &out) override;

  const VolterraStructure *structure() const {
    return chosen_ < 0 ? nullptr : &candidates_[static_cast<std::size_t>(chosen_)];
  }
  const RidgeFit &last_fit() const { return fit_; }
  const std::vector<VolterraStructure> &candidates() const { return candidates_; }

private:
  void start() override;
  double fit_and_predict() override;
  // The map's input series of the normalised window z: z itself, or its
  // increments scaled by their largest (fit_scale: that scale set from z).
  const Eigen::VectorXd &inputs(const Eigen::Ref<const Eigen::VectorXd> &z, bool fit_scale);
  // Fills X_ with candidate c's features of the rows, fits, returns the selection score.
  double fit_candidate(int c, const Eigen::Ref<const Eigen::VectorXd> &z, int rows, RidgeFit &fit);
  // The rows of the normalised window z (offset: its first sample in the
  // history) whose sample `ahead` samples on it holds: ends_, y_ (the
  // increment to it) and row_weights_ (weights_'s); with only_clean, those
  // whose samples were all measured. Returns their count.
  int build_rows(const Eigen::Ref<const Eigen::VectorXd> &z, int offset, int ahead,
                 bool only_clean);
  // The direct prediction h > 1 samples ahead of the last step's window, or
  // none with too few rows.
  std::optional<double> direct(int h);
  void iterated_forecast(const std::vector<double> &times, ScalarForecast &out);

  RobustOtpSsctOptions o_;
  std::vector<VolterraStructure> candidates_;
  int chosen_ = -1, span_ = 0;
  RidgeRegression regression_;
  RidgeFit fit_, trial_, direct_fit_;
  long fits_ = 0, selections_ = 0, since_selection_ = 0, direct_fits_ = 0;
  int window_used_ = 0; // the last step's window length W
  int fallbacks_ = 0;
  Eigen::MatrixXd X_;
  Eigen::VectorXd z_, u_, y_, weights_, row_weights_, partial_, recency_;
  std::vector<int> ends_, points_; // ends_: the rows' phase-point ends (window positions)
  std::vector<double> changes_, iterates_;
  Eigen::RowVectorXd newest_;
  double input_scale_ = 1.0;
  Normalisation norm_;
};

} // namespace chaostrack::predictor
