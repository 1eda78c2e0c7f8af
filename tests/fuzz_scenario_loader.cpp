// libFuzzer target: any input either parses or is refused with a
// ScenarioError; anything else (a crash, another exception, a sanitizer
// report) is a bug. Whatever parses must save and load back to the same
// scenario (its saved form a fixed point): otherwise the fuzzer aborts.
#include "chaostrack/predictor/plugin.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {
[[noreturn]] void bug(const char *what, const std::string &detail) {
  std::fprintf(stderr, "fuzz: %s\n%s\n", what, detail.c_str());
  std::abort();
}
} // namespace

extern "C" int LLVMFuzzerInitialize(int *, char ***) {
  chaostrack::predictor::allow_plugins(false); // never dlopen a generated path
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  using namespace chaostrack::scenarios;
  const std::string text(reinterpret_cast<const char *>(data), size);
  Scenario scenario;
  try {
    scenario = parse_scenario(text, "fuzz.yaml", ".");
  } catch (const ScenarioError &) {
    return 0; // refused with a clear message: fine
  }
  const std::string saved = save_scenario(scenario);
  Scenario again;
  try {
    again = parse_scenario(saved, "saved.yaml", ".");
  } catch (const ScenarioError &e) {
    bug("a scenario that loads does not load back after saving",
        std::string(e.what()) + "\n" + saved);
  }
  if (save_scenario(again) != saved || !(again.predictors == scenario.predictors) ||
      again.name != scenario.name || again.seed != scenario.seed)
    bug("a saved scenario loads back different", saved + "\n---\n" + save_scenario(again));
  return 0;
}
