#pragma once
// The run room: what a tracker's run writes (schema in scenarios/README.md
// "A tracker's outputs"): metrics.json with its "tracking" part,
// metrics.csv (a row per tracker), detections.csv (the detection file
// format, so the same scans can be tracked again, here or by another tool),
// truths.csv, tracks.csv, gospa.csv, scenario.resolved.yaml; and its table.
// Every file is written under a temporary name and renamed when complete.
#include "chaostrack/scenarios/run/tracking_run.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <iosfwd>

namespace chaostrack::scenarios {

// `expectations`: the outcomes of the scenario's `expect:` (expectations_json), or [].
nlohmann::json tracking_json(const TrackingResult &result,
                             const nlohmann::json &expectations = nlohmann::json::array());
void write_tracking_outputs(const TrackingResult &result, const std::filesystem::path &directory,
                            const nlohmann::json &expectations = nlohmann::json::array());
void print_tracking_table(std::ostream &out, const TrackingResult &result);

} // namespace chaostrack::scenarios
