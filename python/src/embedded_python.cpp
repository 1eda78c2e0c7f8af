#include "chaostrack/python/embedded_python.hpp"

#include "define_module.hpp"
#include "package_source.hpp"
#include "python_predictor.hpp"

#include <fmt/format.h>
#include <pybind11/embed.h>

#include <optional>
#include <stdexcept>

// The embedded copy of _chaostrack: the bindings over this executable's own
// libraries, so a type a file registers is one the command's runs can make.
PYBIND11_EMBEDDED_MODULE(_chaostrack, m) { chaostrack::python::define_module(m); }

namespace chaostrack::python {
namespace py = pybind11;
namespace fs = std::filesystem;

struct EmbeddedPython::State {
  std::optional<py::scoped_interpreter> interpreter;
  std::optional<py::gil_scoped_release> released; // destroyed first: the GIL back
};

namespace {

void start(std::optional<py::scoped_interpreter> &interpreter) {
  PyConfig config;
  PyConfig_InitIsolatedConfig(&config);
  config.isolated = 0;
  config.use_environment = 1;         // PYTHONPATH: the user's own modules
  config.install_signal_handlers = 0; // Ctrl-C stays the command's
  config.buffered_stdio = 0;          // its prints in order with the command's
  // The prefix (standard library, dist-packages) follows from the program's
  // path; unset, Python would look for "python3" on PATH, maybe another one.
  const PyStatus status =
      PyConfig_SetBytesString(&config, &config.program_name, generated::kPythonExecutable);
  if (PyStatus_Exception(status)) {
    PyConfig_Clear(&config);
    throw std::runtime_error("--python: cannot configure the interpreter");
  }
  interpreter.emplace(&config, 0, nullptr, false);
}

// `import chaostrack` (and chaostrack._chaostrack) resolve to this
// executable's bindings and the package source compiled in.
void install_package() {
  py::dict modules = py::module_::import("sys").attr("modules");
  modules["chaostrack._chaostrack"] = py::module_::import("_chaostrack");
  py::object package = py::module_::import("types").attr("ModuleType")("chaostrack");
  package.attr("__path__") = py::list();
  package.attr("__package__") = "chaostrack";
  package.attr("__file__") = "chaostrack/__init__.py";
  modules["chaostrack"] = package;
  const py::module_ builtins = py::module_::import("builtins");
  builtins.attr("exec")(
      builtins.attr("compile")(generated::kPackageSource, "chaostrack/__init__.py", "exec"),
      package.attr("__dict__"));
}

// ", line N" of the innermost frame in `file` of what was raised, if any.
std::string line_in(const py::error_already_set &e, const fs::path &file) {
  try {
    const py::object realpath = py::module_::import("os.path").attr("realpath");
    const py::object wanted = realpath(file.string());
    std::string where;
    for (const py::handle frame : py::module_::import("traceback").attr("extract_tb")(e.trace()))
      if (realpath(frame.attr("filename")).equal(wanted))
        where = fmt::format(", line {}", frame.attr("lineno").cast<long>());
    return where;
  } catch (const py::error_already_set &) {
    return {}; // the message alone, then
  }
}

void run_file(const fs::path &file) {
  if (!fs::is_regular_file(file))
    throw std::invalid_argument(fmt::format("--python {}: no such file", file.string()));
  try {
    const fs::path absolute = fs::absolute(file);
    // Its own folder first on the path, as `python3 FILE.py` has it.
    py::module_::import("sys").attr("path").attr("insert")(0, absolute.parent_path().string());
    py::module_::import("runpy").attr("run_path")(absolute.string(),
                                                  py::arg("run_name") = file.stem().string());
  } catch (py::error_already_set &e) {
    const std::string where = line_in(e, fs::absolute(file));
    throw std::invalid_argument(
        fmt::format("--python {}{}: {}", file.string(), where, python_error_line(e)));
  }
}

} // namespace

EmbeddedPython::EmbeddedPython(const std::vector<fs::path> &files)
    : state_(std::make_unique<State>()) {
  if (Py_IsInitialized())
    throw std::logic_error("EmbeddedPython: an interpreter is running already");
  start(state_->interpreter);
  try {
    install_package();
  } catch (const py::error_already_set &e) {
    throw std::runtime_error(
        fmt::format("--python: the chaostrack package does not load: {}", python_error_line(e)));
  }
  for (const auto &file : files)
    run_file(file);
  state_->released.emplace();
}

EmbeddedPython::~EmbeddedPython() = default;

} // namespace chaostrack::python
