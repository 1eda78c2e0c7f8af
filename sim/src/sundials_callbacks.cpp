#include "chaostrack/sim/sundials_callbacks.hpp"

#include "chaostrack/sim/errors.hpp"

#include <fmt/format.h>
#include <nvector/nvector_serial.h>

#include <cmath>
#include <stdexcept>
#include <utility>

namespace chaostrack::sim {

int SundialsCallbacks::rhs_callback(double t, N_Vector y, N_Vector ydot, void *user_data) noexcept {
  auto *self = static_cast<SundialsCallbacks *>(user_data);
  try {
    Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(y), self->dimension);
    Eigen::Map<Eigen::VectorXd> dx(N_VGetArrayPointer(ydot), self->dimension);
    self->rhs(t, x, dx);
    if (!dx.allFinite())
      throw InvalidStateError(fmt::format("right-hand side is not finite at t = {}", t));
    return 0;
  } catch (const InvalidStateError &e) {
    // A trial state outside the model's domain: let the solver retry a
    // smaller step, but keep the first reason in case it never recovers.
    try {
      if (self->domain_violation.empty())
        self->domain_violation = e.what();
      if (self->earlier_violation.empty())
        self->earlier_violation = e.what();
    } catch (...) {
    }
    return 1;
  } catch (...) {
    self->pending = std::current_exception();
    return -1;
  }
}

void SundialsCallbacks::error_handler(int, const char *module, const char *function, char *msg,
                                      void *user_data) noexcept {
  auto *self = static_cast<SundialsCallbacks *>(user_data);
  try {
    self->last_solver_message =
        fmt::format("{}: {}", function ? function : (module ? module : "SUNDIALS"), msg ? msg : "");
  } catch (...) {
    // Allocation failure: the flag itself is still reported.
  }
}

void SundialsCallbacks::clear() {
  pending = nullptr;
  domain_violation.clear();
  earlier_violation.clear();
  last_solver_message.clear();
}

void SundialsCallbacks::rethrow(const std::string &how) {
  if (pending) // the RHS threw something other than a domain violation
    std::rethrow_exception(std::exchange(pending, nullptr));
  if (!domain_violation.empty()) // the solver could not step around the model's domain
    throw InvalidStateError(fmt::format("{} ({})", std::exchange(domain_violation, {}), how));
  if (!earlier_violation.empty())
    throw InvalidStateError(fmt::format("{} (and later {})", earlier_violation, how));
}

void check_solver_options(const char *solver, double relative_tolerance, double absolute_tolerance,
                          long max_steps_per_output) {
  if (!(relative_tolerance > 0.0) || !std::isfinite(relative_tolerance))
    throw std::invalid_argument(fmt::format(
        "{} relative tolerance must be positive and finite, got {}", solver, relative_tolerance));
  if (!(absolute_tolerance > 0.0) || !std::isfinite(absolute_tolerance))
    throw std::invalid_argument(fmt::format(
        "{} absolute tolerance must be positive and finite, got {}", solver, absolute_tolerance));
  if (max_steps_per_output < 1)
    throw std::invalid_argument(
        fmt::format("{} max steps per output must be >= 1, got {}", solver, max_steps_per_output));
}

void check_construction(const char *solver, int dimension, const RhsFunction &rhs) {
  if (dimension < 1)
    throw std::invalid_argument(
        fmt::format("{} state dimension must be >= 1, got {}", solver, dimension));
  if (!rhs)
    throw std::invalid_argument(fmt::format("{} right-hand side function is empty", solver));
}

void check_start(int dimension, double t0, const Eigen::VectorXd &x0) {
  if (x0.size() != dimension)
    throw std::invalid_argument(
        fmt::format("initial state has {} entries, expected {}", x0.size(), dimension));
  if (!x0.allFinite() || !std::isfinite(t0))
    throw std::invalid_argument(fmt::format("initial state or time is not finite at t = {}", t0));
}

void SundialsCallbacks::check_reached(const char *call, double t_reached, double t_out,
                                      const std::string &flag) {
  if (std::abs(t_reached - t_out) <= 1e-9 * std::max(1.0, std::abs(t_out)))
    return;
  const std::string how = fmt::format("{} stopped at t = {} short of {}", call, t_reached, t_out);
  rethrow(how);
  throw SimulationError(fmt::format("{} (flag {})", how, flag));
}

void check_output_time(double t_out, double t) {
  if (!std::isfinite(t_out) || !(t_out > t))
    throw std::invalid_argument(
        fmt::format("output time {} must be finite and after the current time {}", t_out, t));
}

std::string failure_message(const char *call, double t, const std::string &flag_name, int flag,
                            const std::string &solver_message) {
  std::string message = fmt::format("{} failed at t = {}: {} ({})", call, t, flag_name, flag);
  if (!solver_message.empty())
    message += ": " + solver_message;
  return message;
}

} // namespace chaostrack::sim
