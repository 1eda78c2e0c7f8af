#include "chaostrack/predictor/otp_ssct/window_support.hpp"

#include <fmt/format.h>

#include "chaostrack/predictor/otp_ssct/embedding.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {

const ParameterTable<WindowSettings> &WindowSettings::parameters() {
  using W = WindowSettings;
  static const auto table =
      ParameterTable<W>()
          .add(
              "tau", [](W &w) -> int & { return w.delay; }, Range::between(0, 1000), "samples",
              "delay tau (Eq. 4); 0 = the first minimum of the average mutual information", true)
          .add(
              "m", [](W &w) -> int & { return w.memory; }, Range::between(0, 64), "",
              "embedding dimension m (Eq. 4); 0 = Cao's E1", true)
          .add(
              "max_tau", [](W &w) -> int & { return w.max_delay; }, Range::between(1, 1000),
              "samples", "largest tau the automatic choice tries")
          .add(
              "max_m", [](W &w) -> int & { return w.max_memory; }, Range::between(1, 64), "",
              "largest m the automatic choice tries")
          .add(
              "window", [](W &w) -> int & { return w.window; }, Range::between(3, kMaxWindow),
              "samples", "base window w (Eq. 13)")
          .add(
              "min_window", [](W &w) -> int & { return w.min_window; },
              Range::between(0, kMaxWindow), "samples",
              "smallest window; 0 = the fewest rows that determine the model")
          .add(
              "max_window", [](W &w) -> int & { return w.max_window; },
              Range::between(0, kMaxWindow), "samples", "largest window; 0 = 4 w")
          .add(
              "dtw_threshold", [](W &w) -> double & { return w.dtw_threshold; }, Range::at_least(0),
              "as the data",
              "TH_dtw (Eq. 10); 0 = 3 sqrt(w) x the first window's mean absolute step", true)
          .add(
              "dtw_centre", [](W &w) -> bool & { return w.dtw_centre; }, Range::any(), "",
              "DTW of the mean-removed windows")
          .add(
              "delta", [](W &w) -> double & { return w.delta; }, Range::between(0, 1), "",
              "delta of Eq. 11")
          .add(
              "epsilon", [](W &w) -> double & { return w.epsilon; }, Range::between(0, 1), "",
              "epsilon of Eq. 12")
          .add(
              "dynamic_window", [](W &w) -> bool & { return w.dynamic_window; }, Range::any(), "",
              "resize the window by Eq. 13 (false: fixed w)");
  return table;
}

void WindowSettings::validate() const {
  parameters().check(*this);
  if ((max_window > 0 && max_window < window) ||
      (min_window > 0 && max_window > 0 && min_window > max_window))
    throw ParameterError(
        max_window > 0 && max_window < window ? "max_window" : "min_window",
        fmt::format("window clamp [{}, {}] must hold w = {}", min_window, max_window, window));
}

Embedding choose_embedding(const Eigen::Ref<const Eigen::VectorXd> &history, int delay, int memory,
                           int max_delay, int max_memory) {
  const int n = static_cast<int>(history.size());
  Embedding e{delay, memory};
  if (e.delay == 0) {
    try {
      e.delay = select_delay(history, std::min(max_delay, n / 4), 8);
    } catch (const std::invalid_argument &) {
      e.delay = 1;
    }
  }
  if (e.memory == 0) {
    try {
      e.memory = select_dimension(history, e.delay, std::min(max_memory, (n - 10) / e.delay - 1));
    } catch (const std::invalid_argument &) {
      e.memory = 2;
    }
  }
  e.delay = std::max(e.delay, 1);
  e.memory = std::max(e.memory, 1);
  return e;
}

WindowRule make_window_rule(int window, int min_length, int max_length, double delta,
                            double epsilon, bool centre) {
  WindowRule rule;
  rule.base = std::max(window, min_length);
  rule.min_length = std::min(min_length, rule.base);
  rule.max_length = std::max(max_length > 0 ? max_length : 4 * window, rule.base);
  rule.delta = delta;
  rule.epsilon = epsilon;
  rule.centre = centre;
  return rule;
}

Normalisation Normalisation::of(const Eigen::Ref<const Eigen::VectorXd> &window) {
  Normalisation n;
  n.centre = window.mean();
  n.scale = (window.array() - n.centre).abs().maxCoeff();
  if (!(n.scale > 0))
    n.scale = 1;
  return n;
}

bool guard_prediction(const Eigen::Ref<const Eigen::VectorXd> &raw, double &prediction,
                      const char *observed) {
  const Eigen::Index W = raw.size();
  const double last = raw[W - 1];
  double step = 0, newest_step = raw[W - 1] - raw[W - 2];
  bool newest_found = false;
  for (Eigen::Index i = W - 1; i >= 1; --i)
    if (!observed || (observed[i] && observed[i - 1])) {
      step = std::max(step, std::abs(raw[i] - raw[i - 1]));
      if (!newest_found) {
        newest_step = raw[i] - raw[i - 1];
        newest_found = true;
      }
    }
  if (std::isfinite(prediction) &&
      std::abs(prediction - last) <= 10 * step + 1e-9 * (1 + std::abs(last)))
    return false;
  prediction = last + newest_step; // constant velocity from the newest observed step
  return true;
}

void iterate_map(const Eigen::Ref<const Eigen::VectorXd> &window, const char *observed,
                 double first, int steps, const OneStepMap &map, std::vector<double> &out) {
  const Eigen::Index W = window.size();
  out.resize(static_cast<std::size_t>(std::max(steps, 0)));
  if (steps <= 0)
    return;
  // The guard on the window extended by unobserved iterates, in O(1) per
  // iterate: its observed steps are the window's, so guard_prediction's limit
  // and its fallback velocity stay those of the window (found by asking it
  // once, with a non-finite prediction).
  double fallback = std::nan("");
  guard_prediction(window, fallback, observed);
  const double velocity = fallback - window[W - 1];
  double limit = 0;
  for (Eigen::Index i = W - 1; i >= 1; --i)
    if (!observed || (observed[i] && observed[i - 1]))
      limit = std::max(limit, std::abs(window[i] - window[i - 1]));
  // Only the newest W values reach the map (its phase points span fewer).
  Eigen::VectorXd series(W + steps);
  series.head(W) = window;
  for (int j = 0; j < steps; ++j) {
    const Eigen::Index n = W + j; // samples known (observed or iterated)
    double next = first;
    if (j > 0) {
      const double last = series[n - 1];
      next = map(series.segment(n - W, W));
      if (!std::isfinite(next) || std::abs(next - last) > 10 * limit + 1e-9 * (1 + std::abs(last)))
        next = last + velocity;
    }
    series[n] = next;
    out[j] = next;
  }
}

int samples_ahead(double t, double t_next, double time) {
  const double dt = t_next - t;
  if (!(dt > 0))
    return 1;
  return static_cast<int>(std::max(1L, std::lround((time - t) / dt)));
}

void window_forecast(double t, double t_next, const std::vector<double> &times,
                     const std::vector<double> &history, const std::vector<char> &observed,
                     int length, double first, const OneStepMap &map, std::vector<double> &iterates,
                     ScalarForecast &out) {
  const int steps = samples_ahead(t, t_next, times.back());
  const auto from = static_cast<std::ptrdiff_t>(history.size()) - length;
  const Eigen::Map<const Eigen::VectorXd> window(history.data() + from, length);
  iterate_map(window, observed.data() + from, first, steps, map, iterates);
  out.mean.resize(times.size());
  out.variance.clear();
  for (std::size_t i = 0; i < times.size(); ++i)
    out.mean[i] = iterates[static_cast<std::size_t>(samples_ahead(t, t_next, times[i]) - 1)];
}

// The bend of `value` after `previous` and `before` (their second
// difference) less the window's median bend, in robust sd of the window's
// bends (1.4826 x their median absolute deviation), over observed samples.
// A steady turn bends every sample alike and stays near 0; an outlier o
// bends by o (noise alone: sqrt(6) sigma).
double WindowPredictor::bend_score(double value, double previous, double before) {
  bends_.clear();
  const int n = history_.size();
  const auto &x = history_.values;
  const auto &seen = history_.observed;
  for (int k = std::max(2, n - window_length_); k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (seen[i] && seen[i - 1] && seen[i - 2])
      bends_.push_back(x[i] - 2 * x[i - 1] + x[i - 2]);
  }
  if (bends_.size() < 5)
    return 0.0;
  const auto median = [](std::vector<double> &v) {
    const auto middle = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), middle, v.end());
    return *middle;
  };
  const double centre = median(bends_);
  for (double &b : bends_)
    b = std::abs(b - centre);
  const double sd = 1.4826 * median(bends_);
  const double deviation = std::abs(value - 2 * previous + before - centre);
  return deviation == 0 ? 0.0 : sd > 0 ? deviation / sd : INFINITY;
}

std::optional<double> WindowPredictor::step(double t, std::optional<double> value, double t_next) {
  t_ = t;
  t_next_ = t_next;
  predicted_ = false;
  // Only the sample just before this one can be put back.
  const std::optional<double> held = held_;
  held_.reset();
  const int n = history_.size();
  if (gate_ > 0 && value && std::isfinite(*value) && started_ && n >= 3) {
    const auto last = static_cast<std::size_t>(n - 1);
    const auto &x = history_.values;
    // An outlier o bends the track by o, then back by -2 o; a step in
    // velocity by o, then 0; a new acceleration by o, then o. A held sample
    // this one does not bend back from by more than it bent (halfway
    // between the step and the outlier) was real: put it back.
    if (held) {
      const double at_held = *held - 2 * x[last - 1] + x[last - 2];
      const double after = *value - 2 * *held + x[last - 1];
      if (std::abs(after - at_held) < 2 * std::abs(at_held)) {
        history_.values[last] = *held;
        history_.errors[last] = pending_before_ ? *held - *pending_before_ : 0.0;
        history_.observed[last] = 1;
        --rejected_;
      }
    }
    // Only against two observed samples: after a gap the stand-ins are the
    // predictor's own guesses, which the first sample back corrects.
    const bool after_two_seen = history_.observed[last] && history_.observed[last - 1];
    if (after_two_seen && rejected_in_a_row_ < kMaxRejectedInARow &&
        bend_score(*value, x[last], x[last - 1]) > gate_) {
      held_ = *value;
      pending_before_ = pending_;
      value.reset(); // as missing: the prediction stands in
      ++rejected_;
      ++rejected_in_a_row_;
    } else
      rejected_in_a_row_ = 0;
  }
  if (!history_.push(value, pending_))
    return std::nullopt;
  if (!started_) {
    if (history_.size() < first_window_)
      return std::nullopt;
    start();
    started_ = true;
  }
  history_.trim(history_limit_); // keep the longest window
  if (history_.size() < window_length_)
    return std::nullopt;
  pending_ = fit_and_predict();
  predicted_ = true;
  return pending_;
}

bool WindowPredictor::insert(double t, double value) {
  const auto offset = late_offset(t_, t_next_, t);
  if (!offset)
    return false;
  const bool newest = history_.size() == 0 || history_.newest_observed(*offset);
  if (!history_.insert(*offset, value))
    return false;
  if (newest)
    pending_ = history_.continuation();
  return true;
}

int WindowPredictor::update_window(bool dynamic) {
  const int available = history_.size();
  int W = window_length_;
  if (dynamic) {
    const Eigen::Map<const Eigen::VectorXd> all(history_.values.data(), available);
    const Eigen::Map<const Eigen::VectorXd> errors(history_.errors.data(), available);
    if (!window_reset_) {
      window_->reset(all.tail(W), errors.tail(W));
      window_reset_ = true;
    } else
      W = window_->update(all, errors);
  }
  window_length_ = std::min(W, available);
  return window_length_;
}

double median_relative_change(const Eigen::Ref<const Eigen::VectorXd> &window, int sigma,
                              double floor, std::vector<double> &changes) {
  changes.clear();
  for (Eigen::Index i = 0; i + sigma < window.size(); ++i)
    changes.push_back(std::abs(window[i + sigma] - window[i]) /
                      std::max(std::abs(window[i + sigma] + window[i]) / 2, floor));
  std::nth_element(changes.begin(), changes.begin() + changes.size() / 2, changes.end());
  return changes[changes.size() / 2];
}

} // namespace chaostrack::predictor
