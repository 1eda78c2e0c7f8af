#pragma once
// The tracking room: the probabilistic data association (PDA) update of a
// Kalman-family track from every detection in its gate (Bar-Shalom, Daum and
// Huang 2009, "The probabilistic data association filter", IEEE Control
// Systems 29(6), Eqs. (25)-(37)). With S = H P H^T + R, nu_i = z_i - H x and
// N_i the Gaussian density of nu_i under S, detection i is the target's with
//   beta_i = Pd N_i / (lambda (1 - Pd Pg) + Pd sum_j N_j),
// and none is with beta_0 = lambda (1 - Pd Pg) / (the same), lambda the
// clutter density (false alarms per unit volume of measurement space; the
// form multiplied through by lambda, so lambda = 0 is no clutter). Then
//   x+ = x + K nu,  nu = sum_i beta_i nu_i,  K = P H^T S^-1,
//   P+ = beta_0 P + (1 - beta_0) (P - K S K^T)
//        + K (sum_i beta_i nu_i nu_i^T - nu nu^T) K^T.
// With Pd = 1, no clutter and one detection it is the Kalman update.
#include <Eigen/Core>

#include <vector>

namespace chaostrack::predictor::tracking {

struct PdaParameters {
  double detection_probability = 0.9; // Pd, in (0, 1]
  double gate_probability = 1; // Pg: the share of the target's detections the gate keeps, (0, 1]
  double clutter_density = 0;  // lambda, >= 0
  void validate() const;       // throws std::invalid_argument naming the value
};

struct PdaUpdate {
  Eigen::VectorXd state;
  Eigen::MatrixXd covariance;
  double beta_none = 0;     // beta_0: no detection is the target's
  std::vector<double> beta; // beta_i per detection given
};

// The update of state x (covariance P) by the gated `detections` through the
// measurement matrix H with noise R. Throws std::invalid_argument for
// dimensions that do not fit or an S that is not positive definite.
PdaUpdate pda_update(const Eigen::VectorXd &x, const Eigen::MatrixXd &P, const Eigen::MatrixXd &H,
                     const Eigen::MatrixXd &R, const std::vector<Eigen::VectorXd> &detections,
                     const PdaParameters &parameters);

// The same update with the association weights given (JPDA's): beta[i] for
// detections[i], beta_none for none; they sum to 1.
PdaUpdate pda_combine(const Eigen::VectorXd &x, const Eigen::MatrixXd &P, const Eigen::MatrixXd &H,
                      const Eigen::MatrixXd &R, const std::vector<Eigen::VectorXd> &detections,
                      const std::vector<double> &beta, double beta_none);

} // namespace chaostrack::predictor::tracking
