#pragma once
// A predictor written in Python, run by the C++ run loop: each step takes the
// GIL and calls the object's step(t, z, valid, t_next), a late measurement its
// insert(t, z) if it has one. What it raises or returns wrong ends the run
// with one message (never a crash).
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

private:
  pybind11::object object_;
  int dimension_;
  std::string name_;
  Eigen::VectorXd prediction_;
  long samples_ = 0;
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
