#pragma once
// The expectations room: judging the bounds a run, a comparison experiment or a sweep
// declares (`expect:`, chaostrack/scenarios/file/expectation.hpp) on its
// results. `chaostrack run`, `experiment` and `sweep` print a PASS/FAIL table
// and exit 3 when one fails; the outcomes go to metrics.json, JUnit XML and
// the reports.
#include "chaostrack/scenarios/file/expectation.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace chaostrack::scenarios {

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

struct Scenario;
struct RunResult;
struct ComparisonExperiment;
struct ComparisonReport;
struct Sweep;
struct SweepSummary;
struct TrackingResult;
// Each expectation of the scenario on the run's metrics (against the truth).
std::vector<ExpectationOutcome> evaluate_expectations(const Scenario &scenario,
                                                      const RunResult &result);
// On a tracker's run: each tracker's means (GOSPA and its parts, OSPA), its
// counts over every target (breaks, switches, false tracks) and the RMSE of
// its holding tracks' predictions; relative bounds among the trackers.
std::vector<ExpectationOutcome> evaluate_expectations(const Scenario &scenario,
                                                      const TrackingResult &result);
// On the means over the experiment's runs.
std::vector<ExpectationOutcome> evaluate_expectations(const ComparisonExperiment &experiment,
                                                      const ComparisonReport &report);
// On the medians over the seeds at each sigma of each curve.
std::vector<ExpectationOutcome> evaluate_expectations(const Sweep &sweep,
                                                      const SweepSummary &summary);

bool all_passed(const std::vector<ExpectationOutcome> &outcomes);
// The outcomes as a JSON array (metrics.json "expectations", expectations.json
// of experiments and sweeps).
nlohmann::json expectations_json(const std::vector<ExpectationOutcome> &outcomes);
// A fixed-width PASS/FAIL table, one line per outcome, and a count line.
std::string expectations_table(const std::vector<ExpectationOutcome> &outcomes);

} // namespace chaostrack::scenarios
