// What chaostrack tune writes: tuned.yaml, tune.json and its report.
#include "chaostrack/scenarios/run/tuning.hpp"

#include "chaostrack/sim/csv_output.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>

namespace chaostrack::scenarios {
namespace {
double mean(const std::vector<double> &v) {
  double s = 0;
  for (double x : v)
    s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}
} // namespace

std::string tuned_yaml(const TuneReport &r, const TuneSettings &t) {
  std::string out =
      fmt::format("# Tuned by chaostrack tune on {} ({} evaluations, {}; stopped by {}).\n",
                  r.scenario, r.evaluations.size(), r.algorithm, r.stop_reason);
  out += fmt::format("# Objective: {}, the mean over ", r.objective);
  out += r.recorded ? fmt::format("the first {:g} % of the track.\n", 100 * t.split)
                    : fmt::format("training seeds {}.\n# The seeds vary: {}.\n",
                                  seed_list_text(t.train_seeds), r.varied);
  for (const auto &p : r.parameters)
    out += fmt::format("#   {}: {:.6g} (given {:.6g}; searched [{:.6g}, {:.6g}]{})\n", p.key,
                       p.tuned, p.start, p.lo, p.hi, p.log_scale ? " in log space" : "");
  out += fmt::format("# Test ({}): objective {:.6g} tuned, {:.6g} given; {}.\n",
                     r.recorded ? "the rest of the track" : "seeds " + seed_list_text(r.test_seeds),
                     mean(r.test_objective_tuned), mean(r.test_objective_given), r.verdict);
  out += "- " + predictor_yaml(r.tuned) + "\n";
  return out;
}

std::string tune_json(const TuneReport &r, const TuneSettings &t) {
  using nlohmann::json;
  json j;
  j["schema"] = "chaostrack.tune/1";
  j["scenario"] = r.scenario;
  j["predictor"] = r.given.type;
  j["objective"] = r.objective;
  j["algorithm"] = r.algorithm;
  j["budget"] = t.budget;
  j["stop"] = r.stop_reason;
  j["seconds"] = r.seconds;
  if (r.recorded)
    j["split"] = t.split;
  else {
    j["train_seeds"] = t.train_seeds;
    j["test_seeds"] = t.test_seeds;
  }
  for (const auto &p : r.parameters)
    j["parameters"].push_back({{"key", p.key},
                               {"lo", p.lo},
                               {"hi", p.hi},
                               {"log_scale", p.log_scale},
                               {"given", p.start},
                               {"tuned", p.tuned}});
  const auto number = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  for (const auto &e : r.evaluations) {
    json x{{"values", e.values}, {"objective", number(e.objective)}, {"seconds", e.seconds}};
    for (double v : e.per_seed)
      x["per_seed"].push_back(number(v));
    if (!e.failure.empty())
      x["failure"] = e.failure;
    j["evaluations"].push_back(x);
  }
  j["best"] = r.best;
  j["varied"] = r.varied;
  json test{{"verdict", r.verdict}};
  const auto numbers = [&](const std::vector<double> &v) {
    json a = json::array();
    for (double x : v)
      a.push_back(number(x));
    return a;
  };
  test["objective_given"] = numbers(r.test_objective_given);
  test["objective_tuned"] = numbers(r.test_objective_tuned);
  test["rmse_3d_given"] = numbers(r.test_rmse_given);
  test["rmse_3d_tuned"] = numbers(r.test_rmse_tuned);
  if (r.objective_test) { // the verdict's: on the objective, seed by seed
    const auto &s = *r.objective_test;
    test["objective_test"] = {{"test", "sign test, two-sided, exact"},
                              {"seeds", s.pairs},
                              {"lower", s.lower},
                              {"higher", s.higher},
                              {"p_value", s.p_value}};
  }
  if (r.seed_test) { // beside it: the RMSE at the first term's horizon
    const auto &s = *r.seed_test;
    test["rmse_seed_test"] = {{"seeds", s.seeds},
                              {"rmse_ratio", s.rmse_ratio},
                              {"ratio_interval_95", {s.ratio_lower, s.ratio_upper}},
                              {"t_p_value", s.t_p_value},
                              {"wilcoxon_p_value", s.wilcoxon_p_value}};
  }
  j["test"] = test;
  return j.dump(2) + "\n";
}

void write_tune_outputs(const TuneReport &report, const TuneSettings &settings,
                        const std::filesystem::path &directory) {
  std::filesystem::create_directories(directory);
  sim::AtomicOutputFile yaml(directory / "tuned.yaml"), json(directory / "tune.json");
  yaml.stream() << tuned_yaml(report, settings);
  json.stream() << tune_json(report, settings);
  yaml.commit();
  json.commit();
}

std::string tune_report_text(const TuneReport &report) {
  std::string out = fmt::format("{}: {} on {} ({} evaluations in {:.1f} s, stopped by {})\n",
                                report.scenario, report.given.display_name(), report.objective,
                                report.evaluations.size(), report.seconds, report.stop_reason);
  for (const auto &p : report.parameters)
    out += fmt::format("  {:<22} {:>12.6g} -> {:<12.6g} searched [{:.4g}, {:.4g}]{}\n", p.key,
                       p.start, p.tuned, p.lo, p.hi, p.log_scale ? " (log)" : "");
  out += fmt::format(
      "  test ({}): objective {:.6g} given, {:.6g} tuned; tuned against given: {}\n",
      report.recorded ? "the rest of the track" : fmt::format("{} seeds", report.test_seeds.size()),
      mean(report.test_objective_given), mean(report.test_objective_tuned), report.verdict);
  return out;
}

} // namespace chaostrack::scenarios
