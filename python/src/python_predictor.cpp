#include "python_predictor.hpp"

#include "chaostrack/predictor/factory.hpp"

#include <fmt/format.h>
#include <pybind11/numpy.h>

#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>

namespace chaostrack::python {
namespace py = pybind11;

std::string python_error_line(const py::error_already_set &e) {
  std::string what = e.what();
  // pybind11 appends the traceback after the first line: keep "Type: message".
  const auto end = what.find('\n');
  return end == std::string::npos ? what : what.substr(0, end);
}

PythonPredictor::PythonPredictor(py::object object, int dimension, std::string name)
    : object_(std::move(object)), dimension_(dimension), name_(std::move(name)),
      prediction_(dimension) {}

PythonPredictor::~PythonPredictor() {
  py::gil_scoped_acquire gil;
  object_ = py::object();
}

const Eigen::VectorXd *PythonPredictor::step(double t,
                                             const Eigen::Ref<const Eigen::VectorXd> &observation,
                                             bool valid, double t_next) {
  const long sample = samples_++;
  const auto fail = [&](const std::string &why) {
    return std::runtime_error(
        fmt::format("python predictor '{}' at sample {} (t = {}): {}", name_, sample, t, why));
  };
  py::gil_scoped_acquire gil;
  try {
    py::array_t<double> z(dimension_);
    for (int a = 0; a < dimension_; ++a)
      z.mutable_at(a) = observation[a];
    const py::object answer = object_.attr("step")(t, z, valid, t_next);
    if (answer.is_none())
      return nullptr;
    // Any sequence of numbers, numpy arrays included (forcecast: as doubles).
    const auto values =
        py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(answer);
    if (!values || values.ndim() != 1)
      throw fail("step must return None or a sequence of numbers");
    if (values.shape(0) != dimension_)
      throw fail(fmt::format("step returned {} values, expected {}", values.shape(0), dimension_));
    for (int a = 0; a < dimension_; ++a) {
      const double v = values.at(a);
      if (!std::isfinite(v))
        throw fail(fmt::format("step returned a non-finite value ({}) for axis {}", v, a));
      prediction_[a] = v;
    }
    return &prediction_;
  } catch (const py::error_already_set &e) {
    throw fail(python_error_line(e));
  }
}

bool PythonPredictor::insert(double t, const Eigen::Ref<const Eigen::VectorXd> &observation) {
  py::gil_scoped_acquire gil;
  try {
    if (!py::hasattr(object_, "insert"))
      return false;
    py::array_t<double> z(dimension_);
    for (int a = 0; a < dimension_; ++a)
      z.mutable_at(a) = observation[a];
    const py::object answer = object_.attr("insert")(t, z);
    return answer.is_none() || py::bool_(answer);
  } catch (const py::error_already_set &e) {
    throw std::runtime_error(fmt::format("python predictor '{}', late measurement at t = {}: {}",
                                         name_, t, python_error_line(e)));
  }
}

namespace {
std::mutex objects_mutex;
std::map<int, py::object> &objects() {
  static auto *held = new std::map<int, py::object>(); // never destroyed after Python is gone
  return *held;
}
int next_handle = 0;
} // namespace

int HeldObjects::hold(py::object object) {
  const std::lock_guard<std::mutex> lock(objects_mutex);
  objects()[next_handle] = std::move(object);
  handles_.push_back(next_handle);
  return next_handle++;
}

HeldObjects::~HeldObjects() {
  const std::lock_guard<std::mutex> lock(objects_mutex);
  for (int h : handles_)
    objects().erase(h);
}

void register_python_types() {
  predictor::register_predictor_type(
      "python", {"handle"},
      predictor::WholeFactory([](const predictor::Parameters &p, int dimension) {
        py::gil_scoped_acquire gil;
        py::object object;
        {
          const std::lock_guard<std::mutex> lock(objects_mutex);
          const auto it = objects().find(static_cast<int>(p.number("handle", -1)));
          if (it == objects().end())
            throw std::invalid_argument("a 'python' predictor is made by chaostrack.run from an "
                                        "object, not named in a file");
          object = it->second;
        }
        return std::make_unique<PythonPredictor>(object, dimension,
                                                 py::str(object.get_type().attr("__name__")));
      }),
      "a chaostrack.Predictor object passed to chaostrack.run (Python)");
}

} // namespace chaostrack::python
