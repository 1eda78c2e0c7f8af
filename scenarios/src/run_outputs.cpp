#include "chaostrack/scenarios/run_outputs.hpp"

#include "chaostrack/sim/csv_output.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <nlohmann/json.hpp>

#include <ostream>

namespace chaostrack::scenarios {
namespace {

using nlohmann::json;

json optional_number(const std::optional<double> &v) { return v ? json(*v) : json(nullptr); }

json metrics_object(const metrics::PredictionMetrics &m, const std::vector<std::string> &axes,
                    double threshold) {
  json j;
  j["scored"] = m.scored;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    const auto &am = m.axes[a];
    j["axes"][axes[a]] = {{"mse", am.mse},
                          {"rmse", am.rmse},
                          {"mae", am.mae},
                          {"mape", optional_number(am.mape)},
                          {"r2", optional_number(am.r2)},
                          {"block_mae", m.block_mae_axis[a]}};
  }
  j["rmse_3d"] = m.rmse_3d;
  j["max_error_3d"] = m.max_error_3d;
  j["threshold"] = threshold;
  j["fraction_above_threshold"] = m.fraction_above;
  j["block_mae_3d"] = m.block_mae_3d;
  return j;
}

json parameters_object(const predictor::Parameters &p) {
  json j = json::object();
  for (const auto &[key, value] : p.values())
    std::visit([&, k = key](const auto &v) { j[k] = v; }, value);
  return j;
}

std::string cell(const std::optional<double> &v) { return v ? fmt::format("{}", *v) : ""; }

} // namespace

json metrics_json(const Scenario &sc, const RunResult &r) {
  json j;
  j["schema"] = "chaostrack.metrics/1";
  j["scenario"] = r.scenario;
  j["description"] = sc.description;
  j["seed"] = r.seed;
  j["samples"] = r.series.size();
  j["axes"] = r.series.axes;
  j["warmup"] = sc.metrics.options.warmup;
  j["block"] = sc.metrics.options.block;
  j["predictors"] = json::array();
  for (const auto &p : r.predictors) {
    json e;
    e["name"] = p.name;
    e["type"] = p.type;
    e["parameters"] = parameters_object(p.parameters);
    e["counters"] = p.counters;
    e["predicted"] = std::count(p.predicted.begin(), p.predicted.end(), true);
    e["against_truth"] =
        metrics_object(p.against_truth, r.series.axes, sc.metrics.options.threshold);
    if (p.against_measurements)
      e["against_measurements"] =
          metrics_object(*p.against_measurements, r.series.axes, sc.metrics.options.threshold);
    // Flat copies of the headline numbers (against the truth).
    for (std::size_t a = 0; a < r.series.axes.size(); ++a) {
      const auto &am = p.against_truth.axes[a];
      e["axes"][r.series.axes[a]] = {{"mse", am.mse},
                                     {"rmse", am.rmse},
                                     {"mape", optional_number(am.mape)},
                                     {"r2", optional_number(am.r2)}};
    }
    e["rmse_3d"] = p.against_truth.rmse_3d;
    e["max_error_3d"] = p.against_truth.max_error_3d;
    e["step_time_us"] = {{"median", p.step_time.median},
                         {"p95", p.step_time.p95},
                         {"mean", p.step_time.mean},
                         {"max", p.step_time.max}};
    j["predictors"].push_back(e);
  }
  return j;
}

void write_run_outputs(const Scenario &sc, const RunResult &r, const std::filesystem::path &dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("cannot create output directory '{}': {}", dir.string(), ec.message()));
  const auto &axes = r.series.axes;
  {
    sim::AtomicOutputFile f(dir / "metrics.json");
    f.stream() << metrics_json(sc, r).dump(2) << '\n';
    f.commit();
  }
  {
    sim::AtomicOutputFile f(dir / "scenario.resolved.yaml");
    f.stream() << "# " << r.scenario
               << " as run: every default and seed written out; `chaostrack run` on this file "
                  "repeats the run.\n"
               << save_scenario(r.resolved) << '\n';
    f.commit();
  }
  if (sc.outputs.metrics_csv) {
    sim::AtomicOutputFile f(dir / "metrics.csv");
    auto &out = f.stream();
    out << "scenario,predictor,type,scored";
    for (const auto &a : axes)
      fmt::print(out, ",mse_{0},rmse_{0},mape_{0},r2_{0}", a);
    out << ",rmse_3d,max_error_3d,fraction_above_threshold,step_us_median,step_us_p95\n";
    for (const auto &p : r.predictors) {
      const auto &m = p.against_truth;
      fmt::print(out, "{},{},{},{}", r.scenario, p.name, p.type, m.scored);
      for (const auto &am : m.axes)
        fmt::print(out, ",{},{},{},{}", am.mse, am.rmse, cell(am.mape), cell(am.r2));
      fmt::print(out, ",{},{},{},{},{}\n", m.rmse_3d, m.max_error_3d, m.fraction_above,
                 p.step_time.median, p.step_time.p95);
    }
    f.commit();
  }
  if (sc.outputs.trajectory_csv) {
    sim::AtomicOutputFile f(dir / "trajectory.csv");
    auto &out = f.stream();
    out << 't';
    for (const auto &a : axes)
      out << ",truth_" << a;
    out << ",truth_valid";
    for (const auto &a : axes)
      out << ",meas_" << a;
    out << ",meas_valid";
    for (std::size_t p = 0; p < r.predictors.size(); ++p)
      for (const auto &a : axes)
        fmt::print(out, ",pred{}_{}", p, a);
    out << '\n';
    const auto &s = r.series;
    for (std::size_t k = 0; k < s.size(); ++k) {
      fmt::print(out, "{}", s.t[k]);
      for (std::size_t a = 0; a < axes.size(); ++a)
        s.truth_valid[k] ? fmt::print(out, ",{}", s.truth(k, a)) : fmt::print(out, ",");
      fmt::print(out, ",{}", s.truth_valid[k] ? 1 : 0);
      for (std::size_t a = 0; a < axes.size(); ++a)
        s.measured_valid[k] ? fmt::print(out, ",{}", s.measured(k, a)) : fmt::print(out, ",");
      fmt::print(out, ",{}", s.measured_valid[k] ? 1 : 0);
      for (const auto &p : r.predictors)
        for (std::size_t a = 0; a < axes.size(); ++a)
          p.predicted[k] ? fmt::print(out, ",{}", p.prediction(k, a)) : fmt::print(out, ",");
      out << '\n';
    }
    f.commit();
    // Which prediction columns belong to which predictor.
    sim::AtomicOutputFile legend(dir / "trajectory_columns.csv");
    legend.stream() << "column_prefix,predictor,type\n";
    for (std::size_t p = 0; p < r.predictors.size(); ++p)
      fmt::print(legend.stream(), "pred{},{},{}\n", p, r.predictors[p].name, r.predictors[p].type);
    legend.commit();
  }
}

void print_table(std::ostream &out, const RunResult &r) {
  fmt::print(out, "{} (seed {}, {} samples)\n", r.scenario, r.seed, r.series.size());
  std::string header = fmt::format("  {:<22}", "predictor");
  for (const auto &a : r.series.axes)
    header += fmt::format(" {:>10}", "rmse_" + a);
  header += fmt::format(" {:>10} {:>10} {:>9} {:>9}", "rmse_3d", "max_3d", "step_us", "p95_us");
  fmt::print(out, "{}\n", header);
  for (const auto &p : r.predictors) {
    std::string row = fmt::format("  {:<22}", p.name.substr(0, 22));
    for (const auto &am : p.against_truth.axes)
      row += fmt::format(" {:>10.4g}", am.rmse);
    row += fmt::format(" {:>10.4g} {:>10.4g} {:>9.3g} {:>9.3g}", p.against_truth.rmse_3d,
                       p.against_truth.max_error_3d, p.step_time.median, p.step_time.p95);
    fmt::print(out, "{}\n", row);
  }
}

} // namespace chaostrack::scenarios
