#include "chaostrack/predictor/tracking/pda.hpp"

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor::tracking {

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

PdaUpdate pda_update(const Eigen::VectorXd &x, const Eigen::MatrixXd &P, const Eigen::MatrixXd &H,
                     const Eigen::MatrixXd &R, const std::vector<Eigen::VectorXd> &detections,
                     const PdaParameters &g) {
  g.validate();
  const auto n = x.size(), m = H.rows();
  if (P.rows() != n || P.cols() != n || H.cols() != n || R.rows() != m || R.cols() != m)
    throw std::invalid_argument(
        fmt::format("PDA: a state of {} with P {}x{}, H {}x{} and R {}x{} do not fit", n, P.rows(),
                    P.cols(), H.rows(), H.cols(), R.rows(), R.cols()));
  const Eigen::MatrixXd S = H * P * H.transpose() + R;
  const Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("PDA: the innovation covariance is not positive definite");
  const Eigen::MatrixXd K = llt.solve(H * P).transpose(); // P H^T S^-1 (S, P symmetric)
  const double log_det = 2 * llt.matrixLLT().diagonal().array().log().sum();
  const double log_norm = -0.5 * (static_cast<double>(m) * std::log(2 * M_PI) + log_det);
  const Eigen::VectorXd predicted = H * x;
  std::vector<Eigen::VectorXd> nu;
  std::vector<double> weight; // Pd N_i
  for (const auto &z : detections) {
    if (z.size() != m)
      throw std::invalid_argument(
          fmt::format("PDA: a detection of {} values for a measurement of {}", z.size(), m));
    nu.push_back(z - predicted);
    const Eigen::VectorXd w = llt.matrixL().solve(nu.back());
    weight.push_back(g.detection_probability * std::exp(log_norm - 0.5 * w.squaredNorm()));
  }
  const double none = g.clutter_density * (1 - g.detection_probability * g.gate_probability);
  double total = none;
  for (double w : weight)
    total += w;
  PdaUpdate out;
  if (!(total > 0)) { // no detection and no chance of a miss: nothing to learn
    out.state = x;
    out.covariance = P;
    out.beta_none = 1;
    out.beta.assign(detections.size(), 0.0);
    return out;
  }
  out.beta_none = none / total;
  Eigen::VectorXd combined = Eigen::VectorXd::Zero(m);
  Eigen::MatrixXd spread = Eigen::MatrixXd::Zero(m, m);
  for (std::size_t i = 0; i < nu.size(); ++i) {
    const double b = weight[i] / total;
    out.beta.push_back(b);
    combined += b * nu[i];
    spread += b * nu[i] * nu[i].transpose();
  }
  spread -= combined * combined.transpose();
  out.state = x + K * combined;
  const Eigen::MatrixXd updated = P - K * S * K.transpose();
  out.covariance = out.beta_none * P + (1 - out.beta_none) * updated + K * spread * K.transpose();
  out.covariance = (0.5 * (out.covariance + out.covariance.transpose())).eval();
  return out;
}

} // namespace chaostrack::predictor::tracking
