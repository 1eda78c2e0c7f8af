#pragma once
// The scenario file tests' probe: what parsing a scenario says is wrong.
#include "chaostrack/scenarios/file/scenario.hpp"

#include "test_paths.hpp"

#include <string>

namespace chaostrack::test {

// The ScenarioError message of `yaml` read as "s.yaml" (its files relative
// to tests/), or "(no error)".
inline std::string scenario_error_of(const std::string &yaml) {
  try {
    scenarios::parse_scenario(yaml, "s.yaml", test_data());
  } catch (const scenarios::ScenarioError &e) {
    return e.what();
  }
  return "(no error)";
}

} // namespace chaostrack::test
