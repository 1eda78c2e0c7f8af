#pragma once
// Regression compare of two results folders: scenario x predictor x metric,
// old beside new, flagged where the change is beyond the tolerance. Errors
// and step times are "lower is better"; the consistency metrics are "closer
// to their ideal is better" (NEES: the dimension; coverage_95: 0.95).
#include "chaostrack/report/results_folder.hpp"

#include <optional>
#include <string>
#include <vector>

namespace chaostrack::report {

struct CompareOptions {
  double tolerance = 0.05; // relative: a change beyond it is flagged
  double absolute = 0.0;   // and beyond this many units, so a change of ~0 is not
  // NEES is flagged when its ratio to the dimension moves further from 1 by
  // more than `tolerance` (in log ratio); coverage_95 when it moves further
  // from 0.95 by more than this.
  double coverage_tolerance = 0.02;
  // Empty: every horizon's rmse_3d, and nees and coverage_95 at every horizon
  // where either side states a covariance.
  std::vector<std::string> metrics;
  // A scenario or predictor of the base missing from the new results is a
  // regression unless this is set.
  bool allow_missing = false;
  void validate() const; // throws std::invalid_argument naming the value
};

// Known metric names: rmse_3d, max_error_3d, fraction_above_threshold, nees,
// coverage_95, step_time_median_us, step_time_p95_us, rmse[AXIS], mae[AXIS],
// each with an optional "@hN" (horizon N samples; not the step times).
bool is_compare_metric(const std::string &metric);
const std::vector<std::string> &compare_metric_names();

enum class ChangeStatus { same, improved, regressed, only_new, only_base, unmeasured };
const char *status_name(ChangeStatus s);

struct CompareRow {
  std::string scenario, predictor, metric;
  std::optional<double> base, now;
  std::optional<double> change; // (now - base) / base
  ChangeStatus status = ChangeStatus::same;
  std::string note; // what the status rests on (a sweep's seed test); empty for runs
};

struct CompareReport {
  std::vector<CompareRow> rows;
  std::vector<std::string> only_new_scenarios, only_base_scenarios;
  bool allow_missing = false;
  // Rows measured on both sides or flagged as lost: what was compared.
  int comparisons() const;
  // Scenarios and scenario x predictor pairs of the base that the new results lack.
  int missing() const;
  // Regressed rows, and what is missing unless allow_missing.
  int regressions() const;
};

CompareReport compare_results(const std::vector<RunRecord> &now, const std::vector<RunRecord> &base,
                              const CompareOptions &options);
// Fixed-width text for the terminal; Markdown and CSV for files.
std::string compare_text(const CompareReport &report, const CompareOptions &options);
std::string compare_markdown(const CompareReport &report, const CompareOptions &options);
std::string compare_csv(const CompareReport &report);

} // namespace chaostrack::report
