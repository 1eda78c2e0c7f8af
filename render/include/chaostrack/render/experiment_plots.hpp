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

// Writes truths.png into `directory`: each run's truth in the horizontal
// plane, a colour per run, so that a reader sees whether the runs flew one
// flight or many. Nothing (nullopt) for one-axis truths.
std::optional<std::filesystem::path> write_truths_plot(const scenarios::ComparisonReport &report,
                                                       const std::filesystem::path &directory);

} // namespace chaostrack::render
