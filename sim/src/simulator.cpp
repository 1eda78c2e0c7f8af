#include "chaostrack/sim/simulator.hpp"

#include "chaostrack/sim/errors.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace chaostrack::sim {
namespace {

// Number of RK4 steps per sample interval; the interval must be a multiple.
int rk4_steps_per_interval(double interval, double step) {
  const double ratio = interval / step;
  const long n = std::lround(ratio);
  if (n < 1 || std::abs(ratio - static_cast<double>(n)) > 1e-9 * ratio)
    throw std::invalid_argument(
        fmt::format("RK4 step {} must divide the sample interval {} into a whole number of steps",
                    step, interval));
  return static_cast<int>(n);
}

// Drives an integrator through the sample grid. `rhs` is autonomous within
// an interval (the controls are frozen there), `before_interval` is called at
// each sample and returns true when the right-hand side changed; after it,
// `done()` true ends the grid at that sample. With `controlled`, every sample
// is a stop time so no step crosses a control change; otherwise CVODE or
// ERKStep interpolates to the sample times (dense output). The rows grow as they are filled, so an
// open-ended grid costs only the samples flown.
template <class Rhs, class BeforeInterval, class CheckState, class Done>
Eigen::MatrixXd integrate(int dim, const Eigen::VectorXd &x0, const SampleGrid &grid,
                          const IntegratorOptions &options, bool controlled, Rhs rhs,
                          BeforeInterval before_interval, CheckState check_state, Done done,
                          IntegrationStatistics &work) {
  Eigen::MatrixXd states(std::min(grid.count, 4096), dim);
  int rows = 1;
  const auto store = [&](int k, const Eigen::VectorXd &x) {
    if (k >= states.rows())
      states.conservativeResize(std::min<Eigen::Index>(grid.count, 2 * states.rows()), dim);
    states.row(k) = x.transpose();
    rows = k + 1;
  };
  Eigen::VectorXd x = x0;
  check_state(grid.time(0), x);
  store(0, x);
  if (options.kind == IntegratorKind::rk4) {
    const int n = rk4_steps_per_interval(grid.interval, options.rk4_step);
    const double h = grid.interval / n;
    double t_step = grid.time(0);
    const auto f = [&](const Eigen::VectorXd &s) {
      Eigen::VectorXd dx(dim);
      rhs(t_step, s, dx);
      return dx;
    };
    for (int k = 1; k < grid.count; ++k) {
      before_interval(k - 1, x);
      if (done())
        break;
      for (int i = 0; i < n; ++i) {
        t_step = grid.time(k - 1) + i * h;
        x = rk4_step(f, x, h);
      }
      work.steps += n;
      work.rhs_evaluations += 4L * n;
      check_state(grid.time(k), x);
      store(k, x);
    }
  } else {
    const auto drive = [&](auto &integrator) {
      integrator.reset(grid.time(0), x);
      for (int k = 1; k < grid.count; ++k) {
        const bool changed = before_interval(k - 1, x);
        if (done())
          break;
        if (changed)
          integrator.reset(grid.time(k - 1), x); // no step reuses history across a control change
        x = integrator.advance_to(grid.time(k), controlled);
        check_state(grid.time(k), x);
        store(k, x);
      }
      const auto s = integrator.statistics();
      work = {s.steps, s.rhs_evaluations, s.restarts};
    };
    const RhsFunction f = [&](double t, const Eigen::Ref<const Eigen::VectorXd> &s,
                              Eigen::Ref<Eigen::VectorXd> dx) { rhs(t, s, dx); };
    if (options.kind == IntegratorKind::erk) {
      ErkIntegrator integrator(dim, f, options.erk);
      drive(integrator);
    } else {
      CvodeIntegrator integrator(dim, f, options.cvode);
      drive(integrator);
    }
  }
  states.conservativeResize(rows, dim);
  return states;
}

} // namespace

const std::vector<std::string> &integrator_methods() {
  static const std::vector<std::string> methods = {"cvode-adams",
                                                   "cvode-bdf",
                                                   "arkode-dormand-prince",
                                                   "arkode-fehlberg",
                                                   "arkode-bogacki-shampine",
                                                   "rk4"};
  return methods;
}

IntegratorOptions integrator_options(const std::string &method, double relative_tolerance,
                                     double absolute_tolerance, double rk4_step) {
  IntegratorOptions o;
  o.cvode.relative_tolerance = o.erk.relative_tolerance = relative_tolerance;
  o.cvode.absolute_tolerance = o.erk.absolute_tolerance = absolute_tolerance;
  o.rk4_step = rk4_step;
  const auto erk = [&](ErkTable table) {
    o.kind = IntegratorKind::erk;
    o.erk.table = table;
  };
  if (method == "cvode-adams")
    o.cvode.method = CvodeMethod::adams_fixed_point;
  else if (method == "cvode-bdf")
    o.cvode.method = CvodeMethod::bdf_dense;
  else if (method == "arkode-dormand-prince")
    erk(ErkTable::dormand_prince_5_4);
  else if (method == "arkode-fehlberg")
    erk(ErkTable::fehlberg_8_7);
  else if (method == "arkode-bogacki-shampine")
    erk(ErkTable::bogacki_shampine_3_2);
  else if (method == "rk4")
    o.kind = IntegratorKind::rk4;
  else {
    std::string list;
    for (const auto &m : integrator_methods())
      list += (list.empty() ? "" : ", ") + m;
    throw std::invalid_argument(
        fmt::format("unknown integrator '{}' (expected one of {})", method, list));
  }
  return o;
}

void IntegratorOptions::validate(double sample_interval) const {
  if (kind == IntegratorKind::cvode) {
    cvode.validate();
    return;
  }
  if (kind == IntegratorKind::erk) {
    erk.validate();
    return;
  }
  if (!std::isfinite(rk4_step) || !(rk4_step > 0.0))
    throw std::invalid_argument(fmt::format("RK4 step must be positive, got {}", rk4_step));
  rk4_steps_per_interval(sample_interval, rk4_step);
}

double sample_time(double t0, double interval, long long k) {
  constexpr double kExact = 9007199254740992.0; // 2^53: integers below it are exact
  double scale = 1;
  for (int places = 0; places <= 9; ++places, scale *= 10) {
    const double a = std::nearbyint(t0 * scale), b = std::nearbyint(interval * scale);
    if (a / scale != t0 || b / scale != interval)
      continue;
    const double sum = a + static_cast<double>(k) * b;
    if (std::abs(a) < kExact && std::abs(static_cast<double>(k) * b) < kExact &&
        std::abs(sum) < kExact)
      return sum / scale; // one rounding, of an exact integer
    break;
  }
  return t0 + static_cast<double>(k) * interval;
}

void SampleGrid::validate() const {
  if (!std::isfinite(t0))
    throw std::invalid_argument(fmt::format("start time must be finite, got {}", t0));
  if (!std::isfinite(interval) || !(interval > 0.0))
    throw std::invalid_argument(
        fmt::format("sample interval must be positive and finite, got {} s", interval));
  if (count < 1)
    throw std::invalid_argument(fmt::format("sample count must be >= 1, got {}", count));
}

Trajectory simulate_uav(const Uav3Dof &model, const Eigen::VectorXd &initial_state,
                        const ControlSchedule &schedule, const SampleGrid &grid,
                        const IntegratorOptions &options, bool until_schedule_ends) {
  grid.validate();
  options.validate(grid.interval);
  if (schedule.empty())
    throw std::invalid_argument("UAV control schedule is empty");
  try {
    model.check_state(grid.t0, initial_state);
  } catch (const InvalidStateError &e) {
    throw std::invalid_argument(fmt::format("initial state: {}", e.what()));
  }
  const double g = model.gravity();
  Trajectory out;
  out.state_names = {"x", "y", "z", "v", "theta", "psi"};
  out.control_names = {"F", "T", "phi"};
  std::vector<UavControl> controls;
  ScheduleCursor cursor(schedule);
  UavControl u{};
  Uav3Dof::ControlTerms terms = model.terms(u);
  const auto before = [&](int k, const Eigen::VectorXd &x) {
    const UavControl next = cursor.control(grid.time(k) - grid.t0, x, g);
    Uav3Dof::check_control(next);
    const bool changed = controls.empty() || next.F != u.F || next.T != u.T || next.phi != u.phi;
    u = next;
    terms = model.terms(u);
    controls.push_back(u);
    return changed;
  };
  const auto rhs = [&](double t, const Eigen::Ref<const Eigen::VectorXd> &x,
                       Eigen::Ref<Eigen::VectorXd> dx) {
    // Trial states outside the domain are rejected (recoverable in CVODE).
    if (Uav3Dof::near_domain_edge(x))
      model.check_state(t, x);
    model.derivative(x, terms, dx);
  };
  const auto check = [&](double t, const Eigen::VectorXd &x) { model.check_state(t, x); };
  // The flight ends at the sample where the last maneuver ends.
  const auto done = [&] { return until_schedule_ends && cursor.finished(); };
  out.states = integrate(Uav3Dof::kStateSize, initial_state, grid, options, true, rhs, before,
                         check, done, out.integration);
  const auto n = static_cast<int>(out.states.rows());
  // The last sample: nothing follows it, so it repeats the control before
  // (its goals still count: the cursor sees its state).
  if (static_cast<int>(controls.size()) < n)
    cursor.control(grid.time(n - 1) - grid.t0, out.states.row(n - 1).transpose(), g);
  if (n == 1) {
    controls.clear();
    before(0, out.states.row(0).transpose());
  }
  controls.resize(n);
  if (n > 1)
    controls[n - 1] = controls[n - 2];
  out.controls.resize(n, 3);
  for (int k = 0; k < n; ++k)
    out.controls.row(k) << controls[k].F, controls[k].T, controls[k].phi;
  out.t.resize(n);
  for (int k = 0; k < n; ++k)
    out.t[k] = grid.time(k);
  out.warnings = cursor.warnings();
  out.unfinished_goal = cursor.unfinished(out.t.back() - grid.t0);
  out.waypoints = cursor.waypoint_passes();
  for (auto &pass : out.waypoints)
    pass.t += grid.t0;
  return out;
}

Trajectory simulate_lorenz(const Lorenz &model, const Eigen::Vector3d &initial_state,
                           const SampleGrid &grid, const IntegratorOptions &options) {
  grid.validate();
  options.validate(grid.interval);
  if (!initial_state.allFinite())
    throw std::invalid_argument("Lorenz initial state is not finite");
  Trajectory out;
  out.state_names = {"x", "y", "z"};
  const auto rhs = [&](double, const Eigen::Ref<const Eigen::VectorXd> &x,
                       Eigen::Ref<Eigen::VectorXd> dx) { model.derivative(x, dx); };
  const auto before = [](int, const Eigen::VectorXd &) { return false; };
  const auto check = [&](double t, const Eigen::VectorXd &x) { model.check_state(t, x); };
  out.states = integrate(
      Lorenz::kStateSize, initial_state, grid, options, false, rhs, before, check,
      [] { return false; }, out.integration);
  out.t.resize(grid.count);
  for (int k = 0; k < grid.count; ++k)
    out.t[k] = grid.time(k);
  return out;
}

} // namespace chaostrack::sim
