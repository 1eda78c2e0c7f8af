#include "chaostrack/scenarios/experiments/comparison_experiment.hpp"
#include "chaostrack/scenarios/run/tuning.hpp"

#include "chaostrack/scenarios/file/yaml_reader.hpp"
#include "chaostrack/scenarios/run/runner.hpp"
#include "chaostrack/sim/sensor.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaostrack::scenarios {
namespace {

PaperValues read_paper(const detail::YamlReader &r, const YAML::Node &node,
                       const std::vector<std::string> &axes) {
  std::set<std::string> keys = {"name", "max_3d", "step_ms", "fraction_above"};
  keys.insert(axes.begin(), axes.end());
  r.expect_map(node, "a paper entry", keys);
  PaperValues p;
  p.name = r.text(node, "name", "");
  p.max_3d = r.optional_number(node, "max_3d");
  p.step_ms = r.optional_number(node, "step_ms");
  p.fraction_above = r.optional_number(node, "fraction_above");
  for (const auto &axis : axes)
    if (const auto a = node[axis]) {
      r.expect_map(a, "the paper's values of axis " + axis, {"mse", "rmse", "mape", "r2"});
      p.axes[axis] = {r.optional_number(a, "mse"), r.optional_number(a, "rmse"),
                      r.optional_number(a, "mape"), r.optional_number(a, "r2")};
    }
  return p;
}

std::vector<std::string> axis_names(const Scenario &s) {
  if (scenario_axes(s) == 1)
    return {std::get<LorenzSource>(s.source).observe};
  return {"x", "y", "z"};
}

Spread spread(const std::vector<double> &v) {
  if (v.empty())
    return {std::nan(""), std::nan(""), std::nan(""), std::nan("")};
  Spread s;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  if (s.min == s.max) { // identical runs: exactly that value, no spread
    s.mean = s.min;
    return s;
  }
  double sum = 0;
  for (double x : v)
    sum += x;
  s.mean = sum / static_cast<double>(v.size());
  double ss = 0;
  for (double x : v)
    ss += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
  return s;
}

// The figures a comparison shows: on the common samples where the run has
// them (two or more predictors), else the predictor's own.
const metrics::PredictionMetrics &common_metrics(const HorizonRun &h) {
  return h.on_common ? *h.on_common : h.against_truth;
}

} // namespace

ComparisonExperiment load_comparison_experiment(const std::filesystem::path &path) {
  const std::string file = path.string();
  const detail::YamlReader r(file);
  const YAML::Node root = detail::load_yaml_map(r, path, "experiment");
  r.expect_map(root, "the experiment",
               {"experiment", "name", "description", "scenario", "runs", "seed", "vary",
                "variation", "predictors", "paper", "expect"});
  if (r.text(root, "experiment", "") != "comparison")
    r.fail(root, "this file is not a comparison experiment (experiment: comparison)");
  ComparisonExperiment e;
  e.name = r.text(root, "name", path.stem().string());
  e.description = r.text(root, "description", "");
  if (!root["scenario"])
    r.fail(root, "the experiment needs a scenario (a path relative to this file)");
  e.scenario_file = path.parent_path() / r.text(root["scenario"], "scenario");
  try {
    e.scenario = load_scenario(e.scenario_file);
  } catch (const ScenarioError &err) {
    r.fail(root["scenario"], fmt::format("in the scenario: {}", err.what()));
  }
  e.runs = r.whole(root, "runs", e.runs, 1, 100000);
  e.vary = r.choice(root, "vary", e.vary, {"predictors", "all"});
  e.variation = read_variation(r, root["variation"]);
  if (root["variation"] && e.vary != "all")
    r.fail(root["variation"], "variation spreads the flights of vary: all; this file has vary: "
                              "predictors (one flight)");
  if (e.vary == "all" && what_varies(e.scenario, e.variation).empty())
    r.fail(root["vary"], "vary: all varies no flight of this source with these spreads (all 0): "
                         "give a spread in variation, or vary: predictors");
  if (const auto seed = r.optional_seed(root, "seed"))
    e.seed = *seed;
  const int axes = scenario_axes(e.scenario);
  if (const auto list = root["predictors"]) {
    r.expect_sequence(list, "predictors");
    e.scenario.predictors.clear();
    for (const auto &item : list)
      e.scenario.predictors.push_back(detail::read_predictor(r, item, axes, path.parent_path()));
    if (e.scenario.predictors.empty())
      r.fail(list, "predictors is empty");
  }
  std::set<std::string> labels;
  for (std::size_t i = 0; i < e.scenario.predictors.size(); ++i) {
    const std::string name = e.scenario.predictors[i].display_name();
    if (!labels.insert(name).second)
      r.fail(root["predictors"] ? root["predictors"][i] : root["scenario"],
             fmt::format("two predictors are called '{}': give them labels", name));
  }
  if (const auto paper = root["paper"]) {
    if (!paper.IsMap())
      r.fail(paper, "paper maps predictor labels to the paper's values");
    for (const auto &kv : paper) {
      const std::string label = kv.first.Scalar();
      if (!labels.count(label))
        r.fail(kv.first, fmt::format("paper values for '{}', which is not a predictor here{}",
                                     label, predictor::did_you_mean(label, labels)));
      e.paper[label] = read_paper(r, kv.second, axis_names(e.scenario));
    }
  }
  detail::ExpectationTargets targets{
      ExpectationContext::comparison, e.scenario.predictors, axis_names(e.scenario), {}, {}};
  if (e.scenario.metrics.horizons_s.empty())
    targets.horizons = e.scenario.metrics.horizons;
  e.expect = detail::read_expectations(r, root["expect"], targets);
  e.scenario.expect.clear(); // the scenario's own are of one run, not of the means
  return e;
}

namespace {

// Each row against the best at every horizon: the loss differential of
// squared 3-D errors at the samples both score (HorizonRun::first_scored on,
// truth valid),
// one segment per run; Newey-West lags by the per-run length and the horizon.
void add_diebold_mariano(ComparisonReport &report, const std::vector<RunResult> &results) {
  if (report.rows.empty())
    return;
  for (std::size_t i = 0; i < report.rows[0].horizons.size(); ++i) {
    std::optional<std::size_t> best;
    for (std::size_t p = 0; p < report.rows.size(); ++p)
      if (report.rows[p].horizons[i].rmse_3d.mean == report.rows[p].horizons[i].rmse_3d.mean &&
          (!best ||
           report.rows[p].horizons[i].rmse_3d.mean < report.rows[*best].horizons[i].rmse_3d.mean))
        best = p;
    if (!best)
      continue;
    for (std::size_t p = 0; p < report.rows.size(); ++p) {
      HorizonSpread &h = report.rows[p].horizons[i];
      h.best = report.rows[*best].name;
      if (p == *best)
        continue;
      std::vector<double> mine, theirs; // per run: the seed-level replications
      for (const auto &result : results) {
        const auto &a = *result.predictors[p].horizons[i].on_common,
                   &b = *result.predictors[*best].horizons[i].on_common;
        if (a.scored > 0 && b.scored > 0 && a.rmse_3d > 0 && b.rmse_3d > 0) {
          mine.push_back(a.rmse_3d);
          theirs.push_back(b.rmse_3d);
        }
      }
      h.across_runs = metrics::seed_test(mine, theirs, results[0].seed);
      if (!h.across_runs)
        h.verdict = fmt::format("too few seeds to tell ({} < {})", mine.size(), metrics::kMinSeeds);
      std::vector<std::vector<double>> segments;
      std::size_t longest = 0;
      for (const auto &result : results) {
        auto d = squared_error_differential(result.predictors[p].horizons[i],
                                            result.predictors[*best].horizons[i], result.series,
                                            result.common[i]);
        longest = std::max(longest, d.size());
        segments.push_back(std::move(d));
      }
      h.vs_best = metrics::diebold_mariano(segments, metrics::newey_west_lags(longest, h.horizon),
                                           h.horizon);
    }
  }
  // Holm over the report's table: every predictor and horizon against its best.
  std::vector<HorizonSpread *> tested;
  std::vector<double> p;
  for (auto &row : report.rows)
    for (auto &h : row.horizons)
      if (h.across_runs) {
        tested.push_back(&h);
        p.push_back(h.across_runs->t_p_value);
      }
  const auto adjusted = metrics::holm_adjust(p);
  for (std::size_t k = 0; k < tested.size(); ++k) {
    tested[k]->across_runs->holm_p_value = adjusted[k];
    tested[k]->verdict = metrics::seed_verdict(*tested[k]->across_runs);
  }
}

// Each run's NEES per sample at predictor p's horizon i (from its
// first_scored), averaged over the runs at each sample.
metrics::MonteCarloNees monte_carlo_anees(const std::vector<RunResult> &results, std::size_t p,
                                          std::size_t i) {
  std::vector<std::vector<double>> nees;
  for (const auto &r : results) {
    const auto &h = r.predictors[p].horizons[i];
    nees.push_back(metrics::nees_per_sample(h.prediction, h.predicted, h.covariance, own_regions(h),
                                            r.series.truth, r.series.truth_valid, h.first_scored));
  }
  return metrics::monte_carlo_nees(nees, static_cast<int>(results[0].series.axes.size()));
}

} // namespace

ComparisonReport run_comparison_experiment(const ComparisonExperiment &e, int jobs) {
  if (e.runs < 1)
    throw std::invalid_argument(fmt::format("runs must be >= 1, got {}", e.runs));
  if (jobs < 0)
    throw std::invalid_argument(fmt::format("jobs must be >= 0, got {}", jobs));
  std::vector<RunResult> results(e.runs);
  const auto run = [&](int k) {
    Scenario s = e.scenario;
    const auto keys = predictor::seed_keys(predictor::display_names(s.predictors));
    for (std::size_t i = 0; i < s.predictors.size(); ++i) {
      auto &p = s.predictors[i];
      if (predictor::predictor_registry().at(p.type).seeded() && !p.parameters.has("seed"))
        p.parameters.set("seed", static_cast<double>(predictor::predictor_seed(
                                     e.seed, keys[i], static_cast<std::uint64_t>(k))));
    }
    s.outputs = {false, false, false, false};
    RunOptions options;
    if (e.vary == "all") { // run k's noise seeds, derived as a sweep's are, and its flight
      options.seed = sim::derive_seed(e.seed, static_cast<std::uint64_t>(k));
      s = vary_flight(s, e.variation, *options.seed);
    }
    results[k] = run_scenario(s, options);
  };
  tbb::task_arena arena(jobs == 0 ? tbb::task_arena::automatic : jobs);
  arena.execute([&] { tbb::parallel_for(0, e.runs, run); });
  for (int k = 0; k < e.runs; ++k) // a mean over runs that scored nothing is no verdict
    for (const auto &why : results[k].unscored())
      throw std::runtime_error(fmt::format("{}: run {}: {}", e.name, k + 1, why));

  ComparisonReport report;
  report.name = e.name;
  report.description = e.description;
  report.runs = e.runs;
  report.threshold = e.scenario.metrics.options.threshold;
  report.t = results[0].series.t;
  for (const auto &p : e.scenario.predictors)
    if (const auto &t = p.tune)
      report.tuned.push_back(fmt::format("{}: {} tuned for {} on seeds {} before each run",
                                         p.display_name(), fmt::join(t->params, ", "), t->objective,
                                         seed_list_text(t->train_seeds)));
  const auto axes = results[0].series.axes;
  for (std::size_t p = 0; p < results[0].predictors.size(); ++p) {
    ComparisonRow row;
    row.name = results[0].predictors[p].name;
    row.type = results[0].predictors[p].type;
    row.axes = axes;
    const std::size_t A = axes.size();
    std::vector<std::vector<double>> mse(A), rmse(A), mae(A), mape(A), r2(A);
    std::vector<double> rmse3, max3, above, step;
    for (const auto &result : results) {
      const auto &m = common_metrics(result.predictors[p].next());
      step.push_back(result.predictors[p].step_time.mean);
      if (m.scored == 0) // a metric of nothing is no value, not a perfect 0
        continue;
      for (std::size_t a = 0; a < A; ++a) {
        mse[a].push_back(m.axes[a].mse);
        rmse[a].push_back(m.axes[a].rmse);
        mae[a].push_back(m.axes[a].mae);
        if (m.axes[a].mape)
          mape[a].push_back(*m.axes[a].mape);
        if (m.axes[a].r2)
          r2[a].push_back(*m.axes[a].r2);
      }
      rmse3.push_back(m.rmse_3d);
      max3.push_back(m.max_error_3d);
      above.push_back(m.fraction_above);
    }
    for (std::size_t a = 0; a < A; ++a) {
      row.mse.push_back(spread(mse[a]));
      row.rmse.push_back(spread(rmse[a]));
      row.mae.push_back(spread(mae[a]));
      row.mape.push_back(spread(mape[a]));
      row.r2.push_back(spread(r2[a]));
    }
    row.rmse_3d = spread(rmse3);
    row.max_3d = spread(max3);
    row.fraction_above = spread(above);
    row.step_us = spread(step);
    for (std::size_t i = 0; i < results[0].predictors[p].horizons.size(); ++i) {
      HorizonSpread h;
      h.horizon = results[0].predictors[p].horizons[i].horizon;
      std::vector<double> r3, m3, nees, coverage;
      int inside = 0;
      for (const auto &result : results) {
        const auto &hr = result.predictors[p].horizons[i];
        const auto &m = common_metrics(hr);
        h.rmse_3d_runs.push_back(m.scored > 0 ? m.rmse_3d : 0.0);
        if (m.scored > 0) {
          r3.push_back(m.rmse_3d);
          m3.push_back(m.max_error_3d);
        }
        const double runs = static_cast<double>(results.size());
        h.scored += static_cast<double>(hr.against_truth.scored) / runs;
        h.common += static_cast<double>(result.common_count(i)) / runs;
        h.any += static_cast<double>(result.any_count(i)) / runs;
        if (hr.consistency && hr.consistency->scored > 0) {
          nees.push_back(hr.consistency->nees);
          coverage.push_back(hr.regions.coverage_95());
          inside += hr.consistency->nees >= hr.consistency->nees_lower &&
                    hr.consistency->nees <= hr.consistency->nees_upper;
        }
      }
      h.rmse_3d = spread(r3);
      h.max_3d = spread(m3);
      if (!nees.empty()) {
        h.nees = spread(nees);
        h.coverage_95 = spread(coverage);
        h.nees_inside_runs = static_cast<double>(inside) / static_cast<double>(nees.size());
      }
      if (nees.size() == results.size()) // every run states a covariance here
        h.anees = monte_carlo_anees(results, p, i);
      row.horizons.push_back(h);
    }
    row.scored = row.horizons.front().scored;
    row.common = row.horizons.front().common;
    row.any = row.horizons.front().any;
    if (const auto it = e.paper.find(row.name); it != e.paper.end())
      row.paper = it->second;
    report.rows.push_back(std::move(row));
  }
  add_diebold_mariano(report, results);
  report.varied = e.vary == "all" ? varied_in_words(e.scenario, e.variation, true)
                                  : "the runs vary the predictors' seeds only: one flight, one "
                                    "noise draw";
  for (const auto &result : results) {
    const auto &truth = result.series.truth;
    const Eigen::Index n = truth.rows(), step = std::max<Eigen::Index>(1, n / 2000);
    std::vector<std::pair<double, double>> xy;
    if (truth.cols() >= 2)
      for (Eigen::Index k = 0; k < n; k += step)
        if (result.series.truth_valid[static_cast<std::size_t>(k)])
          xy.emplace_back(truth(k, 0), truth(k, 1));
    report.truths.push_back(std::move(xy));
  }
  for (int k = 0; k < e.runs; ++k)
    for (const auto &p : results[k].predictors)
      for (std::size_t i = 0; i < p.horizons.size(); ++i) {
        const auto &h = p.horizons[i];
        const auto &m = common_metrics(h);
        ComparisonReport::RunRow row;
        row.run = k + 1;
        row.predictor = p.name;
        row.horizon = h.horizon;
        row.seed = results[k].seed;
        if (p.parameters.has("seed"))
          row.predictor_seed = p.parameters.number("seed", 0);
        row.scored = h.against_truth.scored;
        row.common =
            results[k].common.empty() ? h.against_truth.scored : results[k].common_count(i);
        row.any =
            results[k].scored_by_any.empty() ? h.against_truth.scored : results[k].any_count(i);
        row.rmse_3d = m.scored > 0 ? m.rmse_3d : std::nan("");
        row.max_3d = m.scored > 0 ? m.max_error_3d : std::nan("");
        row.own_rmse_3d = h.against_truth.scored > 0 ? h.against_truth.rmse_3d : std::nan("");
        if (h.regions.scored > 0)
          row.coverage_95 = h.regions.coverage_95();
        report.per_run.push_back(std::move(row));
      }
  return report;
}

} // namespace chaostrack::scenarios
