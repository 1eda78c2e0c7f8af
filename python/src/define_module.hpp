#pragma once
// The contents of the module _chaostrack, which the package chaostrack
// (python/chaostrack/__init__.py) wraps.
#include <pybind11/pybind11.h>

namespace chaostrack::python {
void define_module(pybind11::module_ &m);
// A tracker's run (tracking_bindings.cpp): the class TrackingResult.
void define_tracking(pybind11::module_ &m);
} // namespace chaostrack::python
