#include "chaostrack/predictor/predictor.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace chaostrack::predictor {

PerAxisPredictor::PerAxisPredictor(std::vector<std::unique_ptr<ScalarPredictor>> axes)
    : axes_(std::move(axes)), prediction_(static_cast<Eigen::Index>(axes_.size())) {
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
  return all ? &prediction_ : nullptr;
}

Counters PerAxisPredictor::counters() const {
  Counters all;
  for (const auto &axis : axes_)
    for (const auto &[name, value] : axis->counters())
      all[name].push_back(value);
  return all;
}

} // namespace chaostrack::predictor
