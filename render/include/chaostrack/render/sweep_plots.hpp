#pragma once
// Plots of a noise sweep: per scenario (and outlier / dropout setting), each
// predictor's median 3-D RMSE and median largest 3-D error against the
// sensor's sigma, with the 10-90 % band over seeds, on log-log-like axes
// (sigma at even spacing, errors on a log scale).
#include "chaostrack/scenarios/sweeps/sweep.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace chaostrack::render {

// Writes <curve group>-rmse.png and <curve group>-max.png into `directory`;
// returns the files written.
std::vector<std::filesystem::path> write_sweep_plots(const scenarios::SweepSummary &summary,
                                                     const std::filesystem::path &directory);

} // namespace chaostrack::render
