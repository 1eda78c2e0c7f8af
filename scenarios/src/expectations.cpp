#include "chaostrack/scenarios/expectations.hpp"

#include "chaostrack/scenarios/comparison_experiment.hpp"
#include "chaostrack/scenarios/runner.hpp"
#include "chaostrack/scenarios/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace chaostrack::scenarios {
namespace {

using C = ExpectationContext;
const std::vector<C> kAll{C::run, C::comparison, C::sweep};

std::string number(double v) { return fmt::format("{:.4g}", v); }

bool matches(const std::string &pattern, const std::string &name, const std::string &type) {
  return pattern == "*" || pattern == name || pattern == type;
}

int axis_index(const std::vector<std::string> &axes, const std::string &axis) {
  const auto it = std::find(axes.begin(), axes.end(), axis);
  return it == axes.end() ? -1 : static_cast<int>(it - axes.begin());
}

// A run's metric; none where nothing was scored or nothing of it was stated.
std::optional<double> run_value(const PredictorRun &p, const std::vector<std::string> &axes,
                                const Expectation &e) {
  const auto &m = e.metric;
  if (m == "step_time_median_us")
    return p.step_time.median;
  if (m == "step_time_p95_us")
    return p.step_time.p95;
  if (m == "step_time_mean_us")
    return p.step_time.mean;
  const auto h = std::find_if(p.horizons.begin(), p.horizons.end(),
                              [&](const HorizonRun &r) { return r.horizon == e.horizon; });
  if (h == p.horizons.end())
    return std::nullopt;
  if (m == "nees" || m == "coverage_95") {
    if (!h->consistency || h->consistency->scored == 0)
      return std::nullopt;
    return m == "nees" ? h->consistency->nees : h->consistency->coverage_95;
  }
  const auto &t = h->against_truth;
  if (t.scored == 0)
    return std::nullopt;
  if (m == "rmse_3d")
    return t.rmse_3d;
  if (m == "max_error_3d")
    return t.max_error_3d;
  if (m == "fraction_above_threshold")
    return t.fraction_above;
  const int a = axis_index(axes, e.axis);
  if (a < 0)
    return std::nullopt;
  const auto &am = t.axes[static_cast<std::size_t>(a)];
  if (m == "rmse")
    return am.rmse;
  if (m == "mae")
    return am.mae;
  if (m == "mse")
    return am.mse;
  if (m == "r2")
    return am.r2;
  return std::nullopt;
}

std::optional<double> comparison_value(const ComparisonRow &row, const Expectation &e) {
  const auto &m = e.metric;
  if (m == "step_time_mean_us")
    return row.step_us.mean;
  const auto h = std::find_if(row.horizons.begin(), row.horizons.end(),
                              [&](const HorizonSpread &s) { return s.horizon == e.horizon; });
  if (h == row.horizons.end())
    return std::nullopt;
  if (m == "rmse_3d")
    return h->rmse_3d.mean;
  if (m == "max_error_3d")
    return h->max_3d.mean;
  if (m == "nees")
    return h->nees ? std::optional<double>(h->nees->mean) : std::nullopt;
  if (m == "coverage_95")
    return h->coverage_95 ? std::optional<double>(h->coverage_95->mean) : std::nullopt;
  if (m == "fraction_above_threshold")
    return row.fraction_above.mean;
  const int a = axis_index(row.axes, e.axis);
  if (a < 0)
    return std::nullopt;
  const auto i = static_cast<std::size_t>(a);
  if (m == "rmse")
    return row.rmse[i].mean;
  if (m == "mae")
    return row.mae[i].mean;
  if (m == "mse")
    return row.mse[i].mean;
  if (m == "r2")
    return row.r2[i].mean;
  return std::nullopt;
}

std::optional<double> sweep_value(const SweepPoint &p, const Expectation &e) {
  const auto h = std::find_if(p.horizons.begin(), p.horizons.end(),
                              [&](const HorizonPoint &s) { return s.horizon == e.horizon; });
  if (p.runs - p.failed <= 0 || h == p.horizons.end())
    return std::nullopt;
  if (e.metric == "rmse_3d")
    return h->rmse_median;
  if (e.metric == "max_error_3d")
    return h->max_median;
  if (e.metric == "nees")
    return h->nees_median;
  if (e.metric == "coverage_95")
    return h->coverage_median;
  return std::nullopt;
}

} // namespace

const std::vector<ExpectationMetric> &expectation_metrics() {
  static const std::vector<ExpectationMetric> list{
      {"rmse_3d", "m", "3-D RMSE against the truth", false, true, kAll},
      {"max_error_3d", "m", "largest 3-D error", false, true, kAll},
      {"fraction_above_threshold",
       "",
       "fraction of 3-D errors above metrics.threshold",
       false,
       false,
       {C::run, C::comparison}},
      {"rmse", "m", "RMSE of one axis", true, false, {C::run, C::comparison}},
      {"mae", "m", "mean absolute error of one axis", true, false, {C::run, C::comparison}},
      {"mse", "m^2", "mean squared error of one axis", true, false, {C::run, C::comparison}},
      {"r2", "", "coefficient of determination of one axis", true, false, {C::run, C::comparison}},
      {"nees", "", "mean NEES of the predicted covariance (its dimension when consistent)", false,
       true, kAll},
      {"coverage_95", "", "fraction of truths inside the predicted 95 % ellipsoid", false, true,
       kAll},
      {"step_time_median_us", "us", "median wall time of a step", false, false, {C::run}},
      {"step_time_p95_us", "us", "95th percentile of a step's wall time", false, false, {C::run}},
      {"step_time_mean_us",
       "us",
       "mean wall time of a step",
       false,
       false,
       {C::run, C::comparison}},
  };
  return list;
}

const ExpectationMetric *find_expectation_metric(const std::string &name) {
  for (const auto &m : expectation_metrics())
    if (m.name == name)
      return &m;
  return nullptr;
}

std::string expectation_subject(const Expectation &e) {
  std::string s = e.metric;
  if (!e.axis.empty())
    s += "[" + e.axis + "]";
  if (e.horizon != 1)
    s += fmt::format(" @h{}", e.horizon);
  return s;
}

ExpectationOutcome judge(const Expectation &e, std::string scenario, std::string predictor,
                         std::optional<double> value) {
  ExpectationOutcome o;
  o.scenario = std::move(scenario);
  o.predictor = std::move(predictor);
  o.subject = expectation_subject(e);
  if (e.sigma)
    o.subject += " @sigma=" + number(*e.sigma);
  const auto *metric = find_expectation_metric(e.metric);
  o.unit = metric ? metric->unit : "";
  o.value = value;
  o.min = e.min;
  o.max = e.max;
  o.line = e.line;
  // As many digits as tell the value from a bound it is close to.
  int digits = 4;
  if (value && std::isfinite(*value))
    for (const auto &b : {e.min, e.max})
      while (b && *b != *value && digits < 17 &&
             fmt::format("{:.{}g}", *b, digits) == fmt::format("{:.{}g}", *value, digits))
        ++digits;
  const auto show = [&](double v) {
    return fmt::format("{:.{}g}", v, digits) + (o.unit.empty() ? "" : " " + o.unit);
  };
  std::string bounds;
  if (e.min)
    bounds += "min " + show(*e.min);
  if (e.max)
    bounds += (bounds.empty() ? "" : ", ") + ("max " + show(*e.max));
  if (!value || !std::isfinite(*value)) {
    o.passed = false;
    o.message = fmt::format("not measured (nothing scored or no covariance); expected {}", bounds);
    return o;
  }
  const bool low = e.min && *value < *e.min, high = e.max && *value > *e.max;
  o.passed = !low && !high;
  const std::string measured = show(*value);
  if (high)
    o.message = fmt::format("{} > max {}", measured, show(*e.max));
  else if (low)
    o.message = fmt::format("{} < min {}", measured, show(*e.min));
  else
    o.message = fmt::format("{} within {}", measured, bounds);
  return o;
}

std::vector<ExpectationOutcome> evaluate_expectations(const Scenario &scenario,
                                                      const RunResult &result) {
  std::vector<ExpectationOutcome> out;
  for (const auto &e : scenario.expect)
    for (const auto &p : result.predictors)
      if (matches(e.predictor, p.name, p.type))
        out.push_back(judge(e, result.scenario, p.name, run_value(p, result.series.axes, e)));
  return out;
}

std::vector<ExpectationOutcome> evaluate_expectations(const ComparisonExperiment &experiment,
                                                      const ComparisonReport &report) {
  std::vector<ExpectationOutcome> out;
  for (const auto &e : experiment.expect)
    for (const auto &row : report.rows)
      if (matches(e.predictor, row.name, row.type))
        out.push_back(judge(e, report.name, row.name, comparison_value(row, e)));
  return out;
}

std::vector<ExpectationOutcome> evaluate_expectations(const Sweep &sweep,
                                                      const SweepSummary &summary) {
  std::vector<ExpectationOutcome> out;
  for (const auto &e : sweep.expect)
    for (const auto &curve : summary.curves) {
      const auto spec = std::find_if(
          sweep.predictors.begin(), sweep.predictors.end(),
          [&](const SweepPredictor &p) { return p.spec.display_name() == curve.predictor; });
      const std::string type = spec == sweep.predictors.end() ? "" : spec->spec.type;
      if (!matches(e.predictor, curve.predictor, type) ||
          (!e.scenario.empty() && e.scenario != curve.scenario))
        continue;
      std::string where = curve.scenario;
      if (curve.outlier_rate)
        where += fmt::format(" outliers={}", number(*curve.outlier_rate));
      if (curve.dropout)
        where += fmt::format(" dropout={}", number(*curve.dropout));
      for (const auto &point : curve.points) {
        if (e.sigma && std::abs(point.sigma - *e.sigma) > 1e-12 * std::max(1.0, *e.sigma))
          continue;
        Expectation at = e;
        at.sigma = point.sigma;
        out.push_back(judge(at, where, curve.predictor, sweep_value(point, e)));
      }
    }
  return out;
}

bool all_passed(const std::vector<ExpectationOutcome> &outcomes) {
  return std::all_of(outcomes.begin(), outcomes.end(),
                     [](const ExpectationOutcome &o) { return o.passed; });
}

std::string expectations_table(const std::vector<ExpectationOutcome> &outcomes) {
  std::size_t ws = 8, wp = 9, wm = 6;
  for (const auto &o : outcomes) {
    ws = std::max(ws, o.scenario.size());
    wp = std::max(wp, o.predictor.size());
    wm = std::max(wm, o.subject.size());
  }
  std::string s = fmt::format("{:<4}  {:<{}}  {:<{}}  {:<{}}  {}\n", "", "scenario", ws,
                              "predictor", wp, "metric", wm, "measured");
  int failed = 0;
  for (const auto &o : outcomes) {
    failed += !o.passed;
    s += fmt::format("{:<4}  {:<{}}  {:<{}}  {:<{}}  {}\n", o.passed ? "PASS" : "FAIL", o.scenario,
                     ws, o.predictor, wp, o.subject, wm, o.message);
  }
  s += fmt::format("expectations: {} passed, {} failed of {}\n", outcomes.size() - failed, failed,
                   outcomes.size());
  return s;
}

} // namespace chaostrack::scenarios
