#pragma once
// A predictor written in Python, run by the C++ run loop: each step takes the
// GIL and calls the object's step(t, z, valid, t_next), then, if it has them,
// covariance() (of that prediction) and forecast(times) (the horizons beyond
// the next sample); a late measurement its insert(t, z); the sensor's stated
// measurement covariance its measurement_covariance(R); a radar's raw
// reading its raw_reading(reading). What it raises or
// returns wrong ends the run with one message (never a crash).
#include "chaostrack/predictor/predictor.hpp"

#include <pybind11/pybind11.h>

#include <string>
#include <vector>

namespace chaostrack::python {

class PythonPredictor final : public predictor::Predictor {
public:
  // `object` is referenced (the GIL must be held here).
  PythonPredictor(pybind11::object object, int dimension, std::string name);
  ~PythonPredictor() override; // takes the GIL to release the object
  int dimension() const override { return dimension_; }
  const Eigen::VectorXd *step(double t, const Eigen::Ref<const Eigen::VectorXd> &observation,
                              bool valid, double t_next) override;
  // insert(t, z): taken unless it returns False; none without the method.
  bool insert(double t, const Eigen::Ref<const Eigen::VectorXd> &observation) override;
  // covariance(): None or d x d, asked after each step that predicted.
  const Eigen::MatrixXd *covariance() const override;
  // forecast(times): None, or one entry per time, each a mean (d numbers) or
  // {"mean": ..., "covariance": d x d}; covariances for all times or none.
  bool forecast(const std::vector<double> &times, predictor::Forecast &out) override;
  // measurement_covariance(R): the d x d covariance of the measurement the
  // next step() or insert() gets (a radar's); taken unless it returns False.
  bool set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) override;
  // raw_reading(reading): a radar's reading of the measurement the next
  // step() or insert() gets, as a dict (sensor, site, range, azimuth,
  // elevation, range_rate or None, and their sigmas; metres, radians, m/s);
  // taken unless it returns False. Without the method the predictor gets none.
  bool takes_raw_readings() const override { return has_raw_reading_method_; }
  bool set_raw_reading(const predictor::RawReading &reading) override;
  // estimate(): None or d numbers, its filtered estimate at the last step's
  // t (a tracker's track estimate), asked after each step.
  const Eigen::VectorXd *estimate() const override;

private:
  std::runtime_error failure(const std::string &what, const std::string &why) const;
  pybind11::object object_;
  int dimension_;
  std::string name_;
  Eigen::VectorXd prediction_;
  Eigen::MatrixXd covariance_;
  bool has_covariance_ = false;
  Eigen::VectorXd estimate_;
  bool has_estimate_ = false;
  // Looked up once (the GIL is held at construction), not at every step.
  bool has_covariance_method_, has_forecast_method_, has_measurement_covariance_method_,
      has_estimate_method_, has_raw_reading_method_;
  long samples_ = 0;
  double t_ = 0;
};

// "ValueError: bad value" from the Python error being handled: its last line.
std::string python_error_line(const pybind11::error_already_set &e);

// Type "python" (key "handle"): the Python objects of one run, by handle,
// held until it ends (then released, the GIL held). Runs in several Python
// threads each release only their own.
class HeldObjects {
public:
  HeldObjects() = default;
  HeldObjects(const HeldObjects &) = delete;
  HeldObjects &operator=(const HeldObjects &) = delete;
  ~HeldObjects();
  int hold(pybind11::object object); // its handle
private:
  std::vector<int> handles_;
};
void register_python_types();

} // namespace chaostrack::python
