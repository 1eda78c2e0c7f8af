#include "chaostrack/sim/erk_integrator.hpp"

#include "chaostrack/sim/errors.hpp"

#include <arkode/arkode_erkstep.h>
#include <fmt/format.h>
#include <nvector/nvector_serial.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <utility>

namespace chaostrack::sim {
namespace {

std::string flag_name(int flag) {
  char *name = ERKStepGetReturnFlagName(flag); // malloc'd by SUNDIALS
  std::string result = name ? name : "unknown flag";
  std::free(name);
  return result;
}

ARKODE_ERKTableID table_id(ErkTable table) {
  switch (table) {
  case ErkTable::fehlberg_8_7:
    return ARKODE_FEHLBERG_13_7_8;
  case ErkTable::bogacki_shampine_3_2:
    return ARKODE_BOGACKI_SHAMPINE_4_2_3;
  default:
    return ARKODE_DORMAND_PRINCE_7_4_5;
  }
}

} // namespace

void ErkOptions::validate() const {
  check_solver_options("ARKODE", relative_tolerance, absolute_tolerance, max_steps_per_output);
}

void ErkIntegrator::NVectorDeleter::operator()(N_Vector v) const { N_VDestroy(v); }
void ErkIntegrator::ErkMemDeleter::operator()(void *mem) const { ERKStepFree(&mem); }

ErkIntegrator::ErkIntegrator(int dimension, RhsFunction rhs, ErkOptions options)
    : dimension_(dimension), callbacks_{dimension, std::move(rhs), nullptr, {}, {}, {}},
      options_(options), x_(std::max(dimension, 1)) {
  check_construction("ARKODE", dimension, callbacks_.rhs);
  options_.validate();
  y_.reset(N_VNew_Serial(dimension, context_));
  if (!y_)
    throw SimulationError("N_VNew_Serial failed to allocate the ARKODE state vector");
  // One pass per stage sum (N_VLinearCombination) instead of one call per
  // term: on the UAV's 6 states the calls, not the arithmetic, are the cost.
  if (N_VEnableFusedOps_Serial(y_.get(), SUNTRUE) != 0)
    throw SimulationError("N_VEnableFusedOps_Serial failed");
  x_.setZero();
}

ErkIntegrator::~ErkIntegrator() = default;

void ErkIntegrator::check(int flag, const char *call, double t) const {
  if (flag < 0)
    throw SimulationError(
        failure_message(call, t, flag_name(flag), flag, callbacks_.last_solver_message));
}

void ErkIntegrator::reset(double t0, const Eigen::VectorXd &x0) {
  check_start(dimension_, t0, x0);
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(y_.get()), dimension_) = x0;
  callbacks_.clear();
  if (!erk_mem_) {
    erk_mem_.reset(ERKStepCreate(&SundialsCallbacks::rhs_callback, t0, y_.get(), context_));
    if (!erk_mem_)
      throw SimulationError("ERKStepCreate failed");
    void *mem = erk_mem_.get();
    check(ERKStepSetErrHandlerFn(mem, &SundialsCallbacks::error_handler, &callbacks_),
          "ERKStepSetErrHandlerFn", t0);
    check(ERKStepSetUserData(mem, &callbacks_), "ERKStepSetUserData", t0);
    check(ERKStepSStolerances(mem, options_.relative_tolerance, options_.absolute_tolerance),
          "ERKStepSStolerances", t0);
    check(ERKStepSetTableNum(mem, table_id(options_.table)), "ERKStepSetTableNum", t0);
    check(ERKStepSetMaxNumSteps(mem, options_.max_steps_per_output), "ERKStepSetMaxNumSteps", t0);
  } else {
    finished_ = statistics();
    ++finished_.restarts;
    check(ERKStepReset(erk_mem_.get(), t0, y_.get()), "ERKStepReset", t0);
  }
  baseline_ = counters();
  t_ = t0;
  x_ = x0;
  fresh_ = true;
}

const Eigen::VectorXd &ErkIntegrator::advance_to(double t_out, bool stop) {
  if (!erk_mem_)
    throw std::logic_error("ErkIntegrator::advance_to called before reset");
  check_output_time(t_out, t_);
  void *mem = erk_mem_.get();
  if (stop)
    check(ERKStepSetStopTime(mem, t_out), "ERKStepSetStopTime", t_);
  if (fresh_) // the first step after a (re)start: try the whole interval, not ARKODE's estimate
    check(ERKStepSetInitStep(mem, t_out - t_), "ERKStepSetInitStep", t_);
  fresh_ = false;
  double t_reached = t_;
  callbacks_.domain_violation.clear();
  const int flag = ERKStepEvolve(mem, t_out, y_.get(), &t_reached, ARK_NORMAL);
  if (flag < 0) {
    callbacks_.rethrow("ERKStepEvolve stopped with " + flag_name(flag));
    check(flag, "ERKStepEvolve", t_reached);
  }
  callbacks_.check_reached("ERKStepEvolve", t_reached, t_out, flag_name(flag));
  callbacks_.domain_violation.clear();
  t_ = t_out; // the stop time (or the interpolated output) is t_out up to rounding
  x_ = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(y_.get()), dimension_);
  return x_;
}

ErkIntegrator::Statistics ErkIntegrator::counters() const {
  Statistics s;
  if (!erk_mem_)
    return s;
  void *mem = erk_mem_.get();
  check(ERKStepGetNumSteps(mem, &s.steps), "ERKStepGetNumSteps", t_);
  check(ERKStepGetNumRhsEvals(mem, &s.rhs_evaluations), "ERKStepGetNumRhsEvals", t_);
  check(ERKStepGetNumErrTestFails(mem, &s.error_test_failures), "ERKStepGetNumErrTestFails", t_);
  return s;
}

ErkIntegrator::Statistics ErkIntegrator::statistics() const {
  const Statistics now = counters();
  Statistics total = finished_;
  total.steps += now.steps - baseline_.steps;
  total.rhs_evaluations += now.rhs_evaluations - baseline_.rhs_evaluations;
  total.error_test_failures += now.error_test_failures - baseline_.error_test_failures;
  return total;
}

} // namespace chaostrack::sim
