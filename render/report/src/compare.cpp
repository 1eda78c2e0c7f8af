#include "chaostrack/report/compare.hpp"

#include "chaostrack/report/summary_markdown.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

namespace chaostrack::report {
namespace {

using nlohmann::json;

struct MetricName {
  std::string base, axis;
  int horizon = 1;
};

// NAME[AXIS]@hN, the [AXIS] and @hN optional. (By hand: std::regex trips
// GCC 12's -Wmaybe-uninitialized under the sanitizers.)
std::optional<MetricName> parse_metric(const std::string &text) {
  MetricName n;
  std::string rest = text;
  const auto at = rest.find("@h");
  bool has_horizon = false;
  if (at != std::string::npos) {
    const std::string digits = rest.substr(at + 2);
    if (digits.empty() || digits.size() > 5 ||
        digits.find_first_not_of("0123456789") != std::string::npos)
      return std::nullopt;
    n.horizon = std::stoi(digits);
    has_horizon = true;
    rest = rest.substr(0, at);
  }
  const auto open = rest.find('[');
  if (open != std::string::npos) {
    if (rest.back() != ']' || rest.size() < open + 3)
      return std::nullopt;
    n.axis = rest.substr(open + 1, rest.size() - open - 2);
    if (n.axis.find_first_not_of("abcdefghijklmnopqrstuvwxyz") != std::string::npos)
      return std::nullopt;
    rest = rest.substr(0, open);
  }
  n.base = rest;
  const auto &names = compare_metric_names();
  if (std::find(names.begin(), names.end(), n.base) == names.end() || n.horizon < 1)
    return std::nullopt;
  const bool per_axis = n.base == "rmse" || n.base == "mae";
  const bool timing = n.base.rfind("step_time", 0) == 0;
  if (per_axis != !n.axis.empty() || (timing && has_horizon))
    return std::nullopt;
  return n;
}

bool is_consistency(const std::string &base) { return base == "nees" || base == "coverage_95"; }
// The size and score of a horizon's regions (consistency.sharpness_95,
// consistency.interval_score): lower is better, as for errors.
bool is_region_size(const std::string &base) {
  return base == "sharpness_95" || base == "interval_score";
}

// The object of `section` ("against_truth", "consistency") at the metric's
// horizon, or nullptr: a look-up, not a copy of the per-block arrays.
const json *at_horizon(const json &p, const std::string &section, int horizon) {
  const auto in = [&](const json &o) -> const json * {
    const auto it = o.find(section);
    return it != o.end() && it->is_object() ? &*it : nullptr;
  };
  if (!p.contains("horizons"))
    return horizon == 1 ? in(p) : nullptr;
  for (const auto &h : p["horizons"])
    if (h.value("horizon", 0) == horizon)
      return in(h);
  return nullptr;
}

const json *find_predictor(const RunRecord &r, const std::string &name) {
  for (const auto &p : r.metrics["predictors"])
    if (p.value("name", "") == name)
      return &p;
  return nullptr;
}

std::optional<double> metric_of(const json &p, const MetricName &m) {
  if (m.base == "step_time_median_us")
    return json_number(p.value("step_time_us", json()), "median");
  if (m.base == "step_time_p95_us")
    return json_number(p.value("step_time_us", json()), "p95");
  if (is_consistency(m.base) || is_region_size(m.base)) {
    const json *c = at_horizon(p, "consistency", m.horizon);
    if (!c || c->value("scored", 0) == 0)
      return std::nullopt;
    return json_number(*c, m.base.c_str());
  }
  const json *scored = at_horizon(p, "against_truth", m.horizon);
  if (!scored)
    return std::nullopt;
  const json &truth = *scored;
  if (!truth.is_object() || truth.value("scored", 0) == 0)
    return std::nullopt;
  if (!m.axis.empty()) {
    const auto axes = truth.value("axes", json());
    return axes.contains(m.axis) ? json_number(axes[m.axis], m.base.c_str()) : std::nullopt;
  }
  if (m.base == "fraction_above_threshold")
    return json_number(truth, "fraction_above_threshold");
  return json_number(truth, m.base.c_str());
}

// Whether the NEES at m's horizon is of a calibrated region (an older
// metrics.json reported one, "against": "the measurement (calibrated region)").
bool calibrated_nees(const json &p, const MetricName &m) {
  const json *c = at_horizon(p, "consistency", m.horizon);
  return c && c->value("against", "").find("calibrated") != std::string::npos;
}

// How far a consistency metric is from its ideal: |ln(NEES / n)| for the
// NEES of an n-dimensional error, |coverage - 0.95| for the coverage.
double distance_from_ideal(const MetricName &m, double value, int dimension) {
  if (m.base == "nees")
    return value > 0 ? std::abs(std::log(value / dimension))
                     : std::numeric_limits<double>::infinity();
  return std::abs(value - 0.95);
}

int dimension_of(const json &p) {
  const auto axes = p.value("axes", json());
  return axes.is_object() && !axes.empty() ? static_cast<int>(axes.size()) : 3;
}

// The default metrics of one scenario: rmse_3d at every horizon either side
// scored, then nees and coverage_95 at every horizon where either side has them.
std::vector<std::string> default_metrics(const RunRecord &now, const RunRecord &base) {
  std::set<int> horizons, consistent;
  for (const RunRecord *side : {&now, &base})
    for (const auto &p : side->metrics["predictors"]) {
      std::set<int> own{1};
      if (p.contains("horizons")) {
        own.clear();
        for (const auto &h : p["horizons"])
          own.insert(h.value("horizon", 1));
      }
      for (const int h : own) {
        horizons.insert(h);
        if (at_horizon(p, "consistency", h))
          consistent.insert(h);
      }
    }
  const auto name = [](const char *base, int h) {
    return h == 1 ? std::string(base) : fmt::format("{}@h{}", base, h);
  };
  std::vector<std::string> metrics;
  for (const int h : horizons)
    metrics.push_back(name("rmse_3d", h));
  // The interval score too: a proper score, it punishes a region's width as
  // well as its misses (coverage alone rewards a useless region). NEES only
  // where a side reports one (a predictor's own Gaussian).
  for (const int h : consistent) {
    metrics.push_back(name("nees", h));
    metrics.push_back(name("coverage_95", h));
    metrics.push_back(name("interval_score", h));
  }
  return metrics;
}

std::string percent(const std::optional<double> &c) {
  if (!c)
    return "-";
  return std::isfinite(*c) ? fmt::format("{:+.1f} %", 100 * *c) : "new";
}

} // namespace

const std::vector<std::string> &compare_metric_names() {
  static const std::vector<std::string> names{"rmse_3d",
                                              "max_error_3d",
                                              "fraction_above_threshold",
                                              "nees",
                                              "coverage_95",
                                              "sharpness_95",
                                              "interval_score",
                                              "step_time_median_us",
                                              "step_time_p95_us",
                                              "rmse",
                                              "mae"};
  return names;
}

bool is_compare_metric(const std::string &metric) { return parse_metric(metric).has_value(); }

void CompareOptions::validate() const {
  if (!(tolerance >= 0) || !std::isfinite(tolerance))
    throw std::invalid_argument(fmt::format("tolerance must be >= 0, got {}", tolerance));
  if (!(absolute >= 0) || !std::isfinite(absolute))
    throw std::invalid_argument(fmt::format("absolute tolerance must be >= 0, got {}", absolute));
  if (!(coverage_tolerance >= 0) || !std::isfinite(coverage_tolerance))
    throw std::invalid_argument(
        fmt::format("coverage tolerance must be >= 0, got {}", coverage_tolerance));
  for (const auto &m : metrics)
    if (!is_compare_metric(m))
      throw std::invalid_argument(fmt::format(
          "unknown metric '{}'; expected rmse_3d, max_error_3d, fraction_above_threshold, "
          "nees, coverage_95, sharpness_95, interval_score, step_time_median_us, "
          "step_time_p95_us, rmse[AXIS] or mae[AXIS], "
          "error metrics with "
          "an optional @hN (N samples ahead)",
          m));
}

const char *status_name(ChangeStatus s) {
  switch (s) {
  case ChangeStatus::same:
    return "ok";
  case ChangeStatus::improved:
    return "improved";
  case ChangeStatus::regressed:
    return "REGRESSION";
  case ChangeStatus::only_new:
    return "only in new";
  case ChangeStatus::only_base:
    return "only in base";
  case ChangeStatus::unmeasured:
    return "not measured";
  }
  return "";
}

int CompareReport::comparisons() const {
  return static_cast<int>(std::count_if(rows.begin(), rows.end(), [](const CompareRow &r) {
    return r.status == ChangeStatus::same || r.status == ChangeStatus::improved ||
           r.status == ChangeStatus::regressed;
  }));
}

int CompareReport::missing() const {
  std::set<std::pair<std::string, std::string>> gone;
  for (const auto &r : rows)
    if (r.status == ChangeStatus::only_base)
      gone.insert({r.scenario, r.predictor});
  return static_cast<int>(gone.size() + only_base_scenarios.size());
}

int CompareReport::regressions() const {
  const auto regressed = std::count_if(rows.begin(), rows.end(), [](const CompareRow &r) {
    return r.status == ChangeStatus::regressed;
  });
  return static_cast<int>(regressed) + (allow_missing ? 0 : missing());
}

CompareReport compare_results(const std::vector<RunRecord> &now, const std::vector<RunRecord> &base,
                              const CompareOptions &o) {
  o.validate();
  std::map<std::string, const RunRecord *> old_by, new_by;
  for (const auto &r : base)
    old_by[r.scenario] = &r;
  for (const auto &r : now)
    new_by[r.scenario] = &r;
  CompareReport report;
  report.allow_missing = o.allow_missing;
  for (const auto &[name, r] : old_by)
    if (!new_by.count(name))
      report.only_base_scenarios.push_back(name);
  for (const auto &[name, r] : new_by) {
    const auto it = old_by.find(name);
    if (it == old_by.end()) {
      report.only_new_scenarios.push_back(name);
      continue;
    }
    std::vector<std::string> predictors;
    std::set<std::string> seen;
    for (const RunRecord *side : {r, it->second})
      for (const auto &p : side->metrics["predictors"])
        if (seen.insert(p.value("name", "")).second)
          predictors.push_back(p.value("name", ""));
    const bool by_default = o.metrics.empty();
    const auto metrics = by_default ? default_metrics(*r, *it->second) : o.metrics;
    for (const auto &pname : predictors) {
      const json *pn = find_predictor(*r, pname), *pb = find_predictor(*it->second, pname);
      for (const auto &metric : metrics) {
        const auto m = *parse_metric(metric);
        CompareRow row{
            name, pname, metric, std::nullopt, std::nullopt, std::nullopt, ChangeStatus::same, {}};
        if (!pb || !pn) {
          row.status = pb ? ChangeStatus::only_base : ChangeStatus::only_new;
          if (pb)
            row.base = metric_of(*pb, m);
          if (pn)
            row.now = metric_of(*pn, m);
          if (by_default && !row.base && !row.now &&
              (is_consistency(m.base) || is_region_size(m.base)))
            continue; // no covariance on the side it is on
          report.rows.push_back(row);
          continue;
        }
        row.base = metric_of(*pb, m);
        row.now = metric_of(*pn, m);
        if (by_default && !row.base && !row.now &&
            (is_consistency(m.base) || is_region_size(m.base)))
          continue; // a predictor that states no covariance on either side
        // An older base's NEES of a calibrated region: no Gaussian's, no
        // longer reported, so not lost.
        if (by_default && m.base == "nees" && !row.now && row.base && calibrated_nees(*pb, m))
          continue;
        if (!row.now && row.base) {
          row.status = ChangeStatus::regressed; // measured before, not now
        } else if (!row.now || !row.base) {
          row.status = ChangeStatus::unmeasured;
        } else if (is_consistency(m.base)) {
          const double b = *row.base, n = *row.now;
          row.change = b != 0 ? (n - b) / std::abs(b) : 0.0;
          const int dim = dimension_of(*pn);
          const double db = distance_from_ideal(m, b, dim), dn = distance_from_ideal(m, n, dim);
          const double allowed = m.base == "nees" ? std::log1p(o.tolerance) : o.coverage_tolerance;
          if (dn > db + allowed)
            row.status = ChangeStatus::regressed;
          else if (dn < db - allowed)
            row.status = ChangeStatus::improved;
        } else {
          const double b = *row.base, n = *row.now;
          row.change = b != 0 ? (n - b) / std::abs(b)
                              : (n == 0 ? 0.0 : std::numeric_limits<double>::infinity());
          if (n > b + o.tolerance * std::abs(b) + o.absolute)
            row.status = ChangeStatus::regressed;
          else if (n < b - o.tolerance * std::abs(b) - o.absolute)
            row.status = ChangeStatus::improved;
        }
        report.rows.push_back(row);
      }
    }
  }
  return report;
}

std::string compare_text(const CompareReport &r, const CompareOptions &o) {
  std::size_t ws = 8, wp = 9, wm = 6;
  for (const auto &row : r.rows) {
    ws = std::max(ws, row.scenario.size());
    wp = std::max(wp, row.predictor.size());
    wm = std::max(wm, row.metric.size());
  }
  std::string s = fmt::format("{:<{}}  {:<{}}  {:<{}}  {:>10}  {:>10}  {:>9}  {}\n", "scenario", ws,
                              "predictor", wp, "metric", wm, "base", "new", "change", "status");
  for (const auto &row : r.rows)
    s += fmt::format("{:<{}}  {:<{}}  {:<{}}  {:>10}  {:>10}  {:>9}  {}{}\n", row.scenario, ws,
                     row.predictor, wp, row.metric, wm, cell(row.base), cell(row.now),
                     percent(row.change), status_name(row.status),
                     row.note.empty() ? "" : " (" + row.note + ")");
  for (const auto &n : r.only_new_scenarios)
    s += fmt::format("scenario {}: only in new\n", n);
  for (const auto &n : r.only_base_scenarios)
    s += fmt::format("scenario {}: only in base\n", n);
  s += fmt::format("{} regression(s) beyond {:g} % (and {:g} absolute) in {} comparisons",
                   r.regressions(), 100 * o.tolerance, o.absolute, r.comparisons());
  if (r.missing())
    s += fmt::format("; {} missing from the new results ({})", r.missing(),
                     r.allow_missing ? "allowed" : "a regression; --allow-missing accepts it");
  return s + "\n";
}

std::string compare_markdown(const CompareReport &r, const CompareOptions &o) {
  std::string s = fmt::format("## chaostrack compare: {} regression(s) beyond {:g} %\n\n",
                              r.regressions(), 100 * o.tolerance);
  s += "| scenario | predictor | metric | base | new | change | status |\n";
  s += "|---|---|---|---:|---:|---:|---|\n";
  for (const auto &row : r.rows)
    s += fmt::format("| {} | {} | {} | {} | {} | {} | {}{} |\n", row.scenario, row.predictor,
                     row.metric, cell(row.base), cell(row.now), percent(row.change),
                     row.status == ChangeStatus::regressed ? "**REGRESSION**"
                                                           : status_name(row.status),
                     row.note.empty() ? "" : " (" + row.note + ")");
  for (const auto &n : r.only_new_scenarios)
    s += fmt::format("\nScenario {} is only in the new results.\n", n);
  for (const auto &n : r.only_base_scenarios)
    s += fmt::format("\nScenario {} is only in the base results.\n", n);
  return s;
}

std::string compare_csv(const CompareReport &r) {
  auto num = [](const std::optional<double> &v) {
    return v && std::isfinite(*v) ? fmt::format("{}", *v) : std::string();
  };
  std::string s = "scenario,predictor,metric,base,new,change,status\n";
  for (const auto &row : r.rows)
    s += fmt::format("{},{},\"{}\",{},{},{},{}\n", row.scenario, row.predictor, row.metric,
                     num(row.base), num(row.now), num(row.change), status_name(row.status));
  for (const auto &n : r.only_new_scenarios)
    s += fmt::format("{},,,,,,{}\n", n, "only in new");
  for (const auto &n : r.only_base_scenarios)
    s += fmt::format("{},,,,,,{}\n", n, "only in base");
  return s;
}

} // namespace chaostrack::report
