// libFuzzer target for sweep files: any input either loads or is refused
// with a ScenarioError; anything else (a crash, another exception, a
// sanitizer report) is a bug. The input is written beside copies of two
// shipped scenarios (turn-30.yaml, random-maneuvers-radar.yaml), which the
// seeds name; what loads must have its cases in order and within the
// sweep's scenarios and predictors.
#include "chaostrack/predictor/plugin.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/sweeps/sweep.hpp"
#include "test_paths.hpp"

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace {
fs::path dir;

[[noreturn]] void bug(const std::string &what) {
  std::fprintf(stderr, "fuzz: %s\n", what.c_str());
  std::abort();
}
} // namespace

extern "C" int LLVMFuzzerInitialize(int *, char ***) {
  chaostrack::predictor::allow_plugins(false); // never dlopen a generated path
  dir = fs::temp_directory_path() / ("chaostrack-fuzz-sweep-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const char *name : {"turn-30.yaml", "random-maneuvers-radar.yaml"})
    fs::copy_file(chaostrack::test::shipped_scenarios() / name, dir / name,
                  fs::copy_options::overwrite_existing);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  using namespace chaostrack::scenarios;
  {
    std::ofstream out(dir / "sweep.yaml", std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(size));
  }
  Sweep sweep;
  try {
    sweep = load_sweep(dir / "sweep.yaml");
  } catch (const ScenarioError &) {
    return 0; // refused with a clear message: fine
  }
  for (std::size_t i = 0; i < sweep.cases.size(); ++i) {
    const auto &c = sweep.cases[i];
    if (c.id != static_cast<int>(i) || c.scenario < 0 ||
        c.scenario >= static_cast<int>(sweep.scenarios.size()) || c.predictor < 0 ||
        c.predictor >= static_cast<int>(sweep.predictors.size()))
      bug("a loaded sweep has a case out of order or out of its lists");
  }
  return 0;
}
