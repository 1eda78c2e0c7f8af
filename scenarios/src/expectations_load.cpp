// The `expect:` list of a scenario, a comparison experiment or a sweep.
#include "yaml_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace chaostrack::scenarios::detail {
namespace {

std::string joined(const std::vector<std::string> &items) {
  std::string s;
  for (const auto &i : items)
    s += (s.empty() ? "" : ", ") + i;
  return s;
}

const char *context_name(ExpectationContext c) {
  switch (c) {
  case ExpectationContext::run:
    return "a scenario";
  case ExpectationContext::comparison:
    return "a comparison experiment";
  case ExpectationContext::sweep:
    return "a sweep";
  }
  return "";
}

void check_predictor(const YamlReader &r, const YAML::Node &at, const std::string &name,
                     const std::vector<predictor::PredictorSpec> &predictors) {
  if (name == "*")
    return;
  std::set<std::string> known;
  for (const auto &p : predictors) {
    if (p.display_name() == name || p.type == name)
      return;
    known.insert(p.display_name());
  }
  r.fail(at,
         fmt::format("expect: no predictor '{}' here{}; its predictors: {} (or \"*\")", name,
                     predictor::did_you_mean(name, known), joined({known.begin(), known.end()})));
}

} // namespace

std::vector<Expectation> read_expectations(const YamlReader &r, const YAML::Node &node,
                                           const ExpectationTargets &t) {
  std::vector<Expectation> list;
  if (!node)
    return list;
  r.expect_sequence(node, "expect");
  const bool sweep = t.context == ExpectationContext::sweep;
  std::set<std::string> keys{"predictor", "metric", "axis", "horizon", "min", "max"};
  if (sweep)
    keys.insert({"sigma", "scenario"});
  for (const auto &item : node) {
    r.expect_map(item, "an expectation", keys);
    Expectation e;
    e.line = item.Mark().line + 1;
    if (!item["predictor"] || !item["metric"])
      r.fail(item, "an expectation needs a predictor (a name, a label or \"*\") and a metric, "
                   "e.g. {predictor: imm, metric: rmse_3d, max: 1.5}");
    e.predictor = r.text(item, "predictor", "");
    check_predictor(r, item["predictor"], e.predictor, t.predictors);
    e.metric = r.text(item, "metric", "");
    const auto *metric = find_expectation_metric(e.metric);
    if (!metric || std::find(metric->contexts.begin(), metric->contexts.end(), t.context) ==
                       metric->contexts.end()) {
      std::set<std::string> names;
      for (const auto &m : expectation_metrics())
        if (std::find(m.contexts.begin(), m.contexts.end(), t.context) != m.contexts.end())
          names.insert(m.name);
      r.fail(item["metric"],
             fmt::format("expect: {} '{}' in {}{}; expected one of: {}",
                         metric ? "no metric" : "unknown metric", e.metric, context_name(t.context),
                         predictor::did_you_mean(e.metric, names),
                         joined({names.begin(), names.end()})));
    }
    if (metric->per_axis) {
      if (!item["axis"])
        r.fail(item, fmt::format("expect: metric {} is per axis: give axis ({})", e.metric,
                                 joined(t.axes)));
      e.axis = r.text(item, "axis", "");
      if (std::find(t.axes.begin(), t.axes.end(), e.axis) == t.axes.end())
        r.fail(item["axis"],
               fmt::format("expect: axis '{}' is not one of {}", e.axis, joined(t.axes)));
    } else if (item["axis"]) {
      r.fail(item["axis"], fmt::format("expect: metric {} is not per axis (no axis)", e.metric));
    }
    e.horizon = r.whole(item, "horizon", 1, 1, kMaxHorizon);
    if (e.horizon != 1 && !metric->any_horizon)
      r.fail(item["horizon"],
             fmt::format("expect: metric {} is scored at horizon 1 only", e.metric));
    if (e.horizon != 1 && !t.horizons.empty() &&
        std::find(t.horizons.begin(), t.horizons.end(), e.horizon) == t.horizons.end()) {
      std::vector<std::string> hs;
      for (int h : t.horizons)
        hs.push_back(std::to_string(h));
      r.fail(item["horizon"], fmt::format("expect: horizon {} is not scored here (metrics "
                                          "horizons: {})",
                                          e.horizon, joined(hs)));
    }
    e.min = r.optional_number(item, "min");
    e.max = r.optional_number(item, "max");
    if (!e.min && !e.max)
      r.fail(item, "an expectation needs a bound: max, min or both");
    for (const char *k : {"min", "max"})
      if (item[k] && !std::isfinite(r.number(item[k], k)))
        r.fail(item[k], fmt::format("expect: {} must be finite", k));
    if (e.min && e.max && *e.min > *e.max)
      r.fail(item["min"], fmt::format("expect: min {} is above max {}", *e.min, *e.max));
    if (sweep) {
      e.sigma = r.optional_number(item, "sigma");
      e.scenario = r.text(item, "scenario", "");
      if (!e.scenario.empty() && std::find(t.scenario_names.begin(), t.scenario_names.end(),
                                           e.scenario) == t.scenario_names.end())
        r.fail(item["scenario"], fmt::format("expect: no scenario '{}' in this sweep ({})",
                                             e.scenario, joined(t.scenario_names)));
    }
    list.push_back(e);
  }
  return list;
}

} // namespace chaostrack::scenarios::detail
