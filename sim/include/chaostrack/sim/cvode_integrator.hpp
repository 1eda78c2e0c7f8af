#pragma once
// RAII wrapper of SUNDIALS CVODE over an Eigen state vector.
#include "chaostrack/sim/sundials_callbacks.hpp"

#include <Eigen/Core>

#include <memory>

#include <sundials/sundials_context.hpp>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>
#include <sundials/sundials_nvector.h>

namespace chaostrack::sim {

enum class CvodeMethod {
  bdf_dense,        // BDF, Newton iteration with the dense direct linear solver
  adams_fixed_point // Adams-Moulton with the (Anderson-free) fixed-point solver
};

// Defaults: both models are non-stiff, so Adams with fixed-point iteration;
// 1e-8 keeps the truth's integration error near 1e-5 m at 1 km, far below any
// sensor noise studied (see the benchmark for the cost of tighter settings).
struct CvodeOptions {
  CvodeMethod method = CvodeMethod::adams_fixed_point;
  double relative_tolerance = 1e-8;
  double absolute_tolerance = 1e-8;
  long max_steps_per_output = 100000;
  void validate() const; // throws std::invalid_argument
};

class CvodeIntegrator {
public:
  CvodeIntegrator(int dimension, RhsFunction rhs, CvodeOptions options = {});
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator &) = delete;
  CvodeIntegrator &operator=(const CvodeIntegrator &) = delete;

  // (Re)starts the integration at (t0, x0); call it whenever the right-hand
  // side changes discontinuously (a control change) so no history is reused.
  void reset(double t0, const Eigen::VectorXd &x0);
  // Integrates to t_out and returns the state there. With `stop` (the
  // default) t_out is a stop time, so no internal step crosses it: needed when
  // the RHS changes at t_out. Without it CVODE may step past t_out and
  // interpolate back, which is cheaper for smooth autonomous systems.
  const Eigen::VectorXd &advance_to(double t_out, bool stop = true);

  double time() const { return t_; }
  const Eigen::VectorXd &state() const { return x_; }
  // Work counters summed over every reset of this integrator.
  struct Statistics {
    long steps = 0, rhs_evaluations = 0, nonlinear_iterations = 0, error_test_failures = 0,
         restarts = 0;
  };
  Statistics statistics() const;

private:
  void check(int flag, const char *call, double t) const;
  Statistics current_run() const;

  struct NVectorDeleter {
    void operator()(N_Vector v) const;
  };
  struct MatrixDeleter {
    void operator()(SUNMatrix m) const;
  };
  struct LinearSolverDeleter {
    void operator()(SUNLinearSolver s) const;
  };
  struct NonlinearSolverDeleter {
    void operator()(SUNNonlinearSolver s) const;
  };
  struct CvodeMemDeleter {
    void operator()(void *mem) const;
  };

  int dimension_;
  SundialsCallbacks callbacks_; // the CVODE user data
  CvodeOptions options_;
  sundials::Context context_; // declared first: destroyed after every object using it
  std::unique_ptr<std::remove_pointer_t<N_Vector>, NVectorDeleter> y_;
  std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter> matrix_;
  std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter> linear_solver_;
  std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinearSolverDeleter>
      nonlinear_solver_;
  std::unique_ptr<void, CvodeMemDeleter> cvode_mem_;
  Eigen::VectorXd x_;
  double t_ = 0.0;
  bool initialised_ = false;
  Statistics finished_; // counters of the runs before the last reset
};

} // namespace chaostrack::sim
