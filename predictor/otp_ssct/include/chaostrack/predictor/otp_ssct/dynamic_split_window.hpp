#pragma once
// Room otp_ssct: the paper's method (Algorithm 1) and the window it learns on.
// The dynamic split window (paper Eqs. 5-13): the DTW distance between the
// window saved at the last adjustment (SW_old) and the latest one (SW_new)
// signals a new maneuver; then the length follows the motion characteristics
// R_V (volatility, Eqs. 6, 8) and R_E (online error, Eqs. 7, 9).
#include <Eigen/Core>

#include <vector>

namespace chaostrack::predictor {

// Eq. 5: DTW with squared local cost and a square root at the end. The
// sequences may differ in length. `work` is reused storage.
double dtw_distance(const Eigen::Ref<const Eigen::VectorXd> &a,
                    const Eigen::Ref<const Eigen::VectorXd> &b, std::vector<double> &work);
double dtw_distance(const Eigen::Ref<const Eigen::VectorXd> &a,
                    const Eigen::Ref<const Eigen::VectorXd> &b);

// Eq. 8: Var / (Max - Min); 0 for a constant window.
double volatility(const Eigen::Ref<const Eigen::VectorXd> &window);

struct WindowRule {
  int base = 20;      // w (Eq. 10), the initial length
  int min_length = 8; // clamp of W (READING-NOTES: enough rows for the kernels)
  int max_length = 80;
  double delta = 0.1;   // Eq. 12 threshold on |R_V|
  double epsilon = 0.1; // Eq. 13 threshold on |R_E|
  // Compare the windows' shapes: subtract each window's mean before the DTW.
  // On raw positions a target in steady flight drifts away from SW_old and
  // would look like a new maneuver every few samples (false: Eq. 5 literally).
  bool centre = true;
  void validate() const;
  // Eqs. 10-13: W = w + (lambda R_V + mu R_E) w / 2, rounded and clamped.
  int length(double R_V, double R_E) const;
};

class DynamicSplitWindow {
public:
  // threshold: TH_dtw; <= 0 picks it from the first window (see reset()).
  DynamicSplitWindow(WindowRule rule, double threshold);

  // Starts from the first window; a data-driven TH_dtw (when none was given)
  // is 3 sqrt(w) times the mean |first difference| of that window, i.e. three
  // typical steps of misfit per aligned sample.
  void reset(const Eigen::Ref<const Eigen::VectorXd> &first_window,
             const Eigen::Ref<const Eigen::VectorXd> &first_errors);
  // One step: `latest` holds the newest samples (at least max_length or all
  // there are), `errors` the online absolute errors aligned with them (Eq. 9).
  // Returns the window length to use now; adjusts and re-saves SW_old when
  // DTW(SW_new, SW_old) > TH_dtw.
  int update(const Eigen::Ref<const Eigen::VectorXd> &latest,
             const Eigen::Ref<const Eigen::VectorXd> &errors);

  int length() const { return length_; }
  double threshold() const { return threshold_; }
  double last_distance() const { return last_distance_; }
  int adjustments() const { return adjustments_; }

private:
  WindowRule rule_;
  double threshold_, last_distance_ = 0.0;
  int length_ = 0, adjustments_ = 0;
  // SW_old and friends at their largest size; the first old_length_ entries hold data.
  Eigen::VectorXd old_window_, old_errors_, centred_old_, centred_new_;
  int old_length_ = 0, old_errors_length_ = 0;
  void save_old(const Eigen::Ref<const Eigen::VectorXd> &window,
                const Eigen::Ref<const Eigen::VectorXd> &errors);
  std::vector<double> work_;
};

} // namespace chaostrack::predictor
