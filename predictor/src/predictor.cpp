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

template <class StepAxis> const Eigen::VectorXd *PerAxisPredictor::step_each(StepAxis &&step_axis) {
  bool all = true;
  for (int a = 0; a < dimension(); ++a) {
    // Every axis is stepped, even once one has no prediction, so all stay in sync.
    const auto p = step_axis(a);
    if (p)
      prediction_[a] = *p;
    else
      all = false;
  }
  predicted_ = all;
  return all ? &prediction_ : nullptr;
}

const Eigen::VectorXd *PerAxisPredictor::step(double t,
                                              const Eigen::Ref<const Eigen::VectorXd> &observation,
                                              bool valid, double t_next) {
  if (observation.size() != dimension())
    throw std::invalid_argument(fmt::format("observation has {} values, the predictor {} axes",
                                            observation.size(), dimension()));
  return step_each([&](int a) {
    return axes_[a]->step(t, valid ? std::optional<double>(observation[a]) : std::nullopt, t_next);
  });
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

std::optional<double> ScalarPredictor::step_associated(double t, const std::vector<double> &values,
                                                       const std::vector<double> &beta, double,
                                                       double t_next) {
  double mean = 0, weight = 0;
  for (std::size_t i = 0; i < values.size() && i < beta.size(); ++i) {
    mean += beta[i] * values[i];
    weight += beta[i];
  }
  return step(t, weight > 0 ? std::optional<double>(mean / weight) : std::nullopt, t_next);
}

bool weighted_detection(const Eigen::Ref<const Eigen::MatrixXd> &detections,
                        const std::vector<double> &beta, Eigen::VectorXd &mean) {
  if (static_cast<std::size_t>(detections.cols()) != beta.size())
    throw std::invalid_argument(
        fmt::format("{} association weights for {} detections", beta.size(), detections.cols()));
  double weight = 0;
  for (double b : beta)
    weight += b;
  if (!(weight > 0))
    return false;
  mean = Eigen::VectorXd::Zero(detections.rows());
  for (Eigen::Index i = 0; i < detections.cols(); ++i)
    mean += beta[static_cast<std::size_t>(i)] * detections.col(i);
  mean /= weight;
  return true;
}

const Eigen::VectorXd *
Predictor::step_associated(double t, const Eigen::Ref<const Eigen::MatrixXd> &detections,
                           const std::vector<double> &beta, double, double t_next) {
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(dimension());
  const bool any = weighted_detection(detections, beta, mean);
  return step(t, mean, any, t_next);
}

const Eigen::VectorXd *PerAxisPredictor::estimate() const {
  estimate_.resize(dimension());
  for (int a = 0; a < dimension(); ++a) {
    const auto e = axes_[a]->estimate();
    if (!e)
      return nullptr;
    estimate_[a] = *e;
  }
  return &estimate_;
}

bool PerAxisPredictor::takes_associated() const {
  for (const auto &a : axes_)
    if (!a->takes_associated())
      return false;
  return true;
}

const Eigen::VectorXd *
PerAxisPredictor::step_associated(double t, const Eigen::Ref<const Eigen::MatrixXd> &detections,
                                  const std::vector<double> &beta, double beta_none,
                                  double t_next) {
  if (detections.rows() != dimension() ||
      static_cast<std::size_t>(detections.cols()) != beta.size())
    throw std::invalid_argument(fmt::format("{} detections of {} values and {} weights for a "
                                            "predictor of {} axes",
                                            detections.cols(), detections.rows(), beta.size(),
                                            dimension()));
  return step_each([&](int a) {
    axis_values_.clear();
    for (Eigen::Index i = 0; i < detections.cols(); ++i)
      axis_values_.push_back(detections(a, i));
    return axes_[a]->step_associated(t, axis_values_, beta, beta_none, t_next);
  });
}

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
