#include "chaostrack/scenarios/sweeps/sweep.hpp"

#include <algorithm>
#include <stdexcept>

namespace chaostrack::scenarios {

SweepEta::SweepEta(const Sweep &sweep, int threads)
    : sweep_(sweep), threads_(std::max(threads, 1)) {
  const auto classes = sweep.scenarios.size() * sweep.predictors.size();
  cost_sum_.assign(classes, 0.0);
  cost_count_.assign(classes, 0);
  left_.assign(classes, 0);
  running_.assign(sweep.cases.size(), -1.0);
}

int SweepEta::class_of(int id) const {
  if (id < 0 || id >= static_cast<int>(sweep_.cases.size()))
    throw std::out_of_range("sweep case id out of range");
  const auto &c = sweep_.cases[id];
  return c.scenario * static_cast<int>(sweep_.predictors.size()) + c.predictor;
}

void SweepEta::finished(const CaseResult &r) {
  const int k = class_of(r.id);
  cost_sum_[k] += r.seconds;
  ++cost_count_[k];
}

void SweepEta::pending(int id) { ++left_[class_of(id)]; }

void SweepEta::started(int id, double at) {
  const int k = class_of(id);
  left_[k] = std::max(left_[k] - 1, 0);
  running_[id] = at;
}

void SweepEta::ended(int id) {
  class_of(id);
  running_[id] = -1.0;
}

std::optional<double> SweepEta::seconds_left(double now) const {
  double sum = 0.0;
  int count = 0;
  for (std::size_t k = 0; k < cost_sum_.size(); ++k) {
    sum += cost_sum_[k];
    count += cost_count_[k];
  }
  if (count == 0)
    return std::nullopt;
  const double overall = sum / count;
  // The longest a running case of each class has taken so far.
  std::vector<double> running_for(cost_sum_.size(), 0.0);
  for (std::size_t id = 0; id < running_.size(); ++id)
    if (running_[id] >= 0) {
      const int k = class_of(static_cast<int>(id));
      running_for[k] = std::max(running_for[k], now - running_[id]);
    }
  const auto cost = [&](std::size_t k) {
    return cost_count_[k] ? cost_sum_[k] / cost_count_[k] : std::max(overall, running_for[k]);
  };
  double total = 0.0, longest = 0.0;
  for (std::size_t k = 0; k < left_.size(); ++k)
    if (left_[k] > 0) {
      total += left_[k] * cost(k);
      longest = std::max(longest, cost(k));
    }
  for (std::size_t id = 0; id < running_.size(); ++id)
    if (running_[id] >= 0) {
      const double rest =
          std::max(cost(class_of(static_cast<int>(id))) - (now - running_[id]), 0.0);
      total += rest;
      longest = std::max(longest, rest);
    }
  return std::max(total / threads_, longest);
}

} // namespace chaostrack::scenarios
