#pragma once
// What the C callbacks of the SUNDIALS integrators (CVODE, ARKODE) share:
// the right-hand side, the exception it raised (kept and rethrown once the
// solver has returned: none may cross the C boundary), the first domain
// violation of a call and the solver's last message.
#include <Eigen/Core>

#include <exception>
#include <functional>
#include <string>

#include <sundials/sundials_nvector.h>

namespace chaostrack::sim {

// dx/dt = f(t, x). May throw: InvalidStateError marks a trial state outside the
// model's domain (recoverable: the solver retries with a smaller step where it
// can); anything else stops the integration and is rethrown from advance_to().
using RhsFunction = std::function<void(double t, const Eigen::Ref<const Eigen::VectorXd> &x,
                                       Eigen::Ref<Eigen::VectorXd> dxdt)>;

struct SundialsCallbacks {
  int dimension = 0;
  RhsFunction rhs;
  std::exception_ptr pending;      // raised inside the RHS callback
  std::string domain_violation;    // first InvalidStateError of the current call
  std::string earlier_violation;   // the first since the last reset (clear())
  std::string last_solver_message; // last message the solver reported

  // user_data: the SundialsCallbacks. 0 ok, 1 a domain violation, -1 an exception.
  static int rhs_callback(double t, N_Vector y, N_Vector ydot, void *user_data) noexcept;
  // Keeps the solver's text for the exception instead of letting it print.
  static void error_handler(int code, const char *module, const char *function, char *msg,
                            void *user_data) noexcept;
  void clear();
  // After a failed solver call: rethrows the RHS's exception, or throws
  // InvalidStateError for a domain violation the solver could not step
  // around (`how`: how it stopped, e.g. "CVode stopped with CV_ERR_FAILURE"),
  // in this call or an earlier one since the reset (a solver can creep up to
  // the domain's edge and fail only later); returns if neither happened.
  void rethrow(const std::string &how);
  // After a call that succeeded (`flag`): a solver that gave up quietly
  // short of t_out failed too (rethrow's error first, else SimulationError).
  void check_reached(const char *call, double t_reached, double t_out, const std::string &flag);
};

// The checks both wrappers make (std::invalid_argument naming the value),
// `solver` naming it ("CVODE", "ARKODE").
void check_solver_options(const char *solver, double relative_tolerance, double absolute_tolerance,
                          long max_steps_per_output);
void check_construction(const char *solver, int dimension, const RhsFunction &rhs);
void check_start(int dimension, double t0, const Eigen::VectorXd &x0);
void check_output_time(double t_out, double t);
// A failed call's SimulationError text: the call, the time, the flag and
// the solver's last message.
std::string failure_message(const char *call, double t, const std::string &flag_name, int flag,
                            const std::string &solver_message);

} // namespace chaostrack::sim
