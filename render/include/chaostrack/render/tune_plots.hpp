#pragma once
// The convergence of a tuning (chaostrack tune): each evaluation's objective
// in the order made, and the best so far.
#include "chaostrack/scenarios/run/tuning.hpp"

#include <filesystem>

namespace chaostrack::render {

// Writes the plot to `path` (PNG). Failed evaluations are left out.
void write_tune_plot(const scenarios::TuneReport &report, const std::filesystem::path &path);

} // namespace chaostrack::render
