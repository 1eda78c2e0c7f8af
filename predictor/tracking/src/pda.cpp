#include "chaostrack/predictor/tracking/pda.hpp"

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor::tracking {
namespace {

// S = H P H^T + R and its factor, after the shapes are checked.
Eigen::LLT<Eigen::MatrixXd> innovation(const Eigen::VectorXd &x, const Eigen::MatrixXd &P,
                                       const Eigen::MatrixXd &H, const Eigen::MatrixXd &R,
                                       const std::vector<Eigen::VectorXd> &detections,
                                       Eigen::MatrixXd &S) {
  const auto n = x.size(), m = H.rows();
  if (P.rows() != n || P.cols() != n || H.cols() != n || R.rows() != m || R.cols() != m)
    throw std::invalid_argument(
        fmt::format("PDA: a state of {} with P {}x{}, H {}x{} and R {}x{} do not fit", n, P.rows(),
                    P.cols(), H.rows(), H.cols(), R.rows(), R.cols()));
  for (const auto &z : detections)
    if (z.size() != m)
      throw std::invalid_argument(
          fmt::format("PDA: a detection of {} values for a measurement of {}", z.size(), m));
  S = H * P * H.transpose() + R;
  Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("PDA: the innovation covariance is not positive definite");
  return llt;
}

// The update given S, its factor and the weights (pda_combine, pda_update).
PdaUpdate combine(const Eigen::VectorXd &x, const Eigen::MatrixXd &P, const Eigen::MatrixXd &H,
                  const Eigen::MatrixXd &S, const Eigen::LLT<Eigen::MatrixXd> &llt,
                  const std::vector<Eigen::VectorXd> &detections, const std::vector<double> &beta,
                  double beta_none) {
  const Eigen::MatrixXd K = llt.solve(H * P).transpose(); // P H^T S^-1 (S, P symmetric)
  const auto m = H.rows();
  const Eigen::VectorXd predicted = H * x;
  Eigen::VectorXd combined = Eigen::VectorXd::Zero(m);
  Eigen::MatrixXd spread = Eigen::MatrixXd::Zero(m, m);
  for (std::size_t i = 0; i < detections.size(); ++i) {
    const Eigen::VectorXd nu = detections[i] - predicted;
    combined += beta[i] * nu;
    spread += beta[i] * nu * nu.transpose();
  }
  spread -= combined * combined.transpose();
  PdaUpdate out;
  out.beta = beta;
  out.beta_none = beta_none;
  out.state = x + K * combined;
  const Eigen::MatrixXd updated = P - K * S * K.transpose();
  out.covariance = beta_none * P + (1 - beta_none) * updated + K * spread * K.transpose();
  out.covariance = (0.5 * (out.covariance + out.covariance.transpose())).eval();
  return out;
}

} // namespace

void PdaParameters::validate() const {
  if (!(detection_probability > 0 && detection_probability <= 1))
    throw std::invalid_argument(fmt::format("PDA: the detection probability must be in (0, 1], "
                                            "got {}",
                                            detection_probability));
  if (!(gate_probability > 0 && gate_probability <= 1))
    throw std::invalid_argument(
        fmt::format("PDA: the gate probability must be in (0, 1], got {}", gate_probability));
  if (!(clutter_density >= 0) || !std::isfinite(clutter_density))
    throw std::invalid_argument(
        fmt::format("PDA: the clutter density must be finite and >= 0, got {}", clutter_density));
}

PdaUpdate pda_combine(const Eigen::VectorXd &x, const Eigen::MatrixXd &P, const Eigen::MatrixXd &H,
                      const Eigen::MatrixXd &R, const std::vector<Eigen::VectorXd> &detections,
                      const std::vector<double> &beta, double beta_none) {
  if (beta.size() != detections.size())
    throw std::invalid_argument(
        fmt::format("PDA: {} weights for {} detections", beta.size(), detections.size()));
  Eigen::MatrixXd S;
  const auto llt = innovation(x, P, H, R, detections, S);
  return combine(x, P, H, S, llt, detections, beta, beta_none);
}

PdaUpdate pda_update(const Eigen::VectorXd &x, const Eigen::MatrixXd &P, const Eigen::MatrixXd &H,
                     const Eigen::MatrixXd &R, const std::vector<Eigen::VectorXd> &detections,
                     const PdaParameters &g) {
  g.validate();
  Eigen::MatrixXd S;
  const auto llt = innovation(x, P, H, R, detections, S);
  const auto m = H.rows();
  const double log_det = 2 * llt.matrixLLT().diagonal().array().log().sum();
  const double log_norm = -0.5 * (static_cast<double>(m) * std::log(2 * M_PI) + log_det);
  const Eigen::VectorXd predicted = H * x;
  std::vector<double> weight; // Pd N_i
  for (const auto &z : detections) {
    const Eigen::VectorXd w = llt.matrixL().solve(z - predicted);
    weight.push_back(g.detection_probability * std::exp(log_norm - 0.5 * w.squaredNorm()));
  }
  const double none = g.clutter_density * (1 - g.detection_probability * g.gate_probability);
  double total = none;
  for (double w : weight)
    total += w;
  if (!(total > 0)) { // no detection and no chance of a miss: nothing to learn
    PdaUpdate out;
    out.state = x;
    out.covariance = P;
    out.beta_none = 1;
    out.beta.assign(detections.size(), 0.0);
    return out;
  }
  std::vector<double> beta;
  for (double w : weight)
    beta.push_back(w / total);
  return combine(x, P, H, S, llt, detections, beta, none / total);
}

} // namespace chaostrack::predictor::tracking
