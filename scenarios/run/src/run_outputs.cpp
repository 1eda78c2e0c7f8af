#include "chaostrack/scenarios/run/run_outputs.hpp"

#include "chaostrack/sim/csv_output.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <type_traits>

namespace chaostrack::scenarios {
namespace {

using nlohmann::json;

json optional_number(const std::optional<double> &v) { return v ? json(*v) : json(nullptr); }

// A metric of no scored sample is null, never a perfect 0.
json scored_number(const metrics::PredictionMetrics &m, double v) {
  return m.scored ? json(v) : json(nullptr);
}
std::string scored_cell(const metrics::PredictionMetrics &m, double v) {
  return m.scored ? fmt::format("{}", v) : "";
}
std::string scored_column(const metrics::PredictionMetrics &m, double v, int width) {
  return m.scored ? fmt::format(" {:>{}.4g}", v, width) : fmt::format(" {:>{}}", "-", width);
}

json axis_object(const metrics::PredictionMetrics &m, const metrics::AxisMetrics &am) {
  return {{"mse", scored_number(m, am.mse)},
          {"rmse", scored_number(m, am.rmse)},
          {"mae", scored_number(m, am.mae)},
          {"mape", optional_number(am.mape)},
          {"r2", optional_number(am.r2)}};
}

json metrics_object(const metrics::PredictionMetrics &m, const std::vector<std::string> &axes,
                    double threshold) {
  json j;
  j["scored"] = m.scored;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    j["axes"][axes[a]] = axis_object(m, m.axes[a]);
    j["axes"][axes[a]]["block_mae"] = m.block_mae_axis[a];
  }
  j["rmse_3d"] = scored_number(m, m.rmse_3d);
  j["max_error_3d"] = scored_number(m, m.max_error_3d);
  j["threshold"] = threshold;
  j["fraction_above_threshold"] = scored_number(m, m.fraction_above);
  j["block_mae_3d"] = m.block_mae_3d;
  return j;
}

std::string cell(const std::optional<double> &v) { return v ? fmt::format("{}", *v) : ""; }

json gaussian_object(const std::optional<metrics::ConsistencyMetrics> &c,
                     const std::string &against, bool own) {
  if (!c)
    return nullptr;
  json j;
  j["against"] = against;
  j["scored"] = c->scored;
  j["singular"] = c->singular;
  const bool any = c->scored > 0;
  if (own) { // a mean NEES only of a predictor's own Gaussian
    j["nees"] = any ? json(c->nees) : json(nullptr);
    j["autocorrelation_time"] = any ? json(c->autocorrelation_time) : json(nullptr);
    j["effective_samples"] = any ? json(c->effective_samples) : json(nullptr);
    j["nees_interval_95"] = any ? json({c->nees_lower, c->nees_upper}) : json(nullptr);
    j["nees_inside_interval"] =
        any ? json(c->nees >= c->nees_lower && c->nees <= c->nees_upper) : json(nullptr);
    j["log_density"] = any ? json(c->log_density) : json(nullptr);
    j["block_nees"] = c->block_nees;
  }
  j["coverage_95"] = any ? json(c->coverage_95) : json(nullptr);
  j["sharpness_95"] = any ? json(c->sharpness_95) : json(nullptr);
  j["interval_score"] = any ? json(c->interval_score) : json(nullptr);
  return j;
}

// A horizon's regions: every region together (coverage, sharpness, score,
// the shares each source rests on, flags), the own Gaussian's NEES, and each
// part apart. Null if the predictor stated and calibrated none.
json consistency_object(const HorizonRun &h) {
  if (h.covariance.size() == 0)
    return nullptr;
  const auto &g = h.regions;
  const auto of = [&](std::size_t n) { return g.of ? double(n) / double(g.of) : 0.0; };
  json j;
  j["scored"] = g.scored;
  j["rests_on"] = g.rests_on();
  j["shares"] = {{"own", of(g.own)},
                 {"calibrated", of(g.calibrated)},
                 {"corrected", of(g.corrected)},
                 {"whole_space", of(g.whole_space)}};
  j["coverage_95"] = g.scored ? json(g.coverage_95()) : json(nullptr);
  j["sharpness_95"] = g.finite ? json(g.sharpness_95) : json(nullptr);
  j["interval_score"] = g.finite ? json(g.interval_score) : json(nullptr);
  j["whole_space_share"] = g.with_region() ? json(g.whole_space_share()) : json(nullptr);
  j["flags"] = json::array();
  if (g.few())
    j["flags"].push_back("rests on under half of the scored samples");
  if (g.uninformative())
    j["flags"].push_back("uninformative: the whole space in more than 1 % of its predictions");
  const bool own = h.consistency && h.consistency->scored > 0;
  if (own && g.of > 0 && 2 * g.own < g.of)
    j["flags"].push_back("the NEES rests on under half of the scored samples (its own "
                         "covariance's rows)");
  j["nees"] = own ? json(h.consistency->nees) : json(nullptr);
  j["nees_interval_95"] =
      own ? json({h.consistency->nees_lower, h.consistency->nees_upper}) : json(nullptr);
  j["log_density"] = own ? json(h.consistency->log_density) : json(nullptr);
  j["own"] = gaussian_object(h.consistency, h.consistency_against, true);
  j["calibrated"] =
      gaussian_object(h.calibrated_consistency, "the measurement (calibrated region)", false);
  return j;
}

double interval_of(const Series &s) { return s.size() > 1 ? s.t[1] - s.t[0] : 0.0; }

std::string sd_cell(const HorizonRun &h, std::size_t k, std::size_t a, std::size_t d) {
  return h.covariance_valid[k] ? fmt::format("{}", std::sqrt(h.covariance(k, a * d + a))) : "";
}

} // namespace

json parameters_object(const predictor::Parameters &p) {
  json j = json::object();
  for (const auto &[key, value] : p.values())
    std::visit(
        [&, k = key](const auto &v) {
          if constexpr (std::is_same_v<std::decay_t<decltype(v)>, predictor::ParameterList>) {
            j[k] = json::array();
            for (const auto &member : v)
              j[k].push_back(parameters_object(member));
          } else {
            j[k] = v;
          }
        },
        value);
  return j;
}

json metrics_json(const Scenario &sc, const RunResult &r, const json &expectations) {
  json j;
  j["schema"] = "chaostrack.metrics/2";
  j["scenario"] = r.scenario;
  j["description"] = sc.description;
  j["seed"] = r.seed;
  j["python_files"] = r.resolved.python_files; // where its Python types came from
  j["samples"] = r.series.size();
  j["warnings"] = sc.warnings;
  for (const auto &w : r.series.warnings)
    j["warnings"].push_back(w);
  if (!r.series.waypoints.empty()) {
    j["waypoints"] = json::array();
    for (const auto &w : r.series.waypoints) {
      json e{{"maneuver", w.maneuver},
             {"number", w.number},
             {"position", {w.position.x(), w.position.y(), w.position.z()}},
             {"reached", w.reached},
             {"t", w.t},
             {"closest_m", w.distance}};
      if (w.time_error)
        e["time_error_s"] = *w.time_error;
      j["waypoints"].push_back(e);
    }
  }
  j["axes"] = r.series.axes;
  j["warmup"] = sc.metrics.options.warmup;
  j["block"] = sc.metrics.options.block;
  j["interval_s"] = interval_of(r.series);
  j["horizons"] = r.horizons;
  j["scoring"] = kScoringRule;
  j["predictors"] = json::array();
  const double threshold = sc.metrics.options.threshold;
  for (const auto &p : r.predictors) {
    json e;
    e["name"] = p.name;
    e["type"] = p.type;
    e["parameters"] = parameters_object(p.parameters);
    // Tuned before the run (`tune:`): on what, and from which values.
    e["tuned"] = p.tuned.empty() ? json(nullptr) : json::parse(p.tuned);
    // Where a horizon's region is the calibrated one, these settings made it.
    const auto &c = p.calibrate;
    e["calibrate"] = {{"mode", c.mode == predictor::CalibrationSpec::Mode::always  ? "always"
                               : c.mode == predictor::CalibrationSpec::Mode::never ? "never"
                                                                                   : "automatic"},
                      {"coverage", c.coverage},
                      {"window", c.window},
                      {"method", c.method},
                      {"gamma", c.gamma}};
    e["unused_parameters"] = json::object(); // each with why: the run overrode it
    for (const auto &[key, why] : p.unused)
      e["unused_parameters"][key] = why;
    e["counters"] = p.counters;
    if (p.has_components()) // their weights over time: weights.csv
      e["components"] = p.component_labels;
    const auto &next = p.next();
    e["predicted"] = std::count(next.predicted.begin(), next.predicted.end(), true);
    if (!p.unscored.empty())
      e["unscored"] = p.unscored; // why it scored nothing: the run failed
    e["against_truth"] = metrics_object(next.against_truth, r.series.axes, threshold);
    if (next.against_measurements)
      e["against_measurements"] =
          metrics_object(*next.against_measurements, r.series.axes, threshold);
    e["consistency"] = consistency_object(next);
    e["horizons"] = json::array();
    for (const auto &h : p.horizons) {
      json eh;
      eh["horizon"] = h.horizon;
      eh["seconds"] = h.horizon * interval_of(r.series);
      eh["predicted"] = std::count(h.predicted.begin(), h.predicted.end(), true);
      eh["first_scored"] = h.first_scored; // the first sample this horizon scores
      eh["against_truth"] = metrics_object(h.against_truth, r.series.axes, threshold);
      if (h.on_common) // on the samples every predictor scored at this horizon
        eh["on_common"] = metrics_object(*h.on_common, r.series.axes, threshold);
      if (h.against_measurements)
        eh["against_measurements"] =
            metrics_object(*h.against_measurements, r.series.axes, threshold);
      eh["consistency"] = consistency_object(h);
      e["horizons"].push_back(eh);
    }
    // Flat copies of the headline numbers (the next sample, against the truth).
    const auto &truth = next.against_truth;
    for (std::size_t a = 0; a < r.series.axes.size(); ++a)
      e["axes"][r.series.axes[a]] = axis_object(truth, truth.axes[a]);
    e["scored"] = truth.scored;
    e["rmse_3d"] = scored_number(truth, truth.rmse_3d);
    e["max_error_3d"] = scored_number(truth, truth.max_error_3d);
    e["step_time_us"] = {{"median", p.step_time.median},
                         {"p95", p.step_time.p95},
                         {"mean", p.step_time.mean},
                         {"max", p.step_time.max}};
    e["forecast_time_us"] = {{"median", p.forecast_time.median},
                             {"p95", p.forecast_time.p95},
                             {"mean", p.forecast_time.mean},
                             {"max", p.forecast_time.max}};
    j["predictors"].push_back(e);
  }
  j["expectations"] = expectations;
  return j;
}

std::string csv_field(const std::string &text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos)
    return text;
  std::string quoted = "\"";
  for (char c : text)
    quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + '"';
}

namespace {

// weights.csv, long form: one row per sample, predictor and component.
void write_component_weights(const RunResult &r, const std::filesystem::path &path) {
  sim::AtomicOutputFile f(path);
  auto &out = f.stream();
  out << "t,predictor_index,predictor,component,weight\n";
  for (std::size_t k = 0; k < r.series.size(); ++k)
    for (std::size_t p = 0; p < r.predictors.size(); ++p) {
      const auto &run = r.predictors[p];
      if (!run.has_components() || !run.component_weights_valid[k])
        continue;
      for (std::size_t c = 0; c < run.component_labels.size(); ++c)
        fmt::print(
            out, "{},{},{},{},{}\n", r.series.t[k], p, csv_field(run.name),
            csv_field(run.component_labels[c]),
            run.component_weights(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(c)));
    }
  f.commit();
}

} // namespace

void write_run_header(const std::filesystem::path &dir, const json &metrics,
                      const std::string &name, const Scenario &resolved) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("cannot create output directory '{}': {}", dir.string(), ec.message()));
  {
    sim::AtomicOutputFile f(dir / "metrics.json");
    f.stream() << metrics.dump(2) << '\n';
    f.commit();
  }
  sim::AtomicOutputFile f(dir / "scenario.resolved.yaml");
  f.stream() << "# " << name
             << " as run: every default and seed written out; `chaostrack run` on this file "
                "repeats the run.\n"
             << save_scenario(resolved) << '\n';
  f.commit();
}

void write_run_outputs(const Scenario &sc, const RunResult &r, const json &expectations,
                       const std::filesystem::path &dir) {
  const auto &axes = r.series.axes;
  write_run_header(dir, metrics_json(sc, r, expectations), r.scenario, r.resolved);
  if (sc.outputs.metrics_csv) {
    sim::AtomicOutputFile f(dir / "metrics.csv");
    auto &out = f.stream();
    // Fixed columns whatever the axes (a Lorenz-X run leaves y and z empty),
    // so a suite's summary.csv has one header and every row its fields.
    const std::vector<std::string> columns = {"x", "y", "z"};
    out << "scenario,predictor,type,scored";
    for (const auto &a : columns)
      fmt::print(out, ",mse_{0},rmse_{0},mape_{0},r2_{0}", a);
    out << ",rmse_3d,max_error_3d,fraction_above_threshold,step_us_median,step_us_p95"
           ",horizon,horizon_s,nees,nees_lower,nees_upper,coverage_95,log_density"
           ",sharpness_95,interval_score,whole_space_share,region_rests_on\n";
    for (const auto &p : r.predictors)
      for (const auto &h : p.horizons) {
        const auto &m = h.against_truth;
        fmt::print(out, "{},{},{},{}", r.scenario, p.name, p.type, m.scored);
        for (const auto &column : columns) {
          const auto a = std::find(axes.begin(), axes.end(), column) - axes.begin();
          if (a == static_cast<long>(axes.size())) {
            out << ",,,,";
            continue;
          }
          const auto &am = m.axes[a];
          fmt::print(out, ",{},{},{},{}", scored_cell(m, am.mse), scored_cell(m, am.rmse),
                     cell(am.mape), cell(am.r2));
        }
        fmt::print(out, ",{},{},{},{},{},{},{}", scored_cell(m, m.rmse_3d),
                   scored_cell(m, m.max_error_3d), scored_cell(m, m.fraction_above),
                   p.step_time.median, p.step_time.p95, h.horizon,
                   h.horizon * interval_of(r.series));
        // NEES and log density of the own Gaussian; the rest of every region.
        const auto &c = h.consistency;
        const auto &g = h.regions;
        if (c && c->scored > 0)
          fmt::print(out, ",{},{},{}", c->nees, c->nees_lower, c->nees_upper);
        else
          out << ",,,";
        fmt::print(out, ",{},{}", g.scored ? fmt::format("{}", g.coverage_95()) : "",
                   c && c->scored > 0 ? fmt::format("{}", c->log_density) : "");
        if (g.with_region() > 0)
          fmt::print(out, ",{},{},{},{}\n", g.finite ? fmt::format("{}", g.sharpness_95) : "",
                     g.finite ? fmt::format("{}", g.interval_score) : "", g.whole_space_share(),
                     g.rests_on());
        else
          out << ",,,,\n";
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
    // Then, per predictor: its further horizons, and standard deviations where stated.
    const auto prefix = [](std::size_t p, const HorizonRun &h) {
      return h.horizon == 1 ? fmt::format("pred{}", p) : fmt::format("pred{}_h{}", p, h.horizon);
    };
    for (std::size_t p = 0; p < r.predictors.size(); ++p)
      for (const auto &h : r.predictors[p].horizons) {
        if (h.horizon > 1)
          for (const auto &a : axes)
            fmt::print(out, ",{}_{}", prefix(p, h), a);
        if (h.covariance.size() > 0) {
          for (const auto &a : axes)
            fmt::print(out, ",{}_sd_{}", prefix(p, h), a);
          fmt::print(out, ",{}_region", prefix(p, h)); // where the region came from
        }
      }
    // Last, where the sensor has them: when each measurement arrived, a radar's readings.
    const auto &s = r.series;
    if (s.late)
      out << ",meas_arrival";
    if (!s.radar.empty())
      out << ",radar_range,radar_azimuth,radar_elevation"
          << (s.has_range_rate ? ",radar_range_rate" : "");
    out << '\n';
    for (std::size_t k = 0; k < s.size(); ++k) {
      fmt::print(out, "{}", s.t[k]);
      for (std::size_t a = 0; a < axes.size(); ++a)
        s.truth_valid[k] ? fmt::print(out, ",{}", s.truth(k, a)) : fmt::print(out, ",");
      fmt::print(out, ",{}", s.truth_valid[k] ? 1 : 0);
      for (std::size_t a = 0; a < axes.size(); ++a)
        s.measured_valid[k] ? fmt::print(out, ",{}", s.measured(k, a)) : fmt::print(out, ",");
      fmt::print(out, ",{}", s.measured_valid[k] ? 1 : 0);
      const auto means = [&](const HorizonRun &h) {
        for (std::size_t a = 0; a < axes.size(); ++a)
          h.predicted[k] ? fmt::print(out, ",{}", h.prediction(k, a)) : fmt::print(out, ",");
      };
      for (const auto &p : r.predictors)
        means(p.next());
      for (const auto &p : r.predictors)
        for (const auto &h : p.horizons) {
          if (h.horizon > 1)
            means(h);
          if (h.covariance.size() > 0) {
            for (std::size_t a = 0; a < axes.size(); ++a)
              fmt::print(out, ",{}", sd_cell(h, k, a, axes.size()));
            const auto source = h.region_source[k];
            fmt::print(out, ",{}",
                       h.covariance_valid[k] && source != predictor::RegionSource::none
                           ? predictor::to_string(source)
                           : "");
          }
        }
      const bool measured = s.measured_valid[k];
      if (s.late)
        measured ? fmt::print(out, ",{}", s.arrival[k]) : fmt::print(out, ",");
      if (!s.radar.empty()) {
        const auto &q = s.radar[k];
        measured ? fmt::print(out, ",{},{},{}", q.polar.range, q.polar.azimuth, q.polar.elevation)
                 : fmt::print(out, ",,,");
        if (s.has_range_rate)
          measured &&q.range_rate ? fmt::print(out, ",{}", *q.range_rate) : fmt::print(out, ",");
      }
      out << '\n';
    }
    f.commit();
    // Which prediction columns belong to which predictor and horizon.
    sim::AtomicOutputFile legend(dir / "trajectory_columns.csv");
    legend.stream() << "column_prefix,predictor,type,horizon\n";
    for (std::size_t p = 0; p < r.predictors.size(); ++p)
      for (const auto &h : r.predictors[p].horizons)
        fmt::print(legend.stream(), "{},{},{},{}\n", prefix(p, h), r.predictors[p].name,
                   r.predictors[p].type, h.horizon);
    legend.commit();
    if (std::any_of(r.predictors.begin(), r.predictors.end(),
                    [](const PredictorRun &p) { return p.has_components(); }))
      write_component_weights(r, dir / "weights.csv");
  }
}

void print_table(std::ostream &out, const RunResult &r) {
  fmt::print(out, "{} (seed {}, {} samples)\n", r.scenario, r.seed, r.series.size());
  std::string header = fmt::format("  {:<22}", "predictor");
  for (const auto &a : r.series.axes)
    header += fmt::format(" {:>10}", "rmse_" + a);
  header += fmt::format(" {:>10} {:>10} {:>9} {:>9} {:>7}", "rmse_3d", "max_3d", "step_us",
                        "p95_us", "scored");
  fmt::print(out, "{}\n", header);
  // A predictor that abstains where others predict: its figures rest on
  // other samples, so the comparison below is on the common ones.
  bool differ = false;
  for (const auto &p : r.predictors) {
    const auto &m = p.next().against_truth;
    differ = differ || (!r.common.empty() && m.scored != r.common_count(0));
    std::string row = fmt::format("  {:<22}", p.name.substr(0, 22));
    for (const auto &am : m.axes)
      row += scored_column(m, am.rmse, 10);
    row += scored_column(m, m.rmse_3d, 10) + scored_column(m, m.max_error_3d, 10) +
           fmt::format(" {:>9.3g} {:>9.3g} {:>7}", p.step_time.median, p.step_time.p95, m.scored);
    fmt::print(out, "{}\n", row);
  }
  if (r.horizons.size() > 1 || differ) {
    if (!r.common.empty()) {
      std::string counts;
      for (std::size_t i = 0; i < r.horizons.size(); ++i)
        counts += fmt::format("{}{} of {}", i ? ", " : "", r.common_count(i), r.any_count(i));
      fmt::print(out, "  on the samples every predictor scored ({} any scored):\n", counts);
    }
    std::string h = fmt::format("  {:<22}", "rmse_3d at horizon");
    for (int v : r.horizons)
      h += fmt::format(" {:>10}", fmt::format("{} ({:.3g}s)", v, v * interval_of(r.series)));
    fmt::print(out, "{}\n", h);
    for (const auto &p : r.predictors) {
      std::string row = fmt::format("  {:<22}", p.name.substr(0, 22));
      for (const auto &hr : p.horizons) {
        const auto &m = hr.on_common ? *hr.on_common : hr.against_truth;
        row += m.scored > 0 ? fmt::format(" {:>10.4g}", m.rmse_3d) : fmt::format(" {:>10}", "-");
      }
      fmt::print(out, "{}\n", row);
    }
  }
  bool consistency = false;
  for (const auto &p : r.predictors)
    consistency = consistency || p.next().regions.with_region() > 0;
  if (!consistency)
    return;
  // NEES of a predictor's own Gaussian only; coverage, sharpness (the 95 %
  // region's mean semi-axis), the interval score and the whole-space share
  // of every region; `rests` the share of scored samples with a region.
  fmt::print(out, "  {:<22} {:>7} {:>8} {:>8} {:>9} {:>9} {:>6} {:>6}  {}\n", "regions", "horizon",
             "nees", "cover95", "sharp95", "int.score", "whole", "rests", "source");
  bool flagged = false, starred = false;
  for (const auto &p : r.predictors)
    for (const auto &h : p.horizons) {
      const auto &g = h.regions;
      if (g.with_region() == 0)
        continue;
      const bool own = h.consistency && h.consistency->scored > 0;
      const bool few_own = own && g.of > 0 && 2 * g.own < g.of; // its NEES on under half
      starred = starred || few_own;
      std::string source =
          g.own ? fmt::format("own {:.0f} %", 100.0 * g.own / g.with_region()) : "";
      if (const auto cal = g.calibrated + g.corrected + g.whole_space)
        source += fmt::format("{}calibrated {:.0f} %", source.empty() ? "" : ", ",
                              100.0 * cal / g.with_region());
      if (g.corrected)
        source +=
            fmt::format(" (own overconfident: {:.0f} %)", 100.0 * g.corrected / g.with_region());
      std::string flags;
      if (g.few())
        flags += " [rests on under half]";
      if (g.uninformative())
        flags += " [uninformative: whole space]";
      flagged = flagged || !flags.empty();
      fmt::print(out, "  {:<22} {:>7} {:>8} {:>8} {:>9} {:>9} {:>5.1f}% {:>5.0f}%  {}{}\n",
                 p.name.substr(0, 22), h.horizon,
                 own ? fmt::format("{:.3g}{}", h.consistency->nees, few_own ? "*" : "") : "-",
                 g.scored ? fmt::format("{:.3f}", g.coverage_95()) : "-",
                 g.finite ? fmt::format("{:.3g}", g.sharpness_95) : "-",
                 g.finite ? fmt::format("{:.3g}", g.interval_score) : "-",
                 100 * g.whole_space_share(), 100 * g.rests_on(), source, flags);
    }
  if (flagged)
    fmt::print(out, "  flagged: a coverage on under half of the scored samples, or a region that "
                    "is the whole space in over 1 % of its predictions, says little\n");
  if (starred)
    fmt::print(out, "  *: a NEES on under half of the scored samples (the rows of its own "
                    "covariance), says little\n");
}

} // namespace chaostrack::scenarios
