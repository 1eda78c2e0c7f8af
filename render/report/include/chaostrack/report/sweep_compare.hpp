#pragma once
// The report room: a regression compare of two sweep folders, from their
// per-case results files (results*.jsonl, chaostrack.sweep/1): per scenario,
// setting, sigma, predictor and horizon, the median 3-D RMSE over the seeds
// on each side, and the seed-level test of the per-seed ratio, paired by
// seed (metrics::seed_test). A change counts only with the test's support: a
// regression is a median beyond the tolerance whose paired t test on the log
// ratios says worse at 5 %; with fewer than 5 common seeds, or every seed
// the same ratio, it is "not measured", never a pass by default.
#include "chaostrack/report/compare.hpp"

#include <filesystem>

namespace chaostrack::report {

// Whether `folder` holds a sweep's results (a results*.jsonl of chaostrack.sweep/1).
bool is_sweep_folder(const std::filesystem::path &folder);

// Throws std::invalid_argument for a folder without a sweep's results, a
// torn or foreign line (naming the file and line), or a metric other than
// rmse_3d at a horizon (options.metrics: "rmse_3d", "rmse_3d@hN").
CompareReport compare_sweeps(const std::filesystem::path &now, const std::filesystem::path &base,
                             const CompareOptions &options);

} // namespace chaostrack::report
