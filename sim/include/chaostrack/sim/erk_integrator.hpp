#pragma once
// RAII wrapper of SUNDIALS ARKODE's ERKStep (explicit Runge-Kutta with an
// embedded error estimate) over an Eigen state vector, with CvodeIntegrator's
// interface. An explicit one-step method carries no history, so a restart at
// a control change costs only the first step's size estimate, where CVODE
// starts again at order 1.
#include "chaostrack/sim/sundials_callbacks.hpp"

#include <Eigen/Core>

#include <memory>

#include <sundials/sundials_context.hpp>
#include <sundials/sundials_nvector.h>

namespace chaostrack::sim {

// The embedded pairs offered (ARKODE's tables; order of the step, then of
// the estimate): Dormand-Prince 5(4) (7 stages, first same as last; the
// pair of MATLAB's ode45 and SciPy's RK45) by default, the cheapest at the
// UAV's accuracy target (sim/README.md); Fehlberg 8(7) (13 stages). Not
// Verner 6(5): SUNDIALS 6.4.1's ARKODE_VERNER_8_5_6 measured less accurate
// than Dormand-Prince at every tolerance on x'' = -x (0.21 m against 0.002 m
// over 60 s at 1e-6) and failing its error test after restarts.
// bogacki_shampine_3_2: SciPy's RK23 tableau (3rd order, 2nd-order embedding).
enum class ErkTable { dormand_prince_5_4, fehlberg_8_7, bogacki_shampine_3_2 };

struct ErkOptions {
  ErkTable table = ErkTable::dormand_prince_5_4;
  double relative_tolerance = 1e-8;
  double absolute_tolerance = 1e-8;
  long max_steps_per_output = 100000;
  void validate() const; // throws std::invalid_argument
};

class ErkIntegrator {
public:
  ErkIntegrator(int dimension, RhsFunction rhs, ErkOptions options = {});
  ~ErkIntegrator();
  ErkIntegrator(const ErkIntegrator &) = delete;
  ErkIntegrator &operator=(const ErkIntegrator &) = delete;

  // (Re)starts at (t0, x0); call it whenever the right-hand side changes
  // discontinuously (a control change).
  void reset(double t0, const Eigen::VectorXd &x0);
  // Integrates to t_out and returns the state there. With `stop` (default)
  // t_out is a stop time no step crosses; without it ERKStep may step past
  // and interpolate back (its dense output), cheaper for smooth systems.
  const Eigen::VectorXd &advance_to(double t_out, bool stop = true);

  double time() const { return t_; }
  const Eigen::VectorXd &state() const { return x_; }
  struct Statistics {
    long steps = 0, rhs_evaluations = 0, error_test_failures = 0, restarts = 0;
  };
  Statistics statistics() const; // summed over every reset

private:
  void check(int flag, const char *call, double t) const;
  Statistics counters() const; // ERKStep's own, as it reports them now

  struct NVectorDeleter {
    void operator()(N_Vector v) const;
  };
  struct ErkMemDeleter {
    void operator()(void *mem) const;
  };

  int dimension_;
  SundialsCallbacks callbacks_; // the ERKStep user data
  ErkOptions options_;
  sundials::Context context_; // declared before the objects using it: destroyed after them
  std::unique_ptr<std::remove_pointer_t<N_Vector>, NVectorDeleter> y_;
  std::unique_ptr<void, ErkMemDeleter> erk_mem_;
  Eigen::VectorXd x_;
  double t_ = 0.0;
  bool fresh_ = false; // reset, not yet advanced
  // statistics() = finished_ + (counters() - baseline_): right for ERKStep
  // whether a reset zeroes its counters or keeps them.
  Statistics finished_, baseline_;
};

} // namespace chaostrack::sim
