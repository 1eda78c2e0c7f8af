#pragma once
// What `chaostrack run` writes: metrics.json (schema in scenarios/README.md),
// metrics.csv, trajectory.csv, and a compact table. Every file is written
// under a temporary name and renamed when complete.
#include "chaostrack/scenarios/runner.hpp"

#include <nlohmann/json_fwd.hpp>

#include <filesystem>
#include <iosfwd>

namespace chaostrack::scenarios {

// Expectation outcomes as a JSON array (metrics.json "expectations",
// expectations.json of experiments and sweeps).
nlohmann::json expectations_json(const std::vector<ExpectationOutcome> &outcomes);
nlohmann::json metrics_json(const Scenario &scenario, const RunResult &result);
void write_run_outputs(const Scenario &scenario, const RunResult &result,
                       const std::filesystem::path &directory);
void print_table(std::ostream &out, const RunResult &result);

} // namespace chaostrack::scenarios
