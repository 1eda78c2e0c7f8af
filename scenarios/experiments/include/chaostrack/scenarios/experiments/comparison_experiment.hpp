#pragma once
// The experiments room: comparison experiments, many seeded runs compared.
// The paper's experiments 2 and 3 (Tables 3 and 4): one scenario, a list of
// predictors, many seeded runs; every metric averaged over the runs and shown
// beside the paper's values. Run r gives every predictor that takes a seed
// the seed `seed + r`; the flight and the sensor stay those of the scenario,
// so deterministic predictors repeat themselves (their spread is zero).
#include "chaostrack/metrics/consistency.hpp"
#include "chaostrack/metrics/diebold_mariano.hpp"
#include "chaostrack/metrics/seed_tests.hpp"
#include "chaostrack/scenarios/file/flight_variation.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace chaostrack::scenarios {

struct PaperAxisValues {
  std::optional<double> mse, rmse, mape, r2;
};

struct PaperValues {
  std::string name;                            // the paper's name, e.g. "Ours", "KRLS"
  std::map<std::string, PaperAxisValues> axes; // by axis name
  std::optional<double> max_3d, step_ms, fraction_above;
};

struct ComparisonExperiment {
  std::string name, description;
  std::filesystem::path scenario_file;
  Scenario scenario; // with the experiment's predictors
  int runs = 50;
  std::uint64_t seed = 1;
  // What differs between runs: "predictors" (the paper's protocol: one
  // flight and its noise, the seeded predictors reseeded each run) or "all"
  // (each run also its own noise, from sim::derive_seed(seed, run), and its
  // own flight: vary_flight within `variation`): only then are runs
  // replications of the data, as the Monte Carlo consistency test and tests
  // across seeds of deterministic predictors need.
  std::string vary = "predictors";
  FlightVariation variation;
  std::map<std::string, PaperValues> paper; // by our predictor label
  std::vector<Expectation> expect;          // on the means over the runs
};

// Throws ScenarioError (file:line:column) on bad input.
ComparisonExperiment load_comparison_experiment(const std::filesystem::path &path);

struct Spread {
  double mean = 0, sd = 0, min = 0, max = 0;
};

// The spread over the runs at one horizon (samples); NEES and coverage of
// the 95 % ellipsoid where the predictor states a covariance.
struct HorizonSpread {
  int horizon = 1;
  // On the common samples (HorizonRun::on_common: those every predictor
  // scored in that run), so that abstaining cannot win the table.
  Spread rmse_3d, max_3d;
  std::vector<double> rmse_3d_runs; // each run's, in run order; 0 where it scored nothing
  // Mean counts over the runs: the samples it scored itself, those every
  // predictor scored (the figures' samples) and those any scored.
  double scored = 0, common = 0, any = 0;
  std::optional<Spread> nees, coverage_95;
  // The fraction of runs whose mean NEES lies inside that run's own 95 %
  // interval (ConsistencyMetrics: for its effective sample count).
  std::optional<double> nees_inside_runs;
  // The Monte Carlo test across the runs (metrics::monte_carlo_nees): the
  // average NEES over the runs at each sample against chi2(M d) / M, where
  // every run states a covariance at this horizon.
  std::optional<metrics::MonteCarloNees> anees;
  // Against the predictor of least mean 3-D RMSE at this horizon (`best`),
  // none for the best itself: across the runs, whose seeds are the
  // replications, the tests of metrics/seed_tests.hpp on the per-run RMSE,
  // Holm-adjusted over the report's table, and the verdict in words; and
  // within the runs, the Diebold-Mariano test (HLN-corrected) of squared 3-D
  // errors over every run's samples both score.
  std::string best;
  std::optional<metrics::SeedTest> across_runs;
  std::string verdict;
  std::optional<metrics::DieboldMariano> vs_best;
};

struct ComparisonRow {
  std::string name, type;
  std::vector<std::string> axes;
  // Per axis, over the runs (MAPE / R2: over the runs that have them).
  std::vector<Spread> mse, rmse, mae, mape, r2;
  Spread rmse_3d, max_3d, fraction_above, step_us; // step_us: each run's mean step time
  // The figures above are on the common samples at horizon 1 (as horizons[0]).
  double scored = 0, common = 0, any = 0;
  std::vector<HorizonSpread> horizons; // every horizon scored, 1 first
  std::optional<PaperValues> paper;
};

struct ComparisonReport {
  std::string name, description;
  int runs = 0;
  double threshold = 0;  // of fraction_above
  std::vector<double> t; // the runs' sample times (every run has the same)
  std::vector<ComparisonRow> rows;
  std::vector<std::string> tuned; // predictors declared tuned (`tune:`), in words
  // What differs run to run, in words ("over flights and noise"); empty: the
  // predictors' seeds only.
  std::string varied;
  // One row per run, predictor and horizon: enough to recompute each test.
  struct RunRow {
    int run = 0;
    std::string predictor;
    int horizon = 1;
    std::uint64_t seed = 0;               // the run's noise and truth seed
    std::optional<double> predictor_seed; // a seeded predictor's
    std::size_t scored = 0, common = 0, any = 0;
    double rmse_3d = 0, max_3d = 0; // on the common samples (NaN: none)
    double own_rmse_3d = 0;         // on its own scored samples
    std::optional<double> coverage_95;
  };
  std::vector<RunRow> per_run;
  // Each run's truth in the horizontal plane (x, y; every sample up to 2000
  // of them), for truths.png: the flights the runs flew.
  std::vector<std::vector<std::pair<double, double>>> truths;
};

// `jobs` runs at a time (0 = one per core); results do not depend on it.
ComparisonReport run_comparison_experiment(const ComparisonExperiment &experiment, int jobs = 0);
// A Markdown table of ours beside the paper's.
std::string comparison_markdown(const ComparisonReport &report);
// table.csv (per predictor and axis), summary.csv (3-D), horizons.csv (per
// predictor and horizon) and table.md.
void write_comparison_report(const ComparisonReport &report,
                             const std::filesystem::path &directory);

} // namespace chaostrack::scenarios
