// A plugin built for another ABI version: refused before its registration runs.
#include <chaostrack/predictor/plugin.hpp>

#include <stdexcept>

extern "C" __attribute__((visibility("default"))) int chaostrack_plugin_abi_version() {
  return chaostrack::predictor::kPluginAbiVersion + 1;
}
extern "C" __attribute__((visibility("default"))) int chaostrack_plugin_register(char *,
                                                                                 std::size_t) {
  throw std::logic_error("the registration of a plugin of another ABI must not run");
}
