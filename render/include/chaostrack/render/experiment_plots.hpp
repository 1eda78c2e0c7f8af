#pragma once
// Plots of a comparison experiment: the Monte Carlo consistency test, each
// predictor's average NEES over the runs against time with the band
// chi2(M d) / M a consistent predictor's ANEES lies in 95 % of the time
// (Bar-Shalom, Li and Kirubarajan 2001, Section 5.4.2), a panel per horizon.
#include "chaostrack/scenarios/experiments/comparison_experiment.hpp"

#include <filesystem>
#include <optional>

namespace chaostrack::render {

// Writes anees.png into `directory` and returns its path; nothing (nullopt)
// if no predictor states a covariance in every run.
std::optional<std::filesystem::path> write_anees_plot(const scenarios::ComparisonReport &report,
                                                      const std::filesystem::path &directory);

} // namespace chaostrack::render
