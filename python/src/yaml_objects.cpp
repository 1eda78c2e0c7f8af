#include "yaml_objects.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

namespace chaostrack::python {
namespace py = pybind11;

namespace {

// A plain scalar as YAML 1.2's core schema reads it: null, bool, int, float
// or str. Quoted scalars stay strings.
py::object scalar(const YAML::Node &node) {
  const std::string &s = node.Scalar();
  if (node.Tag() == "!")
    return py::str(s);
  if (s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL")
    return py::none();
  if (s == "true" || s == "True" || s == "TRUE")
    return py::bool_(true);
  if (s == "false" || s == "False" || s == "FALSE")
    return py::bool_(false);
  try {
    std::size_t used = 0;
    const long long v = std::stoll(s, &used, 10);
    if (used == s.size())
      return py::int_(v);
  } catch (const std::exception &) {
  }
  double d = 0;
  if (YAML::convert<double>::decode(node, d))
    return py::float_(d);
  return py::str(s);
}

void emit(YAML::Emitter &out, const py::handle &value) {
  if (value.is_none()) {
    out << YAML::Null;
  } else if (py::isinstance<py::bool_>(value)) {
    out << value.cast<bool>();
  } else if (py::isinstance<py::int_>(value)) {
    out << value.cast<long long>();
  } else if (py::isinstance<py::float_>(value)) {
    const double d = value.cast<double>();
    if (std::isnan(d))
      out << ".nan";
    else if (std::isinf(d))
      out << (d > 0 ? ".inf" : "-.inf");
    else
      out << YAML::Precision(17) << d;
  } else if (py::isinstance<py::str>(value)) {
    out << YAML::DoubleQuoted << value.cast<std::string>();
  } else if (py::isinstance<py::dict>(value)) {
    out << YAML::BeginMap;
    for (const auto &[k, v] : value.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k))
        throw py::type_error("scenario keys must be strings, got " +
                             py::repr(k).cast<std::string>());
      out << YAML::Key << k.cast<std::string>() << YAML::Value;
      emit(out, v);
    }
    out << YAML::EndMap;
  } else if (py::isinstance<py::sequence>(value)) {
    out << YAML::Flow << YAML::BeginSeq;
    for (const auto &v : value.cast<py::sequence>())
      emit(out, v);
    out << YAML::EndSeq;
  } else if (py::hasattr(value, "__float__")) { // numpy scalars
    emit(out, py::float_(value.cast<double>()));
  } else {
    throw py::type_error("a scenario holds dicts, lists, strings, numbers, booleans and None, "
                         "not " +
                         py::repr(value).cast<std::string>());
  }
}

} // namespace

py::object to_python(const YAML::Node &node) {
  switch (node.Type()) {
  case YAML::NodeType::Map: {
    py::dict d;
    for (const auto &kv : node)
      d[py::str(kv.first.Scalar())] = to_python(kv.second);
    return std::move(d);
  }
  case YAML::NodeType::Sequence: {
    py::list l;
    for (const auto &v : node)
      l.append(to_python(v));
    return std::move(l);
  }
  case YAML::NodeType::Scalar:
    return scalar(node);
  default:
    return py::none();
  }
}

py::object yaml_to_python(const std::string &text) { return to_python(YAML::Load(text)); }

std::string python_to_yaml(const py::handle &value) {
  YAML::Emitter out;
  emit(out, value);
  return out.c_str();
}

} // namespace chaostrack::python
