#include "python_predictor.hpp"

#include "chaostrack/predictor/factory.hpp"

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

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

namespace {

// A sequence of `n` finite numbers (numpy arrays too), or why not.
Eigen::VectorXd numbers(const py::handle &value, Eigen::Index n, const std::string &what) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!a || a.ndim() != 1 || a.shape(0) != n)
    throw std::invalid_argument(fmt::format("{} must be {} numbers", what, n));
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    v[i] = a.at(i);
    if (!std::isfinite(v[i]))
      throw std::invalid_argument(fmt::format("{} holds a non-finite value ({})", what, v[i]));
  }
  return v;
}

// A d x d matrix of finite numbers (nested sequences or a 2-D array).
Eigen::MatrixXd square(const py::handle &value, Eigen::Index d, const std::string &what) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!a || a.ndim() != 2 || a.shape(0) != d || a.shape(1) != d)
    throw std::invalid_argument(fmt::format("{} must be {} x {} numbers", what, d, d));
  Eigen::MatrixXd m(d, d);
  for (Eigen::Index r = 0; r < d; ++r)
    for (Eigen::Index c = 0; c < d; ++c) {
      m(r, c) = a.at(r, c);
      if (!std::isfinite(m(r, c)))
        throw std::invalid_argument(fmt::format("{} holds a non-finite value ({})", what, m(r, c)));
    }
  return m;
}

} // namespace

PythonPredictor::PythonPredictor(py::object object, int dimension, std::string name)
    : object_(std::move(object)), dimension_(dimension), name_(std::move(name)),
      prediction_(dimension), covariance_(dimension, dimension),
      has_covariance_method_(py::hasattr(object_, "covariance")),
      has_forecast_method_(py::hasattr(object_, "forecast")),
      has_measurement_covariance_method_(py::hasattr(object_, "measurement_covariance")),
      has_estimate_method_(py::hasattr(object_, "estimate")),
      has_raw_reading_method_(py::hasattr(object_, "raw_reading")) {}

std::runtime_error PythonPredictor::failure(const std::string &what, const std::string &why) const {
  return std::runtime_error(fmt::format("python predictor '{}' at sample {} (t = {}), {}: {}",
                                        name_, samples_ - 1, t_, what, why));
}

PythonPredictor::~PythonPredictor() {
  py::gil_scoped_acquire gil;
  object_ = py::object();
}

const Eigen::VectorXd *PythonPredictor::step(double t,
                                             const Eigen::Ref<const Eigen::VectorXd> &observation,
                                             bool valid, double t_next) {
  const long sample = samples_++;
  t_ = t;
  has_covariance_ = false;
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
  } catch (const py::error_already_set &e) {
    throw fail(python_error_line(e));
  }
  has_estimate_ = false;
  if (has_estimate_method_) {
    try {
      const py::object e = object_.attr("estimate")();
      if (!e.is_none()) {
        estimate_ = numbers(e, dimension_, "its estimate()");
        has_estimate_ = true;
      }
    } catch (const py::error_already_set &e) {
      throw failure("estimate()", python_error_line(e));
    } catch (const std::invalid_argument &e) {
      throw failure("estimate()", e.what());
    }
  }
  if (!has_covariance_method_)
    return &prediction_;
  try {
    const py::object c = object_.attr("covariance")();
    if (!c.is_none()) {
      covariance_ = square(c, dimension_, "its covariance()");
      has_covariance_ = true;
    }
  } catch (const py::error_already_set &e) {
    throw failure("covariance()", python_error_line(e));
  } catch (const std::invalid_argument &e) {
    throw failure("covariance()", e.what());
  }
  return &prediction_;
}

const Eigen::VectorXd *PythonPredictor::estimate() const {
  return has_estimate_ ? &estimate_ : nullptr;
}

const Eigen::MatrixXd *PythonPredictor::covariance() const {
  return has_covariance_ ? &covariance_ : nullptr;
}

bool PythonPredictor::forecast(const std::vector<double> &times, predictor::Forecast &out) {
  if (!has_forecast_method_)
    return false; // without the GIL: nothing to ask
  py::gil_scoped_acquire gil;
  try {
    const py::object answer = object_.attr("forecast")(py::cast(times));
    if (answer.is_none())
      return false;
    if (!py::isinstance<py::sequence>(answer) || py::len(answer) != times.size())
      throw std::invalid_argument(
          fmt::format("it must return None or {} entries, one per time", times.size()));
    const auto T = static_cast<Eigen::Index>(times.size());
    out.mean.resize(dimension_, T);
    out.covariance.clear();
    const py::sequence entries = answer;
    for (Eigen::Index j = 0; j < T; ++j) {
      const py::object entry = entries[static_cast<std::size_t>(j)];
      const std::string which = fmt::format("entry {} (t = {})", j, times[j]);
      if (entry.is_none())
        return false; // no prediction at one of the times: none is scored
      if (py::isinstance<py::dict>(entry)) {
        const py::dict d = entry;
        if (!d.contains("mean"))
          throw std::invalid_argument(which + " is a dict without \"mean\"");
        out.mean.col(j) = numbers(d["mean"], dimension_, which + "'s mean");
        const bool has = d.contains("covariance") && !d["covariance"].is_none();
        if (j > 0 && has != !out.covariance.empty())
          throw std::invalid_argument("covariances must be given for every time or none");
        if (has)
          out.covariance.push_back(square(d["covariance"], dimension_, which + "'s covariance"));
      } else {
        if (!out.covariance.empty())
          throw std::invalid_argument("covariances must be given for every time or none");
        out.mean.col(j) = numbers(entry, dimension_, which);
      }
    }
    return true;
  } catch (const py::error_already_set &e) {
    throw failure("forecast()", python_error_line(e));
  } catch (const std::invalid_argument &e) {
    throw failure("forecast()", e.what());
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

bool PythonPredictor::set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) {
  if (!has_measurement_covariance_method_)
    return false; // without the GIL: nothing to tell
  py::gil_scoped_acquire gil;
  try {
    py::array_t<double> r({dimension_, dimension_});
    for (int a = 0; a < dimension_; ++a)
      for (int b = 0; b < dimension_; ++b)
        r.mutable_at(a, b) = R(a, b);
    const py::object answer = object_.attr("measurement_covariance")(r);
    return answer.is_none() || py::bool_(answer);
  } catch (const py::error_already_set &e) {
    throw std::runtime_error(fmt::format("python predictor '{}', measurement_covariance(): {}",
                                         name_, python_error_line(e)));
  }
}

bool PythonPredictor::set_raw_reading(const predictor::RawReading &r) {
  if (!has_raw_reading_method_)
    return false;
  py::gil_scoped_acquire gil;
  try {
    py::dict d;
    d["sensor"] = r.sensor;
    py::array_t<double> site(3);
    for (int a = 0; a < 3; ++a)
      site.mutable_at(a) = r.site[a];
    d["site"] = site;
    d["range"] = r.range;
    d["azimuth"] = r.azimuth;
    d["elevation"] = r.elevation;
    d["range_rate"] = r.range_rate ? py::object(py::float_(*r.range_rate)) : py::none();
    d["range_sigma"] = r.range_sigma;
    d["azimuth_sigma"] = r.azimuth_sigma;
    d["elevation_sigma"] = r.elevation_sigma;
    d["range_rate_sigma"] =
        r.range_rate_sigma ? py::object(py::float_(*r.range_rate_sigma)) : py::none();
    const py::object answer = object_.attr("raw_reading")(d);
    return answer.is_none() || py::bool_(answer);
  } catch (const py::error_already_set &e) {
    throw std::runtime_error(
        fmt::format("python predictor '{}', raw_reading(): {}", name_, python_error_line(e)));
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
