// A window predictor's history of one axis: every sample, measured or a
// stand-in, and late measurements put in their place (Predictor::insert).
#include "chaostrack/predictor/otp_ssct/window_support.hpp"

#include <cmath>

namespace chaostrack::predictor {

bool WindowHistory::push(const std::optional<double> &value, const std::optional<double> &pending) {
  const bool seen = value && std::isfinite(*value);
  if (!seen && values.empty())
    return false;
  const double x = seen ? *value : pending ? *pending : values.back();
  errors.push_back(seen && pending ? x - *pending : 0.0);
  values.push_back(x);
  observed.push_back(seen ? 1 : 0);
  return true;
}

std::optional<int> late_offset(double t_last, double t_next, double t) {
  const double dt = t_next - t_last;
  if (!(dt > 0) || !std::isfinite(t))
    return std::nullopt;
  const double samples = (t_last - t) / dt;
  const double offset = std::round(samples);
  if (offset < 0 || offset > 1e6 || std::abs(samples - offset) > 1e-6)
    return std::nullopt;
  return static_cast<int>(offset);
}

bool WindowHistory::insert(int offset, double value) {
  if (!std::isfinite(value) || offset < 0)
    return false;
  if (values.empty()) {
    const auto n = static_cast<std::size_t>(offset) + 1;
    values.assign(n, value);
    errors.assign(n, 0.0);
    observed.assign(n, 0);
    observed.front() = 1;
    return true;
  }
  const int at = size() - 1 - offset;
  if (at < 0 || observed[static_cast<std::size_t>(at)])
    return false;
  values[static_cast<std::size_t>(at)] = value;
  errors[static_cast<std::size_t>(at)] = 0.0;
  observed[static_cast<std::size_t>(at)] = 1;
  refill_standins(
      at, size(), observed.data(), [&](int i) { return values[static_cast<std::size_t>(i)]; },
      [&](int i, double v) { values[static_cast<std::size_t>(i)] = v; });
  return true;
}

bool WindowHistory::newest_observed(int offset) const {
  for (int i = size() - offset; i < size(); ++i)
    if (i >= 0 && observed[static_cast<std::size_t>(i)])
      return false;
  return true;
}

double WindowHistory::continuation() const {
  return continue_series(size(), observed.data(),
                         [&](int i) { return values[static_cast<std::size_t>(i)]; });
}

void WindowHistory::trim(int keep) {
  if (size() <= 2 * keep)
    return;
  const auto drop = static_cast<std::ptrdiff_t>(values.size()) - keep;
  values.erase(values.begin(), values.begin() + drop);
  errors.erase(errors.begin(), errors.begin() + drop);
  observed.erase(observed.begin(), observed.begin() + drop);
}

} // namespace chaostrack::predictor
