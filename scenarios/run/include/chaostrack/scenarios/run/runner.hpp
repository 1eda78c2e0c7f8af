#pragma once
// The run room: the online loop.
// The online run: simulate (or load) the truth, sense it, feed every
// predictor one sample at a time, and score its predictions at every horizon.
#include "chaostrack/metrics/consistency.hpp"
#include "chaostrack/metrics/metrics.hpp"
#include "chaostrack/predictor/region_source.hpp"
#include "chaostrack/scenarios/run/delivery.hpp"
#include "chaostrack/scenarios/run/series.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace chaostrack::scenarios {

// The rule HorizonRun::first_scored follows, in words, for the outputs.
inline constexpr const char *kScoringRule =
    "errors from sample 'warmup' on; at a horizon of h samples a prediction counts only if "
    "issued at or after the sample the first scored 1-step prediction was issued at, so "
    "horizon h is scored from sample max(warmup, f - 1 + h), f the first scored 1-step sample";

// A predictor's predictions h samples ahead and their scores.
struct HorizonRun {
  int horizon = 1;
  Eigen::MatrixXd prediction; // row k: the prediction of sample k, made after sample k - h
  std::vector<bool> predicted;
  // The first row scored. At h = 1 the warm-up's; at h > 1 also no row
  // predicted before the first scored h = 1 prediction was issued, so that a
  // long horizon never scores a forecast made from the warm-up's few samples.
  int first_scored = 0;
  // Row k: the d x d covariance of prediction row k, column by column, where
  // covariance_valid[k]; empty if the predictor stated none.
  Eigen::MatrixXd covariance;
  std::vector<bool> covariance_valid;
  metrics::PredictionMetrics against_truth;
  std::optional<metrics::PredictionMetrics> against_measurements;
  // Against the truth on the common samples: those every predictor of the
  // run scored at this horizon (RunResult::common), so that no predictor's
  // figure rests on samples another abstained on. Set where the run has
  // two or more predictors; comparisons use it, against_truth is its own.
  std::optional<metrics::PredictionMetrics> on_common;
  // Row k: where its region came from (own, calibrated, corrected, whole
  // space, none), decided per prediction.
  std::vector<predictor::RegionSource> region_source;
  // The predictor's own Gaussian (source own): against the truth; on a
  // recorded track, whose only truth is the measurement, against the
  // measurement with P + R (R the radar's, else the predictor's
  // measurement_noise; none if it has neither).
  std::optional<metrics::ConsistencyMetrics> consistency;
  std::string consistency_against = "the truth";
  // The calibrated regions (calibrated, corrected; the whole space apart):
  // regions for the measurement, scored against it, as they are, on every
  // run. Their NEES is no Gaussian's and is not reported.
  std::optional<metrics::ConsistencyMetrics> calibrated_consistency;
  // Every region together, each against its reference: the shares of the
  // scored samples each source rests on, coverage, sharpness and score.
  struct Regions {
    std::size_t of = 0; // the samples scored against the truth
    std::size_t own = 0, calibrated = 0, corrected = 0, whole_space = 0; // of those, by source
    std::size_t scored = 0, covered = 0; // regions whose reference is known; inside their 95 %
    std::size_t finite = 0;              // of the scored, not the whole space
    double sharpness_95 = 0, interval_score = 0; // means over the finite
    std::size_t with_region() const { return own + calibrated + corrected + whole_space; }
    double rests_on() const { return of ? double(with_region()) / double(of) : 0.0; }
    double coverage_95() const { return scored ? double(covered) / double(scored) : 0.0; }
    double whole_space_share() const {
      return with_region() ? double(whole_space) / double(with_region()) : 0.0;
    }
    // Shown flagged: a figure on under half of the scored samples, and a
    // region that is the whole space in more than 1 % of its predictions.
    bool few() const { return rests_on() < 0.5; }
    bool uninformative() const { return whole_space_share() > 0.01; }
  } regions;
};

// The rows of `h` whose region is the predictor's own Gaussian (its NEES
// means something there).
std::vector<bool> own_regions(const HorizonRun &h);

struct PredictorRun {
  std::string name, type;
  predictor::Parameters parameters; // every parameter in force, seed included
  predictor::CalibrationSpec calibrate;
  std::string tuned; // JSON: what its `tune:` fitted it on; empty if not tuned
  // Its parameters that did nothing in this run, with why (measurement_noise
  // where it took every measurement's stated covariance in its place).
  std::vector<std::pair<std::string, std::string>> unused;
  predictor::Counters counters;     // after the last step
  std::vector<HorizonRun> horizons; // ascending; the first is h = 1, the step's own
  std::vector<double> step_time_us; // wall time of each step
  // The weights it gave its components (a mixture's members, an IMM's
  // modes): row k after the step on sample k, where weights_valid[k]; no
  // columns if it has no components.
  std::vector<std::string> component_labels;
  Eigen::MatrixXd component_weights;
  std::vector<bool> component_weights_valid;
  bool has_components() const { return !component_labels.empty(); }
  // Why it scored no sample, if it scored none and the scenario does not allow
  // that (allow_unscored): the run then fails (exit 1), a verdict of nothing
  // being none. Empty otherwise.
  std::string unscored;
  metrics::TimingSummary step_time;
  metrics::TimingSummary forecast_time; // of the horizons beyond 1 after each step, us
  const HorizonRun &next() const { return horizons.front(); }
  HorizonRun &next() { return horizons.front(); }
};

struct RunResult {
  std::string scenario;
  std::uint64_t seed = 0;
  // The scenario as run: every default, noise seed and predictor seed written
  // out, so that running it (no options) repeats this run bit for bit.
  Scenario resolved;
  Series series;
  std::vector<int> horizons; // scored, ascending, 1 first
  std::vector<PredictorRun> predictors;
  // Per horizon (as `horizons`): row k is common if every predictor scored
  // it (scored_rows), and scored by any if any did; empty with one predictor.
  std::vector<std::vector<bool>> common, scored_by_any;
  std::size_t common_count(std::size_t horizon) const;
  std::size_t any_count(std::size_t horizon) const;
  // Why each predictor that scored nothing did, in words (PredictorRun::unscored).
  std::vector<std::string> unscored() const;
};

// The rows `h` scores against the truth: from first_scored, predicted, truth valid.
std::vector<bool> scored_rows(const HorizonRun &h, const Series &series);
// Sets result.common, scored_by_any and each horizon's on_common (two or
// more predictors; a no-op otherwise).
void score_common_samples(RunResult &result);

// The scenario with the seed, noise seeds and every predictor's seed made
// explicit (a predictor's seed, unless given: predictor::predictor_seed of the
// scenario's seed and its name) and the sample count of a
// shortened run; predictors' other defaults are filled in by run_scenario.
Scenario resolve_seeds(const Scenario &scenario, const RunOptions &options = {});
// The horizons scored, in samples (1 and the scenario's, ascending, each
// once), for a series sampled every `interval` seconds.
std::vector<int> scored_horizons(const MetricsSpec &metrics, double interval);
// The whole run, in its phases: resolve (seeds, and each `tune:` fitted on
// its training seeds), build the series, prepare the predictors, step them
// through the series, score. Writing the outputs is run_outputs.hpp's.
RunResult run_scenario(const Scenario &scenario, const RunOptions &options = {});
// The Diebold-Mariano loss differential of two predictors at one horizon:
// |a - truth|^2 - |b - truth|^2 at every sample both score (each from its
// first_scored, truth valid), in time order.
std::vector<double> squared_error_differential(const HorizonRun &a, const HorizonRun &b,
                                               const Series &series);
// The same on the rows of `rows` only (a run's common samples).
std::vector<double> squared_error_differential(const HorizonRun &a, const HorizonRun &b,
                                               const Series &series, const std::vector<bool> &rows);
// Throws ScenarioError if n samples x `predictors` x `horizons` of d-axis
// predictions with covariances need more than kMaxPredictionBytes.
void check_prediction_memory(const std::string &scenario, std::size_t n, std::size_t predictors,
                             std::size_t horizons, int d);

} // namespace chaostrack::scenarios
