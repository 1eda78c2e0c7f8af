#pragma once
// Room otp_ssct: the paper's method (Algorithm 1) and the window it learns on.
// Residual compensation (paper Eqs. 23-25, READING-NOTES): theta is fitted by
// least squares from the window's phase-point features (SCP_k) to the online
// prediction errors Delta E of those points; the correction of the next
// prediction is the newest phase point's features times theta.
#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace chaostrack::predictor {

class ResidualCompensator {
public:
  // A ridge of `ridge` x trace/D keeps the small fit well posed.
  explicit ResidualCompensator(double ridge = 1e-6);
  // Rows of `features` with their errors; returns false (and predicts 0) when
  // there are fewer rows than features.
  bool fit(const Eigen::Ref<const Eigen::MatrixXd> &features,
           const Eigen::Ref<const Eigen::VectorXd> &errors);
  double correction(const Eigen::Ref<const Eigen::RowVectorXd> &newest) const; // Eq. 24
  const Eigen::VectorXd &theta() const { return theta_; }
  bool fitted() const { return fitted_; }

private:
  double ridge_;
  bool fitted_ = false;
  Eigen::VectorXd theta_, rhs_;
  Eigen::MatrixXd A_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

} // namespace chaostrack::predictor
