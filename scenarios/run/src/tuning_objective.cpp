// The objective's text ("0.5*rmse_3d@1s+mae@5").
#include "chaostrack/scenarios/run/tuning.hpp"

#include "chaostrack/predictor/parameter_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace chaostrack::scenarios {

const std::vector<std::pair<std::string, std::string>> &objective_metrics() {
  static const std::vector<std::pair<std::string, std::string>> list{
      {"rmse_3d", "3-D RMSE against the truth (m)"},
      {"max_error_3d", "largest 3-D error (m)"},
      {"mae", "mean absolute error, the mean over the axes (m)"},
      {"log_score", "minus the mean log density of the truth under the stated covariance"},
      {"coverage_error", "|coverage of the 95 % region - 0.95|"}};
  return list;
}

std::vector<ObjectiveTerm> parse_objective(const std::string &text, double interval) {
  std::vector<ObjectiveTerm> terms;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto end = std::min(text.find('+', start), text.size());
    const std::string item = text.substr(start, end - start);
    ObjectiveTerm term;
    std::string rest = item;
    if (const auto star = rest.find('*'); star != std::string::npos) {
      const std::string weight = rest.substr(0, star); // strtod's `stop` points into it
      char *stop = nullptr;
      term.weight = std::strtod(weight.c_str(), &stop);
      if (star == 0 || *stop != '\0' || !std::isfinite(term.weight) || term.weight <= 0)
        throw std::invalid_argument(
            fmt::format("objective '{}': the weight in '{}' must be a number > 0", text, item));
      rest = rest.substr(star + 1);
    }
    const auto at = rest.find('@');
    term.metric = rest.substr(0, at);
    bool known = false;
    for (const auto &[name, what] : objective_metrics())
      known = known || name == term.metric;
    if (!known) {
      std::string names;
      for (const auto &[name, what] : objective_metrics())
        names += (names.empty() ? "" : ", ") + name;
      throw std::invalid_argument(
          fmt::format("objective '{}': unknown metric '{}'; known: {}", text, term.metric, names));
    }
    if (at != std::string::npos) {
      std::string h = rest.substr(at + 1);
      const bool seconds = !h.empty() && h.back() == 's';
      if (seconds)
        h.pop_back();
      char *stop = nullptr;
      const double v = std::strtod(h.c_str(), &stop);
      const double samples = seconds ? v / interval : v;
      if (h.empty() || *stop != '\0' || !(samples >= 1) ||
          std::abs(samples - std::round(samples)) > 1e-9 * samples)
        throw std::invalid_argument(fmt::format(
            "objective '{}': the horizon in '{}' must be a whole number of samples >= 1 "
            "(or of {:g} s intervals, with 's')",
            text, item, interval));
      term.horizon = static_cast<int>(std::lround(samples));
    }
    terms.push_back(term);
    start = end + 1;
  }
  return terms;
}

} // namespace chaostrack::scenarios
