#include "test_paths.hpp"

#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

namespace chaostrack::test {
namespace fs = std::filesystem;

namespace {

fs::path from_environment(const char *name) {
  const char *value = std::getenv(name);
  return value && *value ? fs::path(value) : fs::path();
}

fs::path executable_dir() { return fs::read_symlink("/proc/self/exe").parent_path(); }

// The build's CMakeCache.txt (one folder up) names the checkout it builds.
fs::path source_from_cache() {
  const fs::path cache = executable_dir().parent_path() / "CMakeCache.txt";
  std::ifstream in(cache);
  const std::string key = "chaostrack_SOURCE_DIR:STATIC=";
  for (std::string line; std::getline(in, line);)
    if (line.compare(0, key.size(), key) == 0)
      return line.substr(key.size());
  throw std::runtime_error("the tests' files: CHAOSTRACK_SOURCE_DIR is not set and " +
                           cache.string() + " names no chaostrack_SOURCE_DIR");
}

} // namespace

fs::path source_dir() {
  static const fs::path dir = [] {
    const fs::path given = from_environment("CHAOSTRACK_SOURCE_DIR");
    return given.empty() ? source_from_cache() : given;
  }();
  return dir;
}

fs::path test_binary_dir() {
  static const fs::path dir = [] {
    const fs::path given = from_environment("CHAOSTRACK_TEST_BINARY_DIR");
    return given.empty() ? executable_dir() : given;
  }();
  return dir;
}

fs::path shipped_scenarios() { return source_dir() / "scenarios" / "shipped"; }
fs::path test_data() { return source_dir() / "tests"; }
fs::path plugin_line_fit() { return test_binary_dir() / "line_fit.so"; }
fs::path test_plugins() { return test_binary_dir() / "test-plugins"; }

} // namespace chaostrack::test
