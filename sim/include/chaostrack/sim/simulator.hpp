#pragma once
// Truth trajectories: the models integrated to exact sample times.
#include "chaostrack/sim/cvode_integrator.hpp"
#include "chaostrack/sim/erk_integrator.hpp"
#include "chaostrack/sim/maneuver.hpp"
#include "chaostrack/sim/models.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace chaostrack::sim {

enum class IntegratorKind {
  cvode, // CVODE, Adams or BDF (cvode.method)
  erk,   // ARKODE's ERKStep (erk.table): no history, so a restart costs nothing
  rk4    // fixed-step classical RK4, only to reproduce the paper's Lorenz data
};

struct IntegratorOptions {
  IntegratorKind kind = IntegratorKind::cvode;
  CvodeOptions cvode;
  ErkOptions erk;
  double rk4_step = 0.02; // must divide the sample interval
  void validate(double sample_interval) const;
};

// The integrators by name (scenarios' `integrator: {method}`, `chaostrack
// simulate --integrator`): cvode-adams, cvode-bdf, arkode-dormand-prince
// (5(4)), arkode-fehlberg (8(7)), rk4.
const std::vector<std::string> &integrator_methods();
// The options of a method with these tolerances (CVODE, ARKODE) and RK4
// step; throws std::invalid_argument naming an unknown method and the known.
IntegratorOptions integrator_options(const std::string &method, double relative_tolerance,
                                     double absolute_tolerance, double rk4_step);

// t0 + k * interval, computed, not accumulated, and where t0 and interval
// are decimals of at most 9 places, as the double nearest the decimal sum:
// 51 * 0.2 is 10.200000000000001 in doubles, but (0 + 51 * 2) / 10 is 10.2,
// so outputs print the time a reader expects.
double sample_time(double t0, double interval, long long k);

// Samples k = 0..N-1 at t_k = sample_time(t0, interval, k).
struct SampleGrid {
  double t0 = 0.0;
  double interval = 0.2;
  int count = 300;
  void validate() const;
  double time(int k) const { return sample_time(t0, interval, k); }
};

// The integrator's work for one trajectory (RK4: its steps, 4 evaluations each).
struct IntegrationStatistics {
  long steps = 0, rhs_evaluations = 0, restarts = 0;
};

struct Trajectory {
  std::vector<std::string> state_names;   // columns of `states`
  std::vector<std::string> control_names; // columns of `controls` (empty for Lorenz)
  std::vector<double> t;
  Eigen::MatrixXd states;                     // one row per sample
  Eigen::MatrixXd controls;                   // controls applied from t_k to t_{k+1}
  std::vector<std::string> warnings;          // a maneuver's goal not reached in its time
  std::optional<std::string> unfinished_goal; // the flight ended flying to a goal
  std::vector<WaypointPass> waypoints;        // how each waypoint of a route was flown
  IntegrationStatistics integration;
  std::size_t size() const { return t.size(); }
  Eigen::Vector3d position(std::size_t k) const { return states.row(k).head<3>().transpose(); }
};

// Integrates the UAV through the schedule; controls are computed at each
// sample (ScheduleCursor: durations and goals) and held until the next.
// With `until_schedule_ends`, the flight stops at the sample where the last
// maneuver ends (grid.count is then the most it may take). Throws
// InvalidStateError or SimulationError naming the time if the flight leaves
// the model's domain.
Trajectory simulate_uav(const Uav3Dof &model, const Eigen::VectorXd &initial_state,
                        const ControlSchedule &schedule, const SampleGrid &grid,
                        const IntegratorOptions &options = {}, bool until_schedule_ends = false);

Trajectory simulate_lorenz(const Lorenz &model, const Eigen::Vector3d &initial_state,
                           const SampleGrid &grid, const IntegratorOptions &options = {});

// One classical RK4 step of size h for dx/dt = f(x) (autonomous).
template <class F> Eigen::VectorXd rk4_step(const F &f, const Eigen::VectorXd &x, double h) {
  const Eigen::VectorXd k1 = f(x);
  const Eigen::VectorXd k2 = f(x + (h / 2) * k1);
  const Eigen::VectorXd k3 = f(x + (h / 2) * k2);
  const Eigen::VectorXd k4 = f(x + h * k3);
  return x + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4);
}

} // namespace chaostrack::sim
