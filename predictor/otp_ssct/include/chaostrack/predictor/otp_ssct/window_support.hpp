#pragma once
// Room otp_ssct: the paper's method (Algorithm 1) and the window it learns on.
// Steps every window-trained predictor shares (OTP-SSCT and the learners
// that replace its mapping f in experiment 3): the embedding chosen from the
// first window, the window rule, the normalisation of a window and the guard
// against a wild prediction.
#include "chaostrack/predictor/otp_ssct/dynamic_split_window.hpp"
#include "chaostrack/predictor/parameter_table.hpp"

#include <Eigen/Core>

#include <functional>
#include <vector>

namespace chaostrack::predictor {

// The embedding and window settings of every window-trained predictor.
struct WindowSettings {
  // Embedding: 0 = from the first window (tau by average mutual information,
  // m by Cao's E1), searched up to max_delay and max_memory.
  int delay = 0, memory = 0;
  int max_delay = 10, max_memory = 5;
  // Dynamic split window (Eqs. 5-13): w; the clamp [min, max] (0 = automatic:
  // the predictor's minimum; max = 4 w); TH_dtw (0 = from the first window);
  // delta, epsilon.
  int window = 20, min_window = 0, max_window = 0;
  double dtw_threshold = 0.0, delta = 0.1, epsilon = 0.1;
  bool dynamic_window = true;
  bool dtw_centre = true; // DTW of the windows' shapes (see WindowRule::centre)
  void validate() const;  // throws ParameterError naming the key
  static const ParameterTable<WindowSettings> &parameters();
};

struct Embedding {
  int delay = 1, memory = 2; // tau, m
};
// tau (AMI) and m (Cao) where given as 0; a window too short for the
// estimators keeps tau = 1, m = 2.
Embedding choose_embedding(const Eigen::Ref<const Eigen::VectorXd> &history, int delay, int memory,
                           int max_delay, int max_memory);

// The window rule from the settings: base w raised to min_length; max_length
// 0 = 4 w.
WindowRule make_window_rule(int window, int min_length, int max_length, double delta,
                            double epsilon, bool centre);

// z = (x - centre) / scale with the window's mean and largest deviation, so
// models see O(1) numbers whatever the units.
struct Normalisation {
  double centre = 0.0, scale = 1.0;
  static Normalisation of(const Eigen::Ref<const Eigen::VectorXd> &window);
};

// A non-finite prediction, or one further from the last sample than ten of
// the window's largest steps, is replaced by constant velocity. Returns true
// if it replaced `prediction`. With `observed` (one flag per sample), only
// steps between observed samples count (for the limit and for the constant
// velocity): a stand-in for a missing sample that was itself off must not
// loosen the guard.
bool guard_prediction(const Eigen::Ref<const Eigen::VectorXd> &window, double &prediction,
                      const char *observed = nullptr);

// Horizons of a window-trained predictor (Eq. 2 iterated: its own
// predictions fed back as inputs). `first` is the step's own, guarded,
// prediction of the sample after `window`; each later iterate is
// map(series) of the window extended by the iterates so far, guarded like a
// prediction on that series with the iterates counted as unobserved (a
// stand-in's rule: the limit stays the window's largest observed step, and a
// wild iterate continues at the newest observed step's velocity). The map
// sees the newest window.size() values; the cost is O(steps) maps. `out[j]`
// is the prediction of the sample j + 1 after the window, j < steps.
using OneStepMap = std::function<double(const Eigen::Ref<const Eigen::VectorXd> &series)>;
void iterate_map(const Eigen::Ref<const Eigen::VectorXd> &window, const char *observed,
                 double first, int steps, const OneStepMap &map, std::vector<double> &out);

// Samples from the step at t (its next sample at t_next) to `time`: at least 1.
int samples_ahead(double t, double t_next, double time);

} // namespace chaostrack::predictor
