// The only file compiled with the build's absolute paths (tools/CMakeLists.txt),
// so that a compiler cache serves the rest of the CLI to a clone elsewhere.
#include "cli_common.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <stdexcept>

namespace chaostrack::cli {

namespace fs = std::filesystem;

fs::path shipped_directory() {
  if (const char *env = std::getenv("CHAOSTRACK_SCENARIOS"))
    return env;
  for (const fs::path &p :
       {fs::path(CHAOSTRACK_SOURCE_SCENARIOS), fs::path(CHAOSTRACK_INSTALLED_SCENARIOS)})
    if (fs::is_directory(p))
      return p;
  throw std::runtime_error(fmt::format("no shipped scenarios found in {} or {}; set "
                                       "CHAOSTRACK_SCENARIOS",
                                       CHAOSTRACK_SOURCE_SCENARIOS,
                                       CHAOSTRACK_INSTALLED_SCENARIOS));
}

} // namespace chaostrack::cli
