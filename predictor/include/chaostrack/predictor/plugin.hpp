#pragma once
// Run-time plugins: a shared library that registers predictor types in the
// registry of the program that loads it (chaostrack run|sweep|experiment
// --plugin, or `plugins:` in a file). The program exports its symbols, so a
// plugin is built against the headers only (CMake: chaostrack_add_plugin, or
// target chaostrack::plugin) and uses the program's registry, never a copy.
//
// A plugin's source ends with
//   CHAOSTRACK_PLUGIN(register_my_types)
// where `void register_my_types()` calls register_predictor_type or
// predictor_registry().add. The macro exports the ABI version the plugin was
// built for and a registration entry point that lets no exception out.
#include "chaostrack/predictor/factory.hpp"

#include <cstddef>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

namespace chaostrack::predictor {

// Changes whenever what a plugin compiles against changes incompatibly
// (Predictor, ScalarPredictor, Parameters, PredictorType, the registry).
inline constexpr int kPluginAbiVersion = 1;

// A plugin that cannot be loaded: the message names the file and the reason.
// Bad input, as a bad scenario is (an std::invalid_argument).
class PluginError : public std::invalid_argument {
public:
  using std::invalid_argument::invalid_argument;
};

struct LoadedPlugin {
  std::string path;               // as loaded (absolute)
  std::vector<std::string> types; // the predictor types it registered
};

// Loads the shared library at `path` (made absolute), checks its ABI version
// and calls its registration. A file already loaded is not loaded again.
// Throws PluginError: no such file, not a shared library, a symbol it needs is
// missing, not a chaostrack plugin, another ABI version, or its registration
// failed (e.g. a name taken). Thread-safe.
LoadedPlugin load_plugin(const std::string &path);
// Every plugin loaded so far, in loading order.
std::vector<LoadedPlugin> loaded_plugins();
// Off: load_plugin refuses every file (the scenario fuzzer, which must not
// dlopen what it generates).
void allow_plugins(bool allowed);

// The global registry's types and the loaded plugins as they are now, put
// back by restore(): types registered since are removed, plugins loaded since
// forgotten (their libraries stay mapped; loading one again registers its
// types anew), plugins allowed or not as before. For tests, each of which
// leaves the global state as it found it; no removed type may be in use.
class GlobalRegistryState {
public:
  GlobalRegistryState();
  void restore() const;

private:
  PredictorRegistry types_;
  std::vector<LoadedPlugin> plugins_;
  bool allowed_;
};

namespace detail {
template <class F> int register_plugin(F &&f, char *error, std::size_t size) noexcept {
  try {
    f();
    return 0;
  } catch (const std::exception &e) {
    std::snprintf(error, size, "%s", e.what());
  } catch (...) {
    std::snprintf(error, size, "an exception that is not a std::exception");
  }
  return 1;
}
} // namespace detail

} // namespace chaostrack::predictor

#define CHAOSTRACK_PLUGIN(register_function)                                                       \
  extern "C" __attribute__((visibility("default"))) int chaostrack_plugin_abi_version() {          \
    return ::chaostrack::predictor::kPluginAbiVersion;                                             \
  }                                                                                                \
  extern "C" __attribute__((visibility("default"))) int chaostrack_plugin_register(                \
      char *error, std::size_t size) {                                                             \
    return ::chaostrack::predictor::detail::register_plugin(register_function, error, size);       \
  }
