#include "chaostrack/sim/cvode_integrator.hpp"

#include "chaostrack/sim/errors.hpp"

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <fmt/format.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_linearsolver.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <utility>

namespace chaostrack::sim {
namespace {

std::string flag_name(int flag) {
  char *name = CVodeGetReturnFlagName(flag); // malloc'd by SUNDIALS
  std::string result = name ? name : "unknown flag";
  std::free(name);
  return result;
}

} // namespace

void CvodeOptions::validate() const {
  check_solver_options("CVODE", relative_tolerance, absolute_tolerance, max_steps_per_output);
}

void CvodeIntegrator::NVectorDeleter::operator()(N_Vector v) const { N_VDestroy(v); }
void CvodeIntegrator::MatrixDeleter::operator()(SUNMatrix m) const { SUNMatDestroy(m); }
void CvodeIntegrator::LinearSolverDeleter::operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
void CvodeIntegrator::NonlinearSolverDeleter::operator()(SUNNonlinearSolver s) const {
  SUNNonlinSolFree(s);
}
void CvodeIntegrator::CvodeMemDeleter::operator()(void *mem) const { CVodeFree(&mem); }

CvodeIntegrator::CvodeIntegrator(int dimension, RhsFunction rhs, CvodeOptions options)
    : dimension_(dimension), callbacks_{dimension, std::move(rhs), nullptr, {}, {}, {}},
      options_(options), x_(std::max(dimension, 1)) {
  check_construction("CVODE", dimension, callbacks_.rhs);
  options_.validate();
  y_.reset(N_VNew_Serial(dimension, context_));
  if (!y_)
    throw SimulationError("N_VNew_Serial failed to allocate the CVODE state vector");
  const int lmm = options_.method == CvodeMethod::bdf_dense ? CV_BDF : CV_ADAMS;
  cvode_mem_.reset(CVodeCreate(lmm, context_));
  if (!cvode_mem_)
    throw SimulationError("CVodeCreate failed");
  x_.setZero();
}

CvodeIntegrator::~CvodeIntegrator() = default;

void CvodeIntegrator::check(int flag, const char *call, double t) const {
  if (flag < 0)
    throw SimulationError(
        failure_message(call, t, flag_name(flag), flag, callbacks_.last_solver_message));
}

void CvodeIntegrator::reset(double t0, const Eigen::VectorXd &x0) {
  check_start(dimension_, t0, x0);
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(y_.get()), dimension_) = x0;
  void *mem = cvode_mem_.get();
  if (!initialised_) {
    check(CVodeSetErrHandlerFn(mem, &SundialsCallbacks::error_handler, &callbacks_),
          "CVodeSetErrHandlerFn", t0);
    check(CVodeInit(mem, &SundialsCallbacks::rhs_callback, t0, y_.get()), "CVodeInit", t0);
    check(CVodeSetUserData(mem, &callbacks_), "CVodeSetUserData", t0);
    check(CVodeSStolerances(mem, options_.relative_tolerance, options_.absolute_tolerance),
          "CVodeSStolerances", t0);
    check(CVodeSetMaxNumSteps(mem, options_.max_steps_per_output), "CVodeSetMaxNumSteps", t0);
    if (options_.method == CvodeMethod::bdf_dense) {
      matrix_.reset(SUNDenseMatrix(dimension_, dimension_, context_));
      if (!matrix_)
        throw SimulationError("SUNDenseMatrix failed");
      linear_solver_.reset(SUNLinSol_Dense(y_.get(), matrix_.get(), context_));
      if (!linear_solver_)
        throw SimulationError("SUNLinSol_Dense failed");
      check(CVodeSetLinearSolver(mem, linear_solver_.get(), matrix_.get()), "CVodeSetLinearSolver",
            t0);
    } else {
      nonlinear_solver_.reset(SUNNonlinSol_FixedPoint(y_.get(), 0, context_));
      if (!nonlinear_solver_)
        throw SimulationError("SUNNonlinSol_FixedPoint failed");
      check(CVodeSetNonlinearSolver(mem, nonlinear_solver_.get()), "CVodeSetNonlinearSolver", t0);
    }
    initialised_ = true;
  } else {
    finished_ = statistics();
    ++finished_.restarts;
    check(CVodeReInit(mem, t0, y_.get()), "CVodeReInit", t0);
  }
  t_ = t0;
  x_ = x0;
  callbacks_.clear();
}

const Eigen::VectorXd &CvodeIntegrator::advance_to(double t_out, bool stop) {
  if (!initialised_)
    throw std::logic_error("CvodeIntegrator::advance_to called before reset");
  check_output_time(t_out, t_);
  void *mem = cvode_mem_.get();
  if (stop)
    check(CVodeSetStopTime(mem, t_out), "CVodeSetStopTime", t_);
  double t_reached = t_;
  callbacks_.domain_violation.clear();
  const int flag = CVode(mem, t_out, y_.get(), &t_reached, CV_NORMAL);
  if (flag < 0) {
    callbacks_.rethrow("CVode stopped with " + flag_name(flag));
    check(flag, "CVode", t_reached);
  }
  callbacks_.check_reached("CVode", t_reached, t_out, flag_name(flag));
  callbacks_.domain_violation.clear();
  t_ = t_out; // the stop time is hit exactly; t_reached equals it up to rounding
  x_ = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(y_.get()), dimension_);
  return x_;
}

CvodeIntegrator::Statistics CvodeIntegrator::current_run() const {
  Statistics s;
  if (!initialised_)
    return s;
  void *mem = cvode_mem_.get();
  check(CVodeGetNumSteps(mem, &s.steps), "CVodeGetNumSteps", t_);
  check(CVodeGetNumRhsEvals(mem, &s.rhs_evaluations), "CVodeGetNumRhsEvals", t_);
  check(CVodeGetNumNonlinSolvIters(mem, &s.nonlinear_iterations), "CVodeGetNumNonlinSolvIters", t_);
  check(CVodeGetNumErrTestFails(mem, &s.error_test_failures), "CVodeGetNumErrTestFails", t_);
  return s;
}

CvodeIntegrator::Statistics CvodeIntegrator::statistics() const {
  const Statistics now = current_run();
  Statistics total = finished_;
  total.steps += now.steps;
  total.rhs_evaluations += now.rhs_evaluations;
  total.nonlinear_iterations += now.nonlinear_iterations;
  total.error_test_failures += now.error_test_failures;
  return total;
}

} // namespace chaostrack::sim
