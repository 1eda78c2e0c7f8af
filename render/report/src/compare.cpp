#include "chaostrack/report/compare.hpp"

#include "chaostrack/report/summary_markdown.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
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
  json truth = p.value("against_truth", json());
  if (p.contains("horizons")) {
    truth = json();
    for (const auto &h : p["horizons"])
      if (h.value("horizon", 0) == m.horizon)
        truth = h.value("against_truth", json());
  } else if (m.horizon != 1) {
    return std::nullopt;
  }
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
  if (metrics.empty())
    throw std::invalid_argument("no metric to compare");
  for (const auto &m : metrics)
    if (!is_compare_metric(m))
      throw std::invalid_argument(fmt::format(
          "unknown metric '{}'; expected rmse_3d, max_error_3d, fraction_above_threshold, "
          "step_time_median_us, step_time_p95_us, rmse[AXIS] or mae[AXIS], error metrics with "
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

int CompareReport::regressions() const {
  return static_cast<int>(std::count_if(rows.begin(), rows.end(), [](const CompareRow &r) {
    return r.status == ChangeStatus::regressed;
  }));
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
    for (const auto &pname : predictors) {
      const json *pn = find_predictor(*r, pname), *pb = find_predictor(*it->second, pname);
      for (const auto &metric : o.metrics) {
        const auto m = *parse_metric(metric);
        CompareRow row{
            name, pname, metric, std::nullopt, std::nullopt, std::nullopt, ChangeStatus::same};
        if (!pb || !pn) {
          row.status = pb ? ChangeStatus::only_base : ChangeStatus::only_new;
          if (pb)
            row.base = metric_of(*pb, m);
          if (pn)
            row.now = metric_of(*pn, m);
          report.rows.push_back(row);
          continue;
        }
        row.base = metric_of(*pb, m);
        row.now = metric_of(*pn, m);
        if (!row.now && row.base) {
          row.status = ChangeStatus::regressed; // measured before, not now
        } else if (!row.now || !row.base) {
          row.status = ChangeStatus::unmeasured;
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
    s += fmt::format("{:<{}}  {:<{}}  {:<{}}  {:>10}  {:>10}  {:>9}  {}\n", row.scenario, ws,
                     row.predictor, wp, row.metric, wm, cell(row.base), cell(row.now),
                     percent(row.change), status_name(row.status));
  for (const auto &n : r.only_new_scenarios)
    s += fmt::format("scenario {}: only in new\n", n);
  for (const auto &n : r.only_base_scenarios)
    s += fmt::format("scenario {}: only in base\n", n);
  s += fmt::format("{} regression(s) beyond {:g} % (and {:g} absolute) in {} comparisons\n",
                   r.regressions(), 100 * o.tolerance, o.absolute, r.rows.size());
  return s;
}

std::string compare_markdown(const CompareReport &r, const CompareOptions &o) {
  std::string s = fmt::format("## chaostrack compare: {} regression(s) beyond {:g} %\n\n",
                              r.regressions(), 100 * o.tolerance);
  s += "| scenario | predictor | metric | base | new | change | status |\n";
  s += "|---|---|---|---:|---:|---:|---|\n";
  for (const auto &row : r.rows)
    s += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", row.scenario, row.predictor,
                     row.metric, cell(row.base), cell(row.now), percent(row.change),
                     row.status == ChangeStatus::regressed ? "**REGRESSION**"
                                                           : status_name(row.status));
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
