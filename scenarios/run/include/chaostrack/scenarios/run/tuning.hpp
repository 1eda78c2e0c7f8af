#pragma once
// The run room: the tuning a predictor's `tune:` asks for before its run.
// Fitting a predictor's numeric parameters on training seeds and reporting
// on others (chaostrack tune): a derivative-free search (NLopt) over the
// declared ranges, log-spaced for positive scales, of an objective the run
// scores (any metric at any horizon, or a weighted sum), averaged over the
// training seeds (on a recorded track, over its first part); then the tuned
// and the given settings scored side by side on the test seeds (the rest of
// the track) with the seed-level test of chaostrack::metrics.
#include "chaostrack/metrics/seed_tests.hpp"
#include "chaostrack/scenarios/file/flight_variation.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/file/seed_list.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace chaostrack::scenarios {

// One term of an objective: weight x metric at a horizon (samples).
struct ObjectiveTerm {
  double weight = 1;
  std::string metric; // rmse_3d, max_error_3d, mae, log_score, coverage_error
  int horizon = 1;
};
// "rmse_3d@5s", "log_score@1", "0.5*rmse_3d@1s+0.5*rmse_3d@5s": a horizon in
// samples, or in seconds with "s" (a whole number of `interval`). Lower is
// better for each: log_score is minus the mean log density, coverage_error
// |coverage_95 - 0.95|. Throws std::invalid_argument naming the term.
std::vector<ObjectiveTerm> parse_objective(const std::string &text, double interval);
// The metrics an objective may name, with what each is.
const std::vector<std::pair<std::string, std::string>> &objective_metrics();

struct TuneSettings {
  predictor::PredictorSpec predictor; // the starting point; its other parameters stay
  std::vector<std::string> params;    // numeric parameters to tune
  std::map<std::string, std::pair<double, double>> bounds; // narrowing the ranges
  std::string objective = "rmse_3d@1";
  std::vector<std::uint64_t> train_seeds = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  std::vector<std::uint64_t> test_seeds = {11, 12, 13, 14, 15, 16, 17, 18, 19, 20,
                                           21, 22, 23, 24, 25, 26, 27, 28, 29, 30};
  double split = 0.5;               // a recorded track: the share that trains
  std::string algorithm = "bobyqa"; // bobyqa, neldermead, sbplx, cobyla, direct, crs
  int budget = 60;                  // evaluations at most
  double xtol_rel = 1e-4;           // stop when the step is this small (relative)
  std::optional<int> max_samples;   // every run shortened so (a shortened run tunes so too)
  bool test = true;                 // score both settings on the test seeds after the search
  // noise: every seed its noise on the scenario's one flight; all: each seed
  // also its own flight (vary_flight within `variation`), training and test alike.
  std::string vary = "noise";
  FlightVariation variation;
  // Throws std::invalid_argument naming the problem (see tune()).
  void validate() const;
};

struct TunedParameter {
  std::string key;
  double lo = 0, hi = 0; // the search's bounds, in the parameter's unit
  bool log_scale = false;
  double start = 0, tuned = 0;
};

struct TuneEvaluation {
  std::vector<double> values; // one per parameter, in its unit
  double objective = 0;       // the mean over the training seeds (+inf: a run failed)
  std::vector<double> per_seed;
  double seconds = 0;
  std::string failure; // why a run failed, if one did
};

struct TuneReport {
  std::string scenario, algorithm, objective;
  std::string varied;    // what its seeds vary, in words
  bool recorded = false; // a recorded track: split, not seeds
  std::vector<TunedParameter> parameters;
  std::vector<TuneEvaluation> evaluations; // in the order made
  std::size_t best = 0;                    // index of the best evaluation
  std::string stop_reason;
  predictor::PredictorSpec given, tuned;
  // On the test seeds (or the rest of the track): the objective and the
  // 3-D RMSE at the first term's horizon, per seed, each setting.
  std::vector<std::uint64_t> test_seeds;
  std::vector<double> test_objective_given, test_objective_tuned;
  std::vector<double> test_rmse_given, test_rmse_tuned;
  // The verdict's test: tuned against given on the objective that was tuned,
  // seed by seed (the sign test: any objective, a log score too).
  std::optional<metrics::SignTest> objective_test;
  std::optional<metrics::SeedTest> seed_test; // beside it: tuned against given on the RMSE
  std::string verdict;                        // metrics::sign_verdict, or why none
  double seconds = 0;
};

// The test of a report's per-seed test figures: objective_test, seed_test
// and the verdict (from the objective, seed by seed; the RMSE's beside it).
void judge_tuned(TuneReport &report);

// Tunes settings.predictor on `scenario` (its predictors replaced by that
// one). Bad input throws std::invalid_argument with one message: an unknown
// type or parameter, one that is not numeric, an empty or inverted range,
// overlapping train and test seeds, an objective the run does not score.
// The runs of each evaluation go in parallel over the seeds (TBB); same
// settings, same bits. `progress` sees each evaluation as it is made.
TuneReport tune(const Scenario &scenario, const TuneSettings &settings,
                const std::function<void(const TuneEvaluation &, std::size_t made)> &progress = {});

// A scenario entry's `tune:` carried out before its run: the request's
// parameters fitted on `scenario` over its training seeds, which must not
// include `scored_seed`, the run's own (std::invalid_argument otherwise, and
// on a recorded track, whose run would score the data it was tuned on).
// Returns the spec with the tuned values and no `tune`, and in `record`
// (JSON text) what it was tuned on. Cached by the content that defines the
// result (the scenario but its predictors, expectations, outputs and seed;
// the spec; the request): in memory for the process (a sweep tunes once per
// grid point), and on disk in $CHAOSTRACK_TUNE_CACHE if set (written whole
// or not at all; clear it when chaostrack changes: its code is not in the key).
predictor::PredictorSpec tune_for_run(const Scenario &scenario,
                                      const predictor::PredictorSpec &spec,
                                      std::uint64_t scored_seed, std::string &record,
                                      std::optional<int> max_samples = std::nullopt);

// The tuned spec as a `predictors:` entry (YAML), with the objective, seeds,
// algorithm, budget and what the test gave written in as comments.
std::string tuned_yaml(const TuneReport &report, const TuneSettings &settings);
// Every evaluation and the test, as JSON text (tune.json).
std::string tune_json(const TuneReport &report, const TuneSettings &settings);
// tuned.yaml and tune.json into `directory` (created), each written whole or
// not at all.
void write_tune_outputs(const TuneReport &report, const TuneSettings &settings,
                        const std::filesystem::path &directory);
// What chaostrack tune prints: the search, each parameter from its start to
// its tuned value, and the test.
std::string tune_report_text(const TuneReport &report);

} // namespace chaostrack::scenarios
