// The `expect:` list of a scenario, a comparison experiment or a sweep.
#include "chaostrack/scenarios/file/yaml_reader.hpp"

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
  case ExpectationContext::tracking:
    return "a tracker's scenario";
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
  std::set<std::string> keys{"predictor", "metric", "axis",           "horizon",
                             "min",       "max",    "min_ratio",      "max_ratio",
                             "of",        "rank",   "not_worse_than", "p"};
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
    e.min_ratio = r.optional_number(item, "min_ratio");
    e.max_ratio = r.optional_number(item, "max_ratio");
    const int kinds =
        (e.min || e.max) + (e.min_ratio || e.max_ratio) + !!item["rank"] + !!item["not_worse_than"];
    if (kinds == 0)
      r.fail(item, "an expectation needs a bound: max and/or min; max_ratio and/or min_ratio "
                   "with of; rank; or not_worse_than");
    if (kinds > 1)
      r.fail(item, "an expectation takes one kind of bound (min/max, a ratio, rank or "
                   "not_worse_than): write one entry per bound");
    for (const char *k : {"min", "max", "min_ratio", "max_ratio"})
      if (item[k] && !std::isfinite(r.number(item[k], k)))
        r.fail(item[k], fmt::format("expect: {} must be finite", k));
    if (e.min && e.max && *e.min > *e.max)
      r.fail(item["min"], fmt::format("expect: min {} is above max {}", *e.min, *e.max));
    for (const char *k : {"min_ratio", "max_ratio"})
      if (item[k] && !(r.number(item[k], k) > 0))
        r.fail(item[k], fmt::format("expect: {} must be > 0", k));
    if (e.min_ratio && e.max_ratio && *e.min_ratio > *e.max_ratio)
      r.fail(item["min_ratio"],
             fmt::format("expect: min_ratio {} is above max_ratio {}", *e.min_ratio, *e.max_ratio));
    if ((e.min_ratio || e.max_ratio) != !!item["of"])
      r.fail(item, item["of"] ? "expect: 'of' goes with max_ratio or min_ratio"
                              : "expect: a ratio needs 'of': the predictor it is a ratio to (or "
                                "best)");
    if (item["of"]) {
      e.of = r.text(item, "of", "");
      if (e.of == "best" && !metric->ranked)
        r.fail(item["of"], fmt::format("expect: {} has no best (lower is not better)", e.metric));
      if (e.of != "best") {
        if (e.of == "*")
          r.fail(item["of"], "expect: 'of' names one predictor (or best), not \"*\"");
        check_predictor(r, item["of"], e.of, t.predictors);
      }
    }
    if (item["rank"]) {
      e.rank = r.whole(item, "rank", 1, 1, 1000);
      if (!metric->ranked)
        r.fail(item["rank"],
               fmt::format("expect: {} cannot be ranked (lower is not better)", e.metric));
    }
    if (item["p"] && !item["not_worse_than"])
      r.fail(item["p"], "expect: p goes with not_worse_than");
    if (item["not_worse_than"]) {
      if (e.metric != "rmse_3d")
        r.fail(item["metric"], "expect: not_worse_than tests rmse_3d (the errors' squares)");
      if (t.context == ExpectationContext::tracking)
        r.fail(item["not_worse_than"], "expect: not_worse_than is for a single-target scenario or "
                                       "a comparison experiment; use max_ratio or rank");
      if (sweep)
        r.fail(item["not_worse_than"],
               "expect: not_worse_than is for a scenario or a comparison experiment (a sweep's "
               "summary keeps no per-seed pairs); use max_ratio or rank");
      e.not_worse_than = r.text(item, "not_worse_than", "");
      if (e.not_worse_than == "*" || e.not_worse_than == "best")
        r.fail(item["not_worse_than"], "expect: not_worse_than names one predictor");
      check_predictor(r, item["not_worse_than"], e.not_worse_than, t.predictors);
      e.p = r.number(item, "p", 0.05);
      if (!(e.p > 0 && e.p < 1))
        r.fail(item["p"], fmt::format("expect: p must be in (0, 1), got {}", e.p));
    }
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
