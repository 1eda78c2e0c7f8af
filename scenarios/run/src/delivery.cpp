#include "chaostrack/scenarios/run/delivery.hpp"

#include <algorithm>
#include <cmath>

namespace chaostrack::scenarios {

Delivery delivery(const Series &s) {
  const std::size_t n = s.size();
  Delivery d;
  d.late.resize(n);
  d.on_time.assign(n, false);
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < n; ++k)
    if (s.measured_valid[k])
      order.push_back(k);
  const auto arrival = [&](std::size_t k) { return s.arrival.empty() ? s.t[k] : s.arrival[k]; };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return arrival(a) < arrival(b); });
  const std::size_t steps = n > 0 ? n - 1 : 0; // the last sample has no step
  for (const std::size_t j : order) {
    const double a = arrival(j);
    // The first step at or after the arrival (to rounding: delay 0.2 s on a
    // 0.2 s grid arrives with the next step).
    const auto it = std::lower_bound(
        s.t.begin() + static_cast<std::ptrdiff_t>(j), s.t.end(), a,
        [](double t, double at) { return t + 1e-9 * std::max(1.0, std::abs(t)) < at; });
    const auto k = static_cast<std::size_t>(it - s.t.begin());
    if (k == j)
      d.on_time[j] = true;
    else if (k >= steps)
      continue; // after the run
    else if (k - j > static_cast<std::size_t>(kMaxLateSamples))
      ++d.undelivered;
    else {
      d.late[k].push_back(j);
      d.late_samples = std::max(d.late_samples, static_cast<int>(k - j));
    }
  }
  return d;
}

} // namespace chaostrack::scenarios
