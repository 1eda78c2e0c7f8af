#pragma once
// The sweeps room: a grid of runs over sensor noise and more.
// Noise sweeps: a grid (or list) of cases over sensor noise sigma x outlier
// rate x dropout rate x seeds x scenarios x predictors. A case is one
// predictor on one scenario under one noise setting and seed; it reproduces
// alone as `chaostrack run SCENARIO --seed SEED` with that noise. Cases run in
// parallel, results are appended case by case to a JSONL file (schema
// chaostrack.sweep/1, scenarios/README.md) that a rerun resumes, and slices
// (shards) run apart and merge. The format is documented in
// scenarios/README.md.
#include "chaostrack/metrics/consistency.hpp"
#include "chaostrack/metrics/diebold_mariano.hpp"
#include "chaostrack/metrics/seed_tests.hpp"
#include "chaostrack/scenarios/file/flight_variation.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace chaostrack::scenarios {

struct SweepCase {
  int id = 0;        // position in the sweep's fixed order
  int scenario = 0;  // index into Sweep::scenarios
  int predictor = 0; // index into Sweep::predictors
  // Sensor Gaussian sigma, m (every axis); with a radar, its range sigma,
  // the angle sigmas scaled in proportion (case_scenario).
  double sigma = 0;
  std::optional<double> outlier_rate, dropout; // none: the scenario's own
  std::optional<double> detection_probability; // a radar's; none: the scenario's own
  std::optional<double> delay;                 // latency's constant part, s; none: the scenario's
  // A tracker's scenario: the false alarms a scan and the association; none: the scenario's.
  std::optional<double> clutter_rate;
  std::string association;
  std::uint64_t seed = 1;
};

struct SweepPredictor {
  predictor::PredictorSpec spec;
  // Parameters given as `sigma` in the file: the case's sigma, floored at
  // sigma_floor (a filter's measurement noise following the sensor's).
  std::vector<std::string> follow_sigma;
};

struct Sweep {
  std::string name, description;
  std::vector<std::string> plugins; // absolute paths, loaded by load_sweep
  std::vector<Scenario> scenarios;
  std::vector<SweepPredictor> predictors;
  std::vector<SweepCase> cases;
  double outlier_scale = 10.0; // m, of the contamination outliers a swept rate adds
  int dropout_burst = 1;
  double sigma_floor = 0.01;
  double breakdown_factor = 3.0;   // see SweepCurve::breakdown_sigma
  std::vector<Expectation> expect; // on the summary's medians over seeds
  std::string fingerprint;         // of everything that decides the results
  // vary: noise (each seed its noise on the scenario's one flight) or all
  // (each seed also its own flight, vary_flight within `variation`, the same
  // at every noise setting of that seed).
  std::string vary = "noise";
  FlightVariation variation;
};

// Throws ScenarioError (file:line:column) on bad input.
Sweep load_sweep(const std::filesystem::path &path);

// The scenario (with the one predictor and the case's noise) a case runs.
Scenario case_scenario(const Sweep &sweep, const SweepCase &c);

// A case's scores at one horizon (samples); NEES and coverage where the
// predictor states a covariance.
struct HorizonResult {
  int horizon = 1;
  double rmse_3d = 0, max_3d = 0;
  std::size_t scored = 0;
  std::optional<double> nees;        // of the own Gaussian
  std::optional<double> coverage_95; // of every region, each against its reference
  std::optional<double> sharpness_95, whole_space_share;
  // The NEES at each sample (NaN where not scored), for the Monte Carlo test
  // over the seeds; empty without a covariance.
  std::vector<double> nees_series;
};

// A tracker's case (a scenario with tracker:): its means over the scans and
// counts over the targets (TrackerRun's); its rmse_3d and horizons are the
// holding tracks' predictions.
struct TrackingCaseResult {
  double gospa = 0, gospa_missed = 0, gospa_false = 0, ospa = 0;
  double track_breaks = 0, id_switches = 0, false_tracks = 0;
};

struct CaseResult {
  int id = 0;
  std::optional<TrackingCaseResult> tracking;
  bool ok = false;
  std::string error;                                  // when !ok
  double rmse_3d = 0, max_3d = 0, fraction_above = 0; // the next sample's
  std::vector<double> rmse;                           // per axis
  std::size_t scored = 0;
  // The measurement's own error per axis, m, what "breaks down" is measured
  // against: a position sensor's sigma; under a radar sqrt(mean trace(R) /
  // d) of its converted covariances where it states them, else the RMS of
  // (measurement - truth) over the measured samples and axes.
  double measurement_error = 0;
  std::vector<HorizonResult> horizons; // every scored horizon, 1 first
  int axes = 3;                        // of the NEES (its chi-square degrees of freedom)
  double step_us = 0, seconds = 0;     // timing: not part of a result's identity
};
// One case, its failure caught and recorded.
CaseResult run_case(const Sweep &sweep, const SweepCase &c);

// The results file: header line, then one line per case, in completion order.
class SweepResults {
public:
  // Opens (creating if absent) `path` for this sweep and shard. An existing
  // file must carry this sweep's header; its complete lines are kept, a torn
  // last line (a killed writer) is cut off. Anything else (a foreign or
  // corrupt file) throws ScenarioError and leaves the file untouched.
  SweepResults(const std::filesystem::path &path, const Sweep &sweep, int shard_index = 0,
               int shard_count = 1);
  ~SweepResults();
  SweepResults(const SweepResults &) = delete;
  SweepResults &operator=(const SweepResults &) = delete;

  const std::vector<CaseResult> &results() const { return results_; }
  bool done(int id) const;
  void append(const CaseResult &r); // one write per line; thread-safe

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<CaseResult> results_;
};

// Reads a results file of this sweep (any shard) without modifying it.
std::vector<CaseResult> read_sweep_results(const std::filesystem::path &path, const Sweep &sweep);

struct SweepProgress {
  int done = 0, total = 0, failed = 0;
  double elapsed_seconds = 0;
  std::optional<double> eta_seconds; // SweepEta's; none before any case has finished
};

// Time left from the cost of finished cases per scenario and predictor: the
// cases left are often the expensive ones (an LSTM after the Kalman filters),
// so a mean rate over all cases reads "0s" with most of the time to go.
// A case left costs its class's mean; a class not yet finished costs the
// mean over all finished cases, or what its running cases have taken so far
// if more. A running case costs what is left of that. The total is shared
// among the threads, but the sweep lasts at least its longest case left.
class SweepEta {
public:
  SweepEta(const Sweep &sweep, int threads);
  void finished(const CaseResult &r); // also results resumed from a file
  void started(int id, double at);    // at: seconds since the start of the run
  void ended(int id);                 // a started case finished (after finished())
  void pending(int id);               // a case still to run
  std::optional<double> seconds_left(double now) const;

private:
  int class_of(int id) const;
  const Sweep &sweep_;
  int threads_;
  std::vector<double> cost_sum_;
  std::vector<int> cost_count_;
  std::vector<int> left_;       // per class: cases not yet started
  std::vector<double> running_; // per case id: start time, or < 0
};

struct SweepRunOptions {
  int threads = 0; // 0 = one per core
  int shard_index = 0, shard_count = 1;
  int limit = 0;                                       // stop after this many new cases (0 = all)
  std::function<void(const SweepProgress &)> progress; // after each case, serialised
};

// The case ids of one shard: id mod shard_count == shard_index.
std::vector<int> shard_cases(const Sweep &sweep, int shard_index, int shard_count);
// "i/N" -> (i, N), each at most 6 digits; none for anything else (the range
// 0 <= i < N is the caller's to check, to say so).
std::optional<std::pair<int, int>> parse_shard(const std::string &text);
// Where shard i of N writes its results in `directory`: results.shard-i-of-N.jsonl.
std::filesystem::path shard_results_file(const std::filesystem::path &directory, int shard_index,
                                         int shard_count);
// Every shard's results file in `directory`, sorted (none if it is not a folder).
std::vector<std::filesystem::path> shard_results_files(const std::filesystem::path &directory);

// Runs this shard's cases not yet in `results`, appending each. Returns the
// number run now.
int run_sweep(const Sweep &sweep, SweepResults &results, const SweepRunOptions &options);

// Merges shard files into `out` (sorted by case). Throws ScenarioError for a
// foreign file or a case in two files. Returns the results.
std::vector<CaseResult> merge_sweep_results(const Sweep &sweep,
                                            const std::vector<std::filesystem::path> &files,
                                            const std::filesystem::path &out);

// The summary: per scenario, predictor and outlier/dropout setting, the
// spread over seeds at each sigma.
struct HorizonPoint {
  int horizon = 1;
  double rmse_median = 0, rmse_p10 = 0, rmse_p90 = 0;
  double max_median = 0, max_p10 = 0, max_p90 = 0;
  std::optional<double> nees_median, coverage_median;         // over the seeds with a covariance
  std::optional<double> sharpness_median, whole_space_median; // over the seeds with a region
  // The Monte Carlo test over the seeds (metrics::monte_carlo_nees): the
  // fraction of samples every seed scored at which the NEES averaged over
  // the seeds lies inside chi2(M d) / M; where every seed states a covariance.
  std::optional<metrics::MonteCarloNees> anees;
  // Against the predictor of least median RMSE at this horizon, setting and
  // sigma, as SweepPoint's at the next sample: the seed-level test of the
  // cases' RMSE at this horizon, Holm-adjusted over the table's points at it.
  std::string best;
  std::optional<metrics::SeedTest> vs_best;
  std::string verdict;
};
// A tracker's point: medians over the seeds, and the seed-level test of the
// cases' GOSPA against the tracker of least median GOSPA at this setting.
struct TrackingPoint {
  double gospa_median = 0, gospa_p10 = 0, gospa_p90 = 0;
  double missed_median = 0, false_median = 0; // of the parts of GOSPA^p
  double breaks_median = 0, switches_median = 0, false_tracks_median = 0;
  std::string best;
  std::optional<metrics::SeedTest> vs_best;
  std::string verdict;
};
struct SweepPoint {
  double sigma = 0;
  std::optional<TrackingPoint> tracking; // a tracker's cases
  int runs = 0, failed = 0;
  double rmse_median = 0, rmse_p10 = 0, rmse_p90 = 0; // the next sample's
  double max_median = 0, max_p10 = 0, max_p90 = 0;
  double measurement_median = 0;      // of the cases' measurement_error
  std::vector<HorizonPoint> horizons; // every horizon the cases scored, 1 first
  // Against the predictor of least median RMSE at this setting and sigma
  // (`best`): tests across seeds of the cases' RMSE (metrics/seed_tests.hpp),
  // paired by seed, Holm-adjusted over the scenario and setting's table, and
  // the verdict in words ("worse", "indistinguishable at 5 %", "too few
  // seeds to tell (3 < 5)").
  std::string best;
  std::optional<metrics::SeedTest> vs_best;
  std::string verdict;
};
struct SweepCurve {
  std::string scenario, predictor;
  std::optional<double> outlier_rate, dropout, detection_probability, delay;
  std::optional<double> clutter_rate;
  std::string association;
  std::vector<SweepPoint> points; // by increasing sigma
  // The smallest sigma > 0 from which on (at it and every larger sigma) the
  // median RMSE exceeds breakdown_factor x the measurement's own error
  // (SweepPoint::measurement_median: under a radar, its converted noise,
  // not its range sigma).
  std::optional<double> breakdown_sigma;
};
struct SweepSummary {
  std::string name;
  std::string varied; // what the seeds vary, in words ("over noise on one flight")
  int cases = 0, completed = 0, failed = 0;
  double breakdown_factor = 3.0;
  std::vector<SweepCurve> curves;
  // Predictors declared tuned (`tune:`), each in words: what, on what.
  std::vector<std::string> tuned;
};
SweepSummary summarise_sweep(const Sweep &sweep, const std::vector<CaseResult> &results);
std::string sweep_summary_markdown(const SweepSummary &summary);
// summary.csv and summary.md in `directory`.
void write_sweep_summary(const SweepSummary &summary, const std::filesystem::path &directory);

} // namespace chaostrack::scenarios
