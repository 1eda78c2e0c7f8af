#pragma once
// Expectations: bounds on a predictor's metric that a run, a comparison
// experiment or a sweep must meet (`expect:` in its file; format in
// scenarios/README.md). `chaostrack run`, `experiment` and `sweep` print a
// PASS/FAIL table and exit 3 when one fails; the outcomes go to metrics.json,
// JUnit XML and the reports.
#include <optional>
#include <string>
#include <vector>

namespace chaostrack::scenarios {

struct Expectation {
  std::string predictor;          // a name, a label, a type, or "*" for each predictor
  std::string metric;             // one of expectation_metrics()
  std::string axis;               // per-axis metrics only
  int horizon = 1;                // samples ahead
  std::optional<double> sigma;    // sweeps: this sensor sigma only (none: each)
  std::string scenario;           // sweeps: this scenario only (empty: each)
  std::optional<double> min, max; // absolute bounds on the metric
  // Relative bounds. A ratio to another predictor's value of the same metric
  // (`of`: a name, a label, a type, or "best": the least value of all):
  std::optional<double> min_ratio, max_ratio;
  std::string of;
  std::optional<int> rank; // at most this rank among the predictors, 1 the least value
  // A one-sided test that this predictor's errors are not larger than
  // `not_worse_than`'s at level p: it fails when they are significantly larger
  // (a run: Diebold-Mariano with HLN; an experiment: the paired t test of
  // per-run log RMSE ratios, at least kMinSeeds runs). rmse_3d only.
  std::string not_worse_than;
  double p = 0.05;
  int line = 0; // in its file, 1-based (0: made in code)
  bool relative() const { return !of.empty() || rank || !not_worse_than.empty(); }
  bool operator==(const Expectation &o) const {
    return predictor == o.predictor && metric == o.metric && axis == o.axis &&
           horizon == o.horizon && sigma == o.sigma && scenario == o.scenario && min == o.min &&
           max == o.max && min_ratio == o.min_ratio && max_ratio == o.max_ratio && of == o.of &&
           rank == o.rank && not_worse_than == o.not_worse_than && p == o.p;
  }
};

// What an expectation's metric is measured on.
enum class ExpectationContext { run, comparison, sweep };

struct ExpectationMetric {
  std::string name, unit, doc;
  bool per_axis = false;   // needs `axis:`
  bool any_horizon = true; // else horizon 1 only
  std::vector<ExpectationContext> contexts;
  bool ranked = true; // a lower value is better (rank, of: best); not NEES, coverage, R2
};
const std::vector<ExpectationMetric> &expectation_metrics();
const ExpectationMetric *find_expectation_metric(const std::string &name);

// One expectation applied to one predictor (and, in a sweep, one scenario,
// setting and sigma).
struct ExpectationOutcome {
  std::string scenario, predictor;
  std::string subject; // e.g. "rmse_3d", "rmse[z] @h5", "rmse_3d @sigma=1"
  std::string unit;
  std::optional<double> value; // none: not measured (nothing scored, no covariance)
  std::optional<double> min, max;
  bool passed = false;
  int line = 0;
  std::string message; // "1.23 m <= max 1.5 m" or why it failed
};

// Judges one value against an expectation's bounds (a missing value fails).
ExpectationOutcome judge(const Expectation &e, std::string scenario, std::string predictor,
                         std::optional<double> value);
// A label for the metric of `e`, e.g. "rmse[z] @h5".
std::string expectation_subject(const Expectation &e);

struct Scenario;
struct RunResult;
struct ComparisonExperiment;
struct ComparisonReport;
struct Sweep;
struct SweepSummary;
// Each expectation of the scenario on the run's metrics (against the truth).
std::vector<ExpectationOutcome> evaluate_expectations(const Scenario &scenario,
                                                      const RunResult &result);
// On the means over the experiment's runs.
std::vector<ExpectationOutcome> evaluate_expectations(const ComparisonExperiment &experiment,
                                                      const ComparisonReport &report);
// On the medians over the seeds at each sigma of each curve.
std::vector<ExpectationOutcome> evaluate_expectations(const Sweep &sweep,
                                                      const SweepSummary &summary);

bool all_passed(const std::vector<ExpectationOutcome> &outcomes);
// A fixed-width PASS/FAIL table, one line per outcome, and a count line.
std::string expectations_table(const std::vector<ExpectationOutcome> &outcomes);

} // namespace chaostrack::scenarios
