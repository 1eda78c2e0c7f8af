// --python FILE.py: the files run in the interpreter this executable embeds,
// where it was built with the Python module (CHAOSTRACK_PYTHON_MODULE).
#include "cli_common.hpp"

#ifdef CHAOSTRACK_HAVE_EMBEDDED_PYTHON
#include "chaostrack/python/embedded_python.hpp"
#endif

namespace chaostrack::cli {

std::shared_ptr<void> load_python_files(const std::vector<std::string> &paths) {
  if (paths.empty())
    return nullptr;
#ifdef CHAOSTRACK_HAVE_EMBEDDED_PYTHON
  return std::make_shared<python::EmbeddedPython>(
      std::vector<std::filesystem::path>(paths.begin(), paths.end()));
#else
  throw std::invalid_argument("--python: this chaostrack was built without Python (configure "
                              "with -DCHAOSTRACK_PYTHON_MODULE=ON: pybind11-dev, python3-dev)");
#endif
}

} // namespace chaostrack::cli
