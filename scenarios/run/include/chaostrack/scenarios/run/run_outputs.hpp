#pragma once
// The run room: its outputs, what `chaostrack run` writes: metrics.json
// (schema in scenarios/README.md), metrics.csv, trajectory.csv, a compact
// table, and a suite's summary.csv. Every file is written under a temporary
// name and renamed when complete.
#include "chaostrack/scenarios/run/runner.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <iosfwd>

namespace chaostrack::scenarios {

// `expectations` is metrics.json's "expectations": the outcomes of the
// scenario's expectations on this run, judged by the expectations room
// (expectations_json(evaluate_expectations(scenario, result))), or [].
nlohmann::json metrics_json(const Scenario &scenario, const RunResult &result,
                            const nlohmann::json &expectations);
// A CSV field, quoted if it must be (RFC 4180).
std::string csv_field(const std::string &text);
// A predictor's parameters as JSON (a mixture's members as objects).
nlohmann::json parameters_object(const predictor::Parameters &parameters);
// The folder made, then its metrics.json and scenario.resolved.yaml (a
// single-target run's and a tracker's alike).
void write_run_header(const std::filesystem::path &directory, const nlohmann::json &metrics,
                      const std::string &name, const Scenario &resolved);
void write_run_outputs(const Scenario &scenario, const RunResult &result,
                       const nlohmann::json &expectations, const std::filesystem::path &directory);
void print_table(std::ostream &out, const RunResult &result);
// A suite's summary.csv: the metrics.csv of each run folder, in order, under
// one header (written whole or not at all).
void write_suite_summary(const std::filesystem::path &file,
                         const std::vector<std::filesystem::path> &run_directories);

} // namespace chaostrack::scenarios
