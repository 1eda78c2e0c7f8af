#include "chaostrack/metrics/diebold_mariano.hpp"

#include <boost/math/distributions/students_t.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaostrack::metrics {

int newey_west_lags(std::size_t samples, int horizon) {
  const double rule = std::floor(4.0 * std::pow(static_cast<double>(samples) / 100.0, 2.0 / 9.0));
  return std::max(horizon - 1, static_cast<int>(rule));
}

std::optional<DieboldMariano> diebold_mariano(const std::vector<std::vector<double>> &segments,
                                              int lags, int horizon) {
  if (lags < 0 || horizon < 1)
    throw std::invalid_argument(fmt::format(
        "Diebold-Mariano: lags {} must be >= 0 and the horizon {} >= 1", lags, horizon));
  double largest = 0;
  for (const auto &s : segments)
    for (double d : s) {
      if (!std::isfinite(d))
        throw std::invalid_argument("Diebold-Mariano: a loss differential is not finite");
      largest = std::max(largest, std::abs(d));
    }
  const double close = kConstantTolerance * largest;
  const auto same = [close](const std::vector<double> &x, const std::vector<double> &y) {
    if (x.size() != y.size())
      return false;
    for (std::size_t t = 0; t < x.size(); ++t)
      if (std::abs(x[t] - y[t]) > close)
        return false;
    return true;
  };
  std::vector<const std::vector<double> *> distinct;
  std::size_t copies = 0;
  for (const auto &s : segments) {
    const bool copy = std::any_of(distinct.begin(), distinct.end(),
                                  [&](const std::vector<double> *d) { return same(*d, s); });
    copies += copy ? 1 : 0;
    if (!copy)
      distinct.push_back(&s);
  }
  double sum = 0, magnitude = 0;
  std::size_t T = 0;
  for (const auto *s : distinct)
    for (double d : *s) {
      sum += d;
      magnitude += std::abs(d);
      ++T;
    }
  if (T < 2)
    return std::nullopt;
  const double mean = sum / static_cast<double>(T);
  // gamma_k over pairs within a segment, divided by T (the usual biased estimator).
  const auto gamma = [&](int k) {
    double g = 0;
    for (const auto *d : distinct)
      for (std::size_t t = static_cast<std::size_t>(k), n = d->size(); t < n; ++t) {
        const auto &s = *d;
        g += (s[t] - mean) * (s[t - static_cast<std::size_t>(k)] - mean);
      }
    return g / static_cast<double>(T);
  };
  const double gamma0 = gamma(0);
  double variance = gamma0;
  for (int k = 1; k <= lags; ++k)
    variance += 2.0 * (1.0 - k / (lags + 1.0)) * gamma(k);
  const double rounding = kConstantTolerance * magnitude / static_cast<double>(T);
  if (!(variance > 0) || std::sqrt(gamma0) <= rounding)
    return std::nullopt;
  DieboldMariano dm;
  dm.mean_differential = mean;
  const double t = static_cast<double>(T), h = horizon;
  dm.uncorrected = mean / std::sqrt(variance / t);
  // HLN (1997), eq. (9); the factor is real for T >= 2h - 1, else left at 1.
  const double factor = (t + 1 - 2 * h + h * (h - 1) / t) / t;
  dm.statistic = dm.uncorrected * (factor > 0 ? std::sqrt(factor) : 1.0);
  const boost::math::students_t student(t - 1);
  dm.p_value = 2 * boost::math::cdf(boost::math::complement(student, std::abs(dm.statistic)));
  dm.samples = T;
  dm.lags = lags;
  dm.copies = copies;
  return dm;
}

std::string p_value_text(double p) {
  return p < 1e-16 ? std::string("p < 1e-16") : fmt::format("p = {:.2g}", p);
}

} // namespace chaostrack::metrics
