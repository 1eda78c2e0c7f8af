#pragma once
// Python files run inside the chaostrack command (--python FILE.py), so that
// the predictor types they register with chaostrack.register_predictor are
// known to run, sweep, experiment and predictors like built-in ones.
#include <filesystem>
#include <memory>
#include <vector>

namespace chaostrack::python {

// Starts the interpreter the module is built for (CHAOSTRACK_PYTHON, never
// whatever python3 is first on PATH), makes `import chaostrack` this
// executable's own bindings (one predictor registry, not a second copy), and
// runs each file as a module named after its stem: code under
// `if __name__ == "__main__":` does not run. The GIL is released until
// destruction, so runs on any thread may take it. Throws std::invalid_argument
// naming the file and line of what a file raised. One per process.
class EmbeddedPython {
public:
  explicit EmbeddedPython(const std::vector<std::filesystem::path> &files);
  ~EmbeddedPython(); // Python's own exit: atexit handlers, buffers flushed
  EmbeddedPython(const EmbeddedPython &) = delete;
  EmbeddedPython &operator=(const EmbeddedPython &) = delete;

private:
  struct State;
  std::unique_ptr<State> state_;
};

} // namespace chaostrack::python
