#include "chaostrack/predictor/plugin.hpp"

#include <fmt/format.h>

#include <cxxabi.h>
#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>

namespace chaostrack::predictor {
namespace {

namespace fs = std::filesystem;

struct Plugins {
  std::recursive_mutex mutex; // a registration may load another plugin
  std::vector<LoadedPlugin> loaded;
  bool allowed = true;
};

Plugins &plugins() {
  static Plugins p;
  return p;
}

std::string demangled(const std::string &symbol) {
  int status = 0;
  std::unique_ptr<char, void (*)(void *)> name(
      abi::__cxa_demangle(symbol.c_str(), nullptr, nullptr, &status), std::free);
  return status == 0 && name ? name.get() : symbol;
}

// dlerror() says "PATH: reason"; the reason, in the user's terms.
std::string open_failure(const std::string &path, std::string why) {
  if (why.compare(0, path.size() + 2, path + ": ") == 0)
    why.erase(0, path.size() + 2);
  const std::string undefined = "undefined symbol: ";
  if (why.compare(0, undefined.size(), undefined) == 0)
    return fmt::format("a symbol it needs is missing: {} (built against another chaostrack, or "
                       "linked against a library this program lacks?)",
                       demangled(why.substr(undefined.size())));
  if (why.find("invalid ELF header") != std::string::npos ||
      why.find("file too short") != std::string::npos)
    return fmt::format("not a shared library ({})", why);
  return why;
}

template <class F> F symbol(void *handle, const char *name) {
  return reinterpret_cast<F>(dlsym(handle, name));
}

} // namespace

LoadedPlugin load_plugin(const std::string &given) {
  Plugins &state = plugins();
  const std::lock_guard<std::recursive_mutex> lock(state.mutex);
  const auto fail = [&](const std::string &why) {
    return PluginError(fmt::format("plugin {}: {}", given, why));
  };
  if (!state.allowed)
    throw fail("plugins are switched off here");
  std::error_code ec;
  if (!fs::exists(given, ec))
    throw fail("no such file");
  if (!fs::is_regular_file(given, ec))
    throw fail("not a file");
  const std::string path = fs::canonical(given, ec).string();
  if (ec)
    throw fail(ec.message());
  for (const auto &p : state.loaded)
    if (p.path == path)
      return p;

  dlerror();
  void *handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char *why = dlerror();
    throw fail(open_failure(path, why ? why : "dlopen failed"));
  }
  const auto abi = symbol<int (*)()>(handle, "chaostrack_plugin_abi_version");
  const auto registration =
      symbol<int (*)(char *, std::size_t)>(handle, "chaostrack_plugin_register");
  if (!abi || !registration) {
    dlclose(handle);
    throw fail(fmt::format("not a chaostrack plugin: it exports no {} (does its source end with "
                           "CHAOSTRACK_PLUGIN(...)?)",
                           abi ? "chaostrack_plugin_register" : "chaostrack_plugin_abi_version"));
  }
  if (const int version = abi(); version != kPluginAbiVersion) {
    dlclose(handle);
    throw fail(fmt::format("built for plugin ABI version {}, this chaostrack loads version {}: "
                           "rebuild it against this chaostrack",
                           version, kPluginAbiVersion));
  }
  const auto before = predictor_types();
  char error[1024] = {};
  const int status = registration(error, sizeof error);
  LoadedPlugin loaded{path, {}};
  for (const auto &name : predictor_types())
    if (!before.count(name))
      loaded.types.push_back(name);
  // Never closed from here on: types it registered run its code.
  if (status != 0)
    throw fail(fmt::format("its registration failed: {}", error));
  if (loaded.types.empty())
    throw fail("it registered no predictor type");
  state.loaded.push_back(loaded);
  return loaded;
}

std::vector<LoadedPlugin> loaded_plugins() {
  Plugins &state = plugins();
  const std::lock_guard<std::recursive_mutex> lock(state.mutex);
  return state.loaded;
}

void allow_plugins(bool allowed) {
  Plugins &state = plugins();
  const std::lock_guard<std::recursive_mutex> lock(state.mutex);
  state.allowed = allowed;
}

GlobalRegistryState::GlobalRegistryState() : types_(predictor_registry()) {
  Plugins &state = plugins();
  const std::lock_guard<std::recursive_mutex> lock(state.mutex);
  plugins_ = state.loaded;
  allowed_ = state.allowed;
}

void GlobalRegistryState::restore() const {
  Plugins &state = plugins();
  const std::lock_guard<std::recursive_mutex> lock(state.mutex);
  predictor_registry() = types_;
  state.loaded = plugins_;
  state.allowed = allowed_;
}

} // namespace chaostrack::predictor
