#include "chaostrack/predictor/learners/windowed_regression.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {

const ParameterTable<WindowedRegressionOptions> &WindowedRegressionOptions::parameters() {
  using W = WindowedRegressionOptions;
  static const auto table =
      ParameterTable<W>()
          .include(WindowSettings::parameters())
          .add(
              "increments", [](W &w) -> bool & { return w.increments; }, Range::any(), "",
              "learn x(n+1) - x(n) (false: x(n+1), the paper's literal reading)");
  return table;
}

void WindowedRegressionOptions::validate() const {
  parameters().check(*this);
  WindowSettings::validate();
}

WindowedRegressionPredictor::WindowedRegressionPredictor(WindowedRegressionOptions options,
                                                         std::unique_ptr<WindowRegressor> regressor)
    : WindowPredictor(options.window), o_(options), regressor_(std::move(regressor)) {
  o_.validate();
  if (!regressor_)
    throw std::invalid_argument("windowed regression: no regressor");
}

void WindowedRegressionPredictor::start() {
  const Eigen::Map<const Eigen::VectorXd> history(history_.values.data(), history_.size());
  embedding_ = choose_embedding(history, o_.delay, o_.memory, o_.max_delay, o_.max_memory);
  const int span = (embedding_.memory - 1) * embedding_.delay;
  const int min_w = o_.min_window > 0 ? o_.min_window : span + 5;
  const WindowRule rule =
      make_window_rule(o_.window, min_w, o_.max_window, o_.delta, o_.epsilon, o_.dtw_centre);
  window_.emplace(rule, o_.dtw_threshold);
  history_limit_ = rule.max_length;
  window_length_ = rule.base;
  X_.resize(rule.max_length, embedding_.memory);
  y_.resize(rule.max_length);
  z_.resize(rule.max_length);
  newest_.resize(embedding_.memory);
}

double WindowedRegressionPredictor::fit_and_predict() {
  const int available = history_.size();
  const Eigen::Map<const Eigen::VectorXd> all(history_.values.data(), available);
  const std::vector<char> &observed = history_.observed;
  const int W = update_window(o_.dynamic_window);
  const auto raw = all.tail(W);
  const Normalisation norm = Normalisation::of(raw);
  auto z = z_.head(W);
  z = (raw.array() - norm.centre) / norm.scale;
  const int m = embedding_.memory, tau = embedding_.delay, span = (m - 1) * tau;
  const int L = W - 1 - span; // phase points ending at span..W-2
  const auto phase_point = [&](int end, auto &&row) {
    for (int j = 0; j < m; ++j)
      row[j] = z[end - (m - 1 - j) * tau];
  };
  // Rows touching a stand-in for a missing sample are left out (as in
  // OTP-SSCT) while at least 3 remain.
  const int offset = available - W;
  const auto clean = [&](int l) {
    for (int j = 0; j <= m; ++j) // the m samples of the phase point and the target
      if (!observed[offset + (j < m ? span + l - j * tau : span + l + 1)])
        return false;
    return true;
  };
  const auto build = [&](bool only_clean) {
    int rows = 0;
    for (int l = 0; l < L; ++l)
      if (!only_clean || clean(l)) {
        phase_point(span + l, X_.row(rows));
        y_[rows++] = z[span + l + 1] - (o_.increments ? z[span + l] : 0.0);
      }
    return rows;
  };
  int rows = build(true);
  if (rows < 3)
    rows = build(false);
  phase_point(W - 1, newest_);
  auto y = y_.head(rows);
  const double mean = y.mean();
  const double sd = std::sqrt((y.array() - mean).square().sum() / rows);
  double target = mean;
  norm_ = norm;
  target_mean_ = mean;
  target_sd_ = sd;
  fitted_ = sd > 1e-12 * (1 + std::abs(mean)); // else every target is the mean
  if (fitted_) {
    y = (y.array() - mean) / sd;
    regressor_->fit(X_.topRows(rows), y);
    ++fits_;
    target = mean + sd * regressor_->predict(newest_);
  }
  double prediction = norm.centre + norm.scale * (target + (o_.increments ? z[W - 1] : 0.0));
  if (guard_prediction(raw, prediction, observed.data() + offset))
    ++fallbacks_;
  return prediction;
}

bool WindowedRegressionPredictor::forecast(const std::vector<double> &times, ScalarForecast &out) {
  if (!predicted_ || times.empty())
    return false;
  const int m = embedding_.memory, tau = embedding_.delay;
  const auto map = [&](const Eigen::Ref<const Eigen::VectorXd> &series) {
    const Eigen::Index last = series.size() - 1;
    for (int j = 0; j < m; ++j)
      newest_[j] = (series[last - (m - 1 - j) * tau] - norm_.centre) / norm_.scale;
    const double target =
        target_mean_ + (fitted_ ? target_sd_ * regressor_->predict(newest_) : 0.0);
    const double z_last = (series[last] - norm_.centre) / norm_.scale;
    return norm_.centre + norm_.scale * (target + (o_.increments ? z_last : 0.0));
  };
  window_forecast(t_, t_next_, times, history_.values, history_.observed, window_length_, *pending_,
                  map, iterates_, out);
  return true;
}

std::vector<std::pair<std::string, double>> WindowedRegressionPredictor::counters() const {
  std::vector<std::pair<std::string, double>> c = {{"fits", static_cast<double>(fits_)},
                                                   {"fallbacks", static_cast<double>(fallbacks_)},
                                                   {"window", static_cast<double>(window_length_)}};
  if (started_) {
    c.emplace_back("tau", embedding_.delay);
    c.emplace_back("m", embedding_.memory);
  }
  for (const auto &r : regressor_->counters())
    c.push_back(r);
  return c;
}

} // namespace chaostrack::predictor
