#include "chaostrack/scenarios/expectations/expectations.hpp"

#include "chaostrack/scenarios/experiments/comparison_experiment.hpp"
#include "chaostrack/scenarios/run/runner.hpp"
#include "chaostrack/scenarios/run/tracking_run.hpp"
#include "chaostrack/scenarios/sweeps/sweep.hpp"

#include "chaostrack/metrics/diebold_mariano.hpp"
#include "chaostrack/metrics/seed_tests.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>

namespace chaostrack::scenarios {
namespace {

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
  if (m == "nees") // of the predictor's own Gaussian only
    return h->consistency && h->consistency->scored > 0 ? std::optional(h->consistency->nees)
                                                        : std::nullopt;
  if (m == "coverage_95" || m == "sharpness_95" || m == "interval_score" ||
      m == "whole_space_share" || m == "region_rests_on") { // of every region together
    const auto &g = h->regions;
    if (m == "region_rests_on")
      return g.of ? std::optional(g.rests_on()) : std::nullopt;
    if (m == "whole_space_share")
      return g.with_region() ? std::optional(g.whole_space_share()) : std::nullopt;
    if (m == "coverage_95")
      return g.scored ? std::optional(g.coverage_95()) : std::nullopt;
    if (g.finite == 0)
      return std::nullopt;
    return m == "sharpness_95" ? g.sharpness_95 : g.interval_score;
  }
  // A bound of its own: its own samples; against another predictor: the
  // samples every predictor scored, so that abstaining cannot pass it.
  const auto &t = e.relative() && h->on_common ? *h->on_common : h->against_truth;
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
  if (e.metric == "sharpness_95")
    return h->sharpness_median;
  if (e.metric == "whole_space_share")
    return h->whole_space_median;
  if (const auto &t = p.tracking) { // a tracker's point: its medians over the seeds
    if (e.metric == "gospa")
      return t->gospa_median;
    if (e.metric == "gospa_missed")
      return t->missed_median;
    if (e.metric == "gospa_false")
      return t->false_median;
    if (e.metric == "track_breaks")
      return t->breaks_median;
    if (e.metric == "id_switches")
      return t->switches_median;
    if (e.metric == "false_tracks")
      return t->false_tracks_median;
  }
  return std::nullopt;
}

// `value` against [min, max], said with `subject` and `unit`.
ExpectationOutcome bounded(const Expectation &e, std::string scenario, std::string predictor,
                           std::string subject, std::string unit, std::optional<double> value,
                           std::optional<double> min, std::optional<double> max,
                           const std::string &not_measured) {
  ExpectationOutcome o;
  o.scenario = std::move(scenario);
  o.predictor = std::move(predictor);
  o.subject = std::move(subject);
  o.unit = std::move(unit);
  o.value = value;
  o.min = min;
  o.max = max;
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
  if (min)
    bounds += "min " + show(*min);
  if (max)
    bounds += (bounds.empty() ? "" : ", ") + ("max " + show(*max));
  if (!value || !std::isfinite(*value)) {
    o.passed = false;
    o.message = fmt::format("not measured ({}); expected {}", not_measured, bounds);
    return o;
  }
  const bool low = min && *value < *min, high = max && *value > *max;
  o.passed = !low && !high;
  const std::string measured = show(*value);
  if (high)
    o.message = fmt::format("{} > max {}", measured, show(*max));
  else if (low)
    o.message = fmt::format("{} < min {}", measured, show(*min));
  else
    o.message = fmt::format("{} within {}", measured, bounds);
  return o;
}

std::string full_subject(const Expectation &e) {
  std::string s = expectation_subject(e);
  if (e.sigma)
    s += " @sigma=" + number(*e.sigma);
  return s;
}

} // namespace

ExpectationOutcome judge(const Expectation &e, std::string scenario, std::string predictor,
                         std::optional<double> value) {
  const auto *metric = find_expectation_metric(e.metric);
  return bounded(e, std::move(scenario), std::move(predictor), full_subject(e),
                 metric ? metric->unit : "", value, e.min, e.max,
                 "nothing scored or no covariance");
}

namespace {

// One predictor's value of the expectation's metric, among all of one run,
// experiment or sweep point.
struct Candidate {
  std::string name, type;
  std::optional<double> value;
};
// The one-sided test of candidate i's errors against j's: p of "i's are not
// larger" against "larger", or why there is none.
struct OneSided {
  std::optional<double> p;
  std::string method, why_not;
};
using OneSidedTest = std::function<OneSided(std::size_t i, std::size_t j)>;

std::optional<std::size_t> find_candidate(const std::vector<Candidate> &all,
                                          const std::string &name) {
  for (std::size_t j = 0; j < all.size(); ++j)
    if (all[j].name == name)
      return j;
  for (std::size_t j = 0; j < all.size(); ++j)
    if (all[j].type == name)
      return j;
  return std::nullopt;
}

ExpectationOutcome judge_relative(const Expectation &e, const std::string &scenario,
                                  const std::vector<Candidate> &all, std::size_t i,
                                  const OneSidedTest &test) {
  const auto &me = all[i];
  if (e.rank) {
    std::optional<double> rank;
    if (me.value) {
      int below = 0;
      for (const auto &c : all)
        below += c.value && *c.value < *me.value;
      rank = below + 1;
    }
    auto o = bounded(e, scenario, me.name, "rank of " + full_subject(e), "", rank, std::nullopt,
                     static_cast<double>(*e.rank), "nothing scored");
    if (rank) {
      std::optional<std::size_t> best;
      for (std::size_t j = 0; j < all.size(); ++j)
        if (all[j].value && (!best || *all[j].value < *all[*best].value))
          best = j;
      o.message += fmt::format(" of {} (least: {} {})", all.size(), all[*best].name,
                               number(*all[*best].value));
    }
    return o;
  }
  if (!e.of.empty()) {
    std::optional<std::size_t> ref;
    if (e.of == "best") {
      for (std::size_t j = 0; j < all.size(); ++j)
        if (all[j].value && (!ref || *all[j].value < *all[*ref].value))
          ref = j;
    } else {
      ref = find_candidate(all, e.of);
    }
    const std::string of = ref ? all[*ref].name : e.of;
    std::optional<double> ratio;
    std::string why = "nothing scored";
    if (!ref || !all[*ref].value)
      why = fmt::format("{} has no value", of);
    else if (me.value && *all[*ref].value > 0)
      ratio = *me.value / *all[*ref].value;
    else if (me.value)
      why = fmt::format("{}'s value is 0", of);
    auto o = bounded(e, scenario, me.name,
                     fmt::format("{} / {}{}", full_subject(e), e.of == "best" ? "best " : "", of),
                     "", ratio, e.min_ratio, e.max_ratio, why);
    if (ratio)
      o.message += fmt::format(" ({} against {})", number(*me.value), number(*all[*ref].value));
    return o;
  }
  // not_worse_than
  ExpectationOutcome o;
  o.scenario = scenario;
  o.predictor = me.name;
  o.subject = fmt::format("{} not worse than {}", full_subject(e), e.not_worse_than);
  o.line = e.line;
  const auto j = find_candidate(all, e.not_worse_than);
  const OneSided t = j ? test(i, *j) : OneSided{std::nullopt, "", "it did not run"};
  if (!t.p) {
    o.passed = false;
    o.message = fmt::format("cannot tell: {}", t.why_not);
    return o;
  }
  o.value = *t.p;
  o.min = e.p;
  o.passed = *t.p >= e.p;
  o.message = o.passed ? fmt::format("not shown worse: one-sided {} p = {:.3g} >= {:g}", t.method,
                                     *t.p, e.p)
                       : fmt::format("worse: one-sided {} p = {:.3g} < {:g}", t.method, *t.p, e.p);
  return o;
}

// Every expectation's outcomes for the predictors it names among `all`.
void judge_among(const Expectation &e, const std::string &scenario,
                 const std::vector<Candidate> &all, const OneSidedTest &test,
                 std::vector<ExpectationOutcome> &out) {
  for (std::size_t i = 0; i < all.size(); ++i)
    if (matches(e.predictor, all[i].name, all[i].type))
      out.push_back(e.relative() ? judge_relative(e, scenario, all, i, test)
                                 : judge(e, scenario, all[i].name, all[i].value));
}

// One-sided p of "A's errors are larger" from a two-sided p and the sign of
// the statistic (> 0 where A's are larger).
double one_sided(double two_sided, double statistic) {
  return statistic > 0 ? two_sided / 2 : 1 - two_sided / 2;
}

} // namespace

namespace {

const HorizonRun &horizon_of(const PredictorRun &p, int horizon) {
  for (const auto &h : p.horizons)
    if (h.horizon == horizon)
      return h;
  return p.horizons.front(); // the loader checked the horizon is scored
}

const HorizonSpread &spread_of(const ComparisonRow &row, int horizon) {
  for (const auto &h : row.horizons)
    if (h.horizon == horizon)
      return h;
  return row.horizons.front();
}

bool same_setting(const SweepCurve &a, const SweepCurve &b) {
  return a.scenario == b.scenario && a.outlier_rate == b.outlier_rate && a.dropout == b.dropout &&
         a.detection_probability == b.detection_probability && a.delay == b.delay;
}

std::string type_of(const Sweep &sweep, const std::string &name) {
  for (const auto &p : sweep.predictors)
    if (p.spec.display_name() == name)
      return p.spec.type;
  return "";
}

} // namespace

std::vector<ExpectationOutcome> evaluate_expectations(const Scenario &scenario,
                                                      const RunResult &result) {
  std::vector<ExpectationOutcome> out;
  for (const auto &e : scenario.expect) {
    std::vector<Candidate> all;
    for (const auto &p : result.predictors)
      all.push_back({p.name, p.type, run_value(p, result.series.axes, e)});
    // Diebold-Mariano (HLN) on the squared 3-D errors at the common samples.
    const auto test = [&](std::size_t i, std::size_t j) -> OneSided {
      const auto &a = horizon_of(result.predictors[i], e.horizon),
                 &b = horizon_of(result.predictors[j], e.horizon);
      const auto at = static_cast<std::size_t>(
          std::find(result.horizons.begin(), result.horizons.end(), a.horizon) -
          result.horizons.begin());
      const std::vector<std::vector<double>> d = {
          at < result.common.size()
              ? squared_error_differential(a, b, result.series, result.common[at])
              : squared_error_differential(a, b, result.series)};
      const auto dm =
          metrics::diebold_mariano(d, metrics::newey_west_lags(d[0].size(), e.horizon), e.horizon);
      if (!dm)
        return {std::nullopt, "", "no differing errors at samples both score"};
      return {one_sided(dm->p_value, dm->statistic), "Diebold-Mariano (HLN)", ""};
    };
    judge_among(e, result.scenario, all, test, out);
  }
  return out;
}

static std::optional<double> tracking_value(const TrackingResult &r, const TrackerRun &t,
                                            const Expectation &e) {
  long breaks = 0, switches = 0;
  for (const auto &m : t.targets) {
    breaks += m.breaks;
    switches += m.id_switches;
  }
  if (e.metric == "gospa")
    return t.mean_gospa;
  if (e.metric == "gospa_localisation")
    return t.mean_localisation;
  if (e.metric == "gospa_missed")
    return t.mean_missed;
  if (e.metric == "gospa_false")
    return t.mean_false;
  if (e.metric == "ospa")
    return t.mean_ospa;
  if (e.metric == "track_breaks")
    return static_cast<double>(breaks);
  if (e.metric == "id_switches")
    return static_cast<double>(switches);
  if (e.metric == "false_tracks")
    return static_cast<double>(t.false_tracks);
  if (e.metric == "rmse_3d")
    for (std::size_t h = 0; h < r.horizons.size(); ++h)
      if (r.horizons[h] == e.horizon && t.scored[h] > 0)
        return t.rmse[h];
  return std::nullopt;
}

std::vector<ExpectationOutcome> evaluate_expectations(const Scenario &scenario,
                                                      const TrackingResult &result) {
  std::vector<ExpectationOutcome> out;
  for (const auto &e : scenario.expect) {
    std::vector<Candidate> all;
    for (const auto &t : result.trackers)
      all.push_back({t.name, t.type, tracking_value(result, t, e)});
    const auto none = [](std::size_t, std::size_t) -> OneSided {
      return {std::nullopt, "", "no test between trackers (refused at load)"};
    };
    judge_among(e, result.scenario, all, none, out);
  }
  return out;
}

std::vector<ExpectationOutcome> evaluate_expectations(const ComparisonExperiment &experiment,
                                                      const ComparisonReport &report) {
  std::vector<ExpectationOutcome> out;
  for (const auto &e : experiment.expect) {
    std::vector<Candidate> all;
    for (const auto &row : report.rows)
      all.push_back({row.name, row.type, comparison_value(row, e)});
    // The paired t test of the per-run log RMSE ratios: runs are the replications.
    const auto test = [&](std::size_t i, std::size_t j) -> OneSided {
      const auto &a = spread_of(report.rows[i], e.horizon).rmse_3d_runs,
                 &b = spread_of(report.rows[j], e.horizon).rmse_3d_runs;
      std::vector<double> x, y;
      for (std::size_t k = 0; k < a.size() && k < b.size(); ++k)
        if (a[k] > 0 && b[k] > 0) {
          x.push_back(a[k]);
          y.push_back(b[k]);
        }
      if (x.size() < metrics::kMinSeeds)
        return {std::nullopt, "",
                fmt::format("too few seeds ({} < {})", x.size(), metrics::kMinSeeds)};
      const auto t = metrics::seed_test(x, y, 1, 1);
      if (t->identical)
        return {std::nullopt, "", "every run gave the same ratio (vary: all?)"};
      return {one_sided(t->t_p_value, t->t_statistic), "paired t over runs", ""};
    };
    judge_among(e, report.name, all, test, out);
  }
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
      if (curve.detection_probability) // every swept axis: a verdict names its setting
        where += fmt::format(" Pd={}", number(*curve.detection_probability));
      if (curve.delay)
        where += fmt::format(" delay={} s", number(*curve.delay));
      if (curve.clutter_rate)
        where += fmt::format(" clutter={}", number(*curve.clutter_rate));
      if (!curve.association.empty())
        where += " " + curve.association;
      for (const auto &point : curve.points) {
        if (e.sigma && std::abs(point.sigma - *e.sigma) > 1e-12 * std::max(1.0, *e.sigma))
          continue;
        Expectation at = e;
        at.sigma = point.sigma;
        if (!e.relative()) {
          out.push_back(judge(at, where, curve.predictor, sweep_value(point, e)));
          continue;
        }
        // The other predictors at the same scenario, setting and sigma; this one first.
        std::vector<Candidate> all{{curve.predictor, type, sweep_value(point, e)}};
        for (const auto &other : summary.curves)
          if (&other != &curve && same_setting(other, curve))
            for (const auto &q : other.points)
              if (q.sigma == point.sigma)
                all.push_back(
                    {other.predictor, type_of(sweep, other.predictor), sweep_value(q, e)});
        const OneSidedTest none = [](std::size_t, std::size_t) { return OneSided{}; };
        out.push_back(judge_relative(at, where, all, 0, none));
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

nlohmann::json expectations_json(const std::vector<ExpectationOutcome> &outcomes) {
  const auto number_or_null = [](const std::optional<double> &v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  auto list = nlohmann::json::array();
  for (const auto &o : outcomes)
    list.push_back({{"scenario", o.scenario},
                    {"predictor", o.predictor},
                    {"metric", o.subject},
                    {"unit", o.unit},
                    {"value", number_or_null(o.value)},
                    {"min", number_or_null(o.min)},
                    {"max", number_or_null(o.max)},
                    {"passed", o.passed},
                    {"line", o.line},
                    {"message", o.message}});
  return list;
}

} // namespace chaostrack::scenarios
