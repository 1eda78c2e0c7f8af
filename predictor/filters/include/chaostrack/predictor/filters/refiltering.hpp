#pragma once
// Late measurements for the filters by re-filtering: while a run
// can deliver late, the filter's state before each of its last steps is
// kept; a late measurement restores the state before its step and runs that
// step and every later one again, now with it. The estimate then equals the
// one fed in order bit for bit (the same operations in the same order), at
// the cost of copying the filter's state per step and re-running up to
// RunInfo::late_samples steps per late measurement. Retrodiction (Bar-Shalom's
// one-step OOSM update) would avoid the re-run but is exact only for one lag.
#include "chaostrack/predictor/predictor.hpp"

#include <cmath>
#include <deque>
#include <optional>
#include <utility>

namespace chaostrack::predictor {

namespace detail {
// Whether a stepped time is the late measurement's (the run passes the
// sample's own time to both).
inline bool same_time(double a, double b) {
  return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(a));
}
} // namespace detail

template <class Filter> class RefilteredScalar final : public ScalarPredictor {
public:
  explicit RefilteredScalar(Filter filter) : filter_(std::move(filter)) {}

  void expect_late(int samples) override {
    keep_ = samples > 0 ? static_cast<std::size_t>(samples) + 1 : 0;
  }
  std::optional<double> step(double t, std::optional<double> value, double t_next) override {
    if (keep_ > 0) {
      history_.push_back({t, t_next, value, next_variance_, filter_});
      if (history_.size() > keep_)
        history_.pop_front();
    }
    return run(t, value, t_next, std::exchange(next_variance_, std::nullopt));
  }
  bool insert(double t, double value) override {
    const auto variance = std::exchange(next_variance_, std::nullopt);
    auto it = history_.end();
    while (it != history_.begin() && !detail::same_time((it - 1)->t, t))
      --it;
    if (it == history_.begin() || (it - 1)->value)
      return false; // older than what is kept, or that sample was already measured
    --it;
    it->value = value;
    it->variance = variance;
    filter_ = it->before;
    for (; it != history_.end(); ++it) {
      it->before = filter_;
      run(it->t, it->value, it->t_next, it->variance);
    }
    return true;
  }
  bool set_measurement_variance(double variance) override {
    Filter probe = filter_; // whether the filter takes it, without changing it
    if (!probe.set_measurement_variance(variance))
      return false;
    next_variance_ = variance;
    return true;
  }
  std::vector<std::pair<std::string, double>> counters() const override {
    return filter_.counters();
  }
  std::optional<double> variance() const override { return filter_.variance(); }
  bool forecast(const std::vector<double> &times, ScalarForecast &out) override {
    return filter_.forecast(times, out);
  }
  std::optional<double> estimate() const override { return filter_.estimate(); }
  bool takes_associated() const override { return filter_.takes_associated(); }
  // A tracker's step: not kept for re-filtering (a late measurement cannot
  // go back past it, as its detections are not kept).
  std::optional<double> step_associated(double t, const std::vector<double> &values,
                                        const std::vector<double> &beta, double beta_none,
                                        double t_next) override {
    history_.clear();
    if (const auto variance = std::exchange(next_variance_, std::nullopt))
      filter_.set_measurement_variance(*variance);
    return filter_.step_associated(t, values, beta, beta_none, t_next);
  }
  const Filter &filter() const { return filter_; }

private:
  struct Entry {
    double t, t_next;
    std::optional<double> value, variance;
    Filter before;
  };
  std::optional<double> run(double t, std::optional<double> value, double t_next,
                            std::optional<double> variance) {
    if (variance)
      filter_.set_measurement_variance(*variance);
    return filter_.step(t, value, t_next);
  }

  Filter filter_;
  std::size_t keep_ = 0;
  std::deque<Entry> history_;
  std::optional<double> next_variance_;
};

// The same for a filter of every axis at once (the IMM).
template <class Filter> class RefilteredPredictor final : public Predictor {
public:
  explicit RefilteredPredictor(Filter filter) : filter_(std::move(filter)) {}

  void prepare(const RunInfo &info) override {
    filter_.prepare(info);
    keep_ = info.late_samples > 0 ? static_cast<std::size_t>(info.late_samples) + 1 : 0;
  }
  int dimension() const override { return filter_.dimension(); }
  Counters counters() const override { return filter_.counters(); }
  const Eigen::VectorXd *step(double t, const Eigen::Ref<const Eigen::VectorXd> &observation,
                              bool valid, double t_next) override {
    if (keep_ > 0) {
      history_.push_back({t, t_next, observation, valid, next_covariance_, next_raw_, filter_});
      if (history_.size() > keep_)
        history_.pop_front();
    }
    const auto R = std::exchange(next_covariance_, std::nullopt);
    const auto raw = std::exchange(next_raw_, std::nullopt);
    return run(t, observation, valid, t_next, R, raw);
  }
  bool insert(double t, const Eigen::Ref<const Eigen::VectorXd> &observation) override {
    const auto R = std::exchange(next_covariance_, std::nullopt);
    const auto raw = std::exchange(next_raw_, std::nullopt);
    auto it = history_.end();
    while (it != history_.begin() && !detail::same_time((it - 1)->t, t))
      --it;
    if (it == history_.begin() || (it - 1)->valid)
      return false;
    --it;
    it->observation = observation;
    it->valid = true;
    it->covariance = R;
    it->raw = raw;
    filter_ = it->before;
    for (; it != history_.end(); ++it) {
      it->before = filter_;
      run(it->t, it->observation, it->valid, it->t_next, it->covariance, it->raw);
    }
    return true;
  }
  // Whether the filter takes them is asked of it (accepts_*), not of a copy:
  // it is told them only when it steps.
  bool set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) override {
    if (!filter_.accepts_measurement_covariance(R))
      return false;
    next_covariance_ = R;
    return true;
  }
  const Eigen::MatrixXd *covariance() const override { return filter_.covariance(); }
  bool forecast(const std::vector<double> &times, Forecast &out) override {
    return filter_.forecast(times, out);
  }
  std::vector<std::string> component_labels() const override { return filter_.component_labels(); }
  const Eigen::VectorXd *component_weights() const override { return filter_.component_weights(); }
  const Eigen::VectorXd *estimate() const override { return filter_.estimate(); }
  // Raw readings, kept with their step for a re-run as covariances are.
  bool takes_raw_readings() const override { return filter_.takes_raw_readings(); }
  bool set_raw_reading(const RawReading &reading) override {
    if (!filter_.accepts_raw_reading(reading))
      return false;
    next_raw_ = reading;
    return true;
  }
  const Filter &filter() const { return filter_; }

private:
  struct Entry {
    double t, t_next;
    Eigen::VectorXd observation;
    bool valid;
    std::optional<Eigen::MatrixXd> covariance;
    std::optional<RawReading> raw;
    Filter before;
  };
  const Eigen::VectorXd *run(double t, const Eigen::Ref<const Eigen::VectorXd> &observation,
                             bool valid, double t_next, const std::optional<Eigen::MatrixXd> &R,
                             const std::optional<RawReading> &raw = std::nullopt) {
    if (R)
      filter_.set_measurement_covariance(*R);
    if (raw)
      filter_.set_raw_reading(*raw);
    return filter_.step(t, observation, valid, t_next);
  }

  Filter filter_;
  std::size_t keep_ = 0;
  std::deque<Entry> history_;
  std::optional<Eigen::MatrixXd> next_covariance_;
  std::optional<RawReading> next_raw_;
};

} // namespace chaostrack::predictor
