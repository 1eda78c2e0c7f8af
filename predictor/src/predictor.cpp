#include "chaostrack/predictor/predictor.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace chaostrack::predictor {

PerAxisPredictor::PerAxisPredictor(std::vector<std::unique_ptr<ScalarPredictor>> axes)
    : axes_(std::move(axes)), prediction_(static_cast<Eigen::Index>(axes_.size())),
      covariance_(Eigen::MatrixXd::Zero(prediction_.size(), prediction_.size())) {
  if (axes_.empty())
    throw std::invalid_argument("a per-axis predictor needs at least one axis");
  for (const auto &a : axes_)
    if (!a)
      throw std::invalid_argument("a per-axis predictor was given an empty axis");
}

const Eigen::VectorXd *PerAxisPredictor::step(double t,
                                              const Eigen::Ref<const Eigen::VectorXd> &observation,
                                              bool valid, double t_next) {
  if (observation.size() != dimension())
    throw std::invalid_argument(fmt::format("observation has {} values, the predictor {} axes",
                                            observation.size(), dimension()));
  bool all = true;
  for (int a = 0; a < dimension(); ++a) {
    // Every axis is stepped, even once one has no prediction, so all stay in sync.
    const auto p =
        axes_[a]->step(t, valid ? std::optional<double>(observation[a]) : std::nullopt, t_next);
    if (p)
      prediction_[a] = *p;
    else
      all = false;
  }
  predicted_ = all;
  return all ? &prediction_ : nullptr;
}

const Eigen::MatrixXd *PerAxisPredictor::covariance() const {
  if (!predicted_)
    return nullptr;
  for (int a = 0; a < dimension(); ++a) { // asked for, so the step itself costs nothing more
    const auto v = axes_[a]->variance();
    if (!v)
      return nullptr;
    covariance_(a, a) = *v;
  }
  return &covariance_;
}

bool ScalarPredictor::forecast(const std::vector<double> &, ScalarForecast &) { return false; }

bool Predictor::forecast(const std::vector<double> &, Forecast &) { return false; }

bool PerAxisPredictor::forecast(const std::vector<double> &times, Forecast &out) {
  const auto h = static_cast<Eigen::Index>(times.size());
  const int d = dimension();
  out.mean.resize(d, h);
  bool variances = true;
  for (int a = 0; a < d; ++a) {
    auto &f = axis_forecast_;
    if (!axes_[a]->forecast(times, f) || static_cast<Eigen::Index>(f.mean.size()) != h)
      return false;
    for (Eigen::Index i = 0; i < h; ++i)
      out.mean(a, i) = f.mean[i];
    variances = variances && static_cast<Eigen::Index>(f.variance.size()) == h;
    if (variances) {
      out.covariance.resize(h);
      for (Eigen::Index i = 0; i < h; ++i) {
        if (a == 0)
          out.covariance[i] = Eigen::MatrixXd::Zero(d, d);
        out.covariance[i](a, a) = f.variance[i];
      }
    }
  }
  if (!variances)
    out.covariance.clear();
  return true;
}

void PerAxisPredictor::prepare(const RunInfo &info) {
  for (auto &axis : axes_)
    axis->expect_late(info.late_samples);
}

bool PerAxisPredictor::insert(double t, const Eigen::Ref<const Eigen::VectorXd> &observation) {
  if (observation.size() != dimension())
    throw std::invalid_argument(fmt::format("observation has {} values, the predictor {} axes",
                                            observation.size(), dimension()));
  bool all = true;
  for (int a = 0; a < dimension(); ++a)
    all = axes_[a]->insert(t, observation[a]) && all; // every axis, even once one refused
  return all;
}

bool PerAxisPredictor::set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) {
  if (R.rows() != dimension() || R.cols() != dimension())
    throw std::invalid_argument(fmt::format("measurement covariance is {} x {}, the predictor has "
                                            "{} axes",
                                            R.rows(), R.cols(), dimension()));
  bool all = true;
  for (int a = 0; a < dimension(); ++a)
    all = axes_[a]->set_measurement_variance(R(a, a)) && all;
  return all;
}

Counters PerAxisPredictor::counters() const {
  Counters all;
  for (const auto &axis : axes_)
    for (const auto &[name, value] : axis->counters())
      all[name].push_back(value);
  return all;
}

} // namespace chaostrack::predictor
