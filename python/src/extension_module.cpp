// _chaostrack as an extension module: `import chaostrack` from Python.
#include "define_module.hpp"

PYBIND11_MODULE(_chaostrack, m) { chaostrack::python::define_module(m); }
