#pragma once
// YAML text <-> Python objects (dict, list, str, int, float, bool, None), so
// that a scenario as a dict is exactly the YAML format: same keys, and the
// same loader, defaults and messages behind Scenario.from_dict.
#include <pybind11/pybind11.h>

#include <string>

namespace YAML {
class Node;
}

namespace chaostrack::python {

pybind11::object to_python(const YAML::Node &node);
pybind11::object yaml_to_python(const std::string &text);
// Raises TypeError for what YAML cannot hold (naming it).
std::string python_to_yaml(const pybind11::handle &value);

} // namespace chaostrack::python
