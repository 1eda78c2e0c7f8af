#pragma once
// Room otp_ssct: the paper's method (Algorithm 1) and the window it learns on.
// Steps every window-trained predictor shares (OTP-SSCT and the learners
// that replace its mapping f in experiment 3): the embedding chosen from the
// first window, the window rule, the normalisation of a window and the guard
// against a wild prediction.
#include "chaostrack/predictor/otp_ssct/dynamic_split_window.hpp"
#include "chaostrack/predictor/parameter_table.hpp"
#include "chaostrack/predictor/predictor.hpp"

#include <Eigen/Core>

#include <functional>
#include <optional>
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

// out.mean at each of `times` (none after t_next's sample is earlier than
// it) from the iterates of `map` on the newest `length` samples of
// `history`: the window predictors' forecast. No variance.
void window_forecast(double t, double t_next, const std::vector<double> &times,
                     const std::vector<double> &history, const std::vector<char> &observed,
                     int length, double first, const OneStepMap &map, std::vector<double> &iterates,
                     ScalarForecast &out);

// Late measurements: how many samples before the last step's
// (at t_last, its next at t_next) a measurement at t was taken, if it lies
// on that grid (to 1e-6 of a sample), is not newer and at most 1e6
// samples older; else none.
std::optional<int> late_offset(double t_last, double t_next, double t);

// Late samples in a window. The velocity at the newest observed
// of n kept values: the least-squares slope through the newest
// kSlopeSamples observed ones (per index), 0 with one. Two noisy samples
// alone would give a velocity sqrt(2) sigma / dt off.
constexpr int kSlopeSamples = 6;
template <class Get> double newest_slope(int n, const char *observed, Get &&get, int &newest) {
  double si = 0, sv = 0, sii = 0, siv = 0;
  int count = 0;
  newest = -1;
  for (int i = n - 1; i >= 0 && count < kSlopeSamples; --i)
    if (observed[i]) {
      if (newest < 0)
        newest = i;
      const double v = get(i);
      si += i, sv += v, sii += static_cast<double>(i) * i, siv += i * v;
      ++count;
    }
  const double d = count * sii - si * si;
  return count >= 2 && d > 0 ? (count * siv - si * sv) / d : 0.0;
}

// After a late sample at index `at` of n kept values (observed flags), the
// stand-ins next to it follow it: those between it and the nearest observed
// sample on either side are interpolated linearly; those after the newest
// observed one continue from it at newest_slope. A stand-in left as the
// prediction made before the sample arrived would put a step between the two.
template <class Get, class Set>
void refill_standins(int at, int n, const char *observed, Get &&get, Set &&set) {
  const auto line = [&](int a, int b) {
    for (int i = a + 1; i < b; ++i)
      set(i, get(a) + (get(b) - get(a)) * (i - a) / static_cast<double>(b - a));
  };
  int left = at - 1, right = at + 1;
  while (left >= 0 && !observed[left])
    --left;
  while (right < n && !observed[right])
    ++right;
  if (left >= 0)
    line(left, at);
  if (right < n) {
    line(at, right);
    return;
  }
  int newest = 0;
  const double v = newest_slope(n, observed, get, newest);
  for (int i = at + 1; i < n; ++i)
    set(i, get(at) + v * (i - at));
}

// The value at index n past n kept values by the same rule: the newest
// observed continued at newest_slope. A window predictor's stand-in for the
// next sample after a late one became its newest observed (its prediction
// was made without it).
template <class Get> double continue_series(int n, const char *observed, Get &&get) {
  int newest = -1;
  const double v = newest_slope(n, observed, get, newest);
  return newest < 0 ? get(n - 1) : get(newest) + v * (n - newest);
}

// The samples a window predictor keeps: each value (a missing sample's
// stand-in is the last prediction, before any the last value), the error of
// the prediction made for it (0: none, or missing) and whether it was observed.
struct WindowHistory {
  std::vector<double> values, errors;
  std::vector<char> observed;
  // Records the sample; false (nothing recorded) for a missing sample before any value.
  bool push(const std::optional<double> &value, const std::optional<double> &pending);
  // Beyond 2 * keep samples, drops the oldest down to keep (amortised O(1)).
  void trim(int keep);
  // A late measurement `offset` samples before the newest: fills that
  // stand-in (no error) and refills the stand-ins next to it
  // (refill_standins). With nothing kept yet, it starts the history. False
  // if that sample is no longer kept or was observed.
  bool insert(int offset, double value);
  // Whether no sample after `offset` before the newest is observed.
  bool newest_observed(int offset) const;
  double continuation() const; // continue_series at size()
  int size() const { return static_cast<int>(values.size()); }
};

// The keys of the spatiotemporal weights (Eqs. 15-17, 22) on a table whose
// options have the fields spatiotemporal_weights, sigma and rho.
template <class O> ParameterTable<O> &add_weight_parameters(ParameterTable<O> &table) {
  return table
      .add(
          "spatiotemporal_weights", [](O &o) -> bool & { return o.spatiotemporal_weights; },
          Range::any(), "", "weights beta of Eq. 22 (false: all 1)")
      .add(
          "sigma", [](O &o) -> int & { return o.sigma; }, Range::between(1, kMaxWindow), "samples",
          "sigma of the significant points (Eq. 15)")
      .add(
          "rho", [](O &o) -> double & { return o.rho; }, Range::at_least(0), "",
          "rho of Eq. 16; 0 = the window's median relative change over sigma samples");
}

// The step of the predictors refitted on a window at every sample (the
// learners, the robust OTP-SSCT): record the sample (history_), wait for the
// first window, start() once, keep the longest window, fit_and_predict().
class WindowPredictor : public ScalarPredictor {
public:
  std::optional<double> step(double t, std::optional<double> value, double t_next) final;
  // Into the window (WindowHistory::insert): the next fit sees it. Where it
  // is now the newest observed, the stand-in for the next sample is its
  // continuation, no longer the last prediction. The outlier gate does not see it.
  bool insert(double t, double value) final;
  int window_length() const { return window_length_; }

protected:
  explicit WindowPredictor(int first_window) : first_window_(first_window) {}
  virtual void start() = 0; // sets history_limit_ and window_length_
  virtual double fit_and_predict() = 0;
  // This step's window: Eq. 13's update where `dynamic` (the first step
  // resets it), at most what is kept. Sets window_length_.
  int update_window(bool dynamic);

  // An outlier gate: a sample whose bend (second difference with the two
  // observed samples before it) departs from the window's median bend by
  // more than gate_ robust sd is taken as missing, at most
  // kMaxRejectedInARow in a row. An outlier is alone: unless the next
  // sample bends back by more than the rejected one bent (an outlier o
  // bends by o, then -2 o), a maneuver began, and the rejected sample is
  // put back in the history. 0: off.
  static constexpr int kMaxRejectedInARow = 2;
  double gate_ = 0;
  long rejected_ = 0;

  WindowHistory history_;
  std::optional<DynamicSplitWindow> window_; // made by start()
  std::optional<double> pending_;            // the last prediction
  int history_limit_ = 0, window_length_ = 0;
  bool started_ = false, predicted_ = false; // predicted_: the last step did
  bool window_reset_ = false;
  double t_ = 0, t_next_ = 0; // of the last step

private:
  double bend_score(double value, double previous, double before);

  int first_window_;
  int rejected_in_a_row_ = 0;
  std::optional<double> held_, pending_before_; // the last sample if rejected; its prediction
  std::vector<double> bends_;                   // work storage of the gate
};

// rho of Eq. 16 where given as 0: the median relative change over sigma
// samples of the window (the denominator floored at `floor`). `changes` is work storage.
double median_relative_change(const Eigen::Ref<const Eigen::VectorXd> &window, int sigma,
                              double floor, std::vector<double> &changes);

} // namespace chaostrack::predictor
