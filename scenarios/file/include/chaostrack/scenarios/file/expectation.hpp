#pragma once
// The scenario file room: an expectation as a file declares it (`expect:`, format
// in scenarios/README.md) and the metrics it may bound. Judging one against
// a run, a comparison or a sweep is the expectations room's.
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
// A tracker's run (tracker:) is its own context: its metrics are the tracks'.
enum class ExpectationContext { run, comparison, sweep, tracking };

struct ExpectationMetric {
  std::string name, unit, doc;
  bool per_axis = false;   // needs `axis:`
  bool any_horizon = true; // else horizon 1 only
  std::vector<ExpectationContext> contexts;
  bool ranked = true; // a lower value is better (rank, of: best); not NEES, coverage, R2
};
const std::vector<ExpectationMetric> &expectation_metrics();
const ExpectationMetric *find_expectation_metric(const std::string &name);

// A label for the metric of `e`, e.g. "rmse[z] @h5".
std::string expectation_subject(const Expectation &e);

} // namespace chaostrack::scenarios
