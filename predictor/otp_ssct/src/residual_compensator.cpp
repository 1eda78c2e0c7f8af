#include "chaostrack/predictor/otp_ssct/residual_compensator.hpp"

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {

ResidualCompensator::ResidualCompensator(double ridge) : ridge_(ridge) {
  if (!(ridge >= 0) || !std::isfinite(ridge))
    throw std::invalid_argument(fmt::format("compensation ridge must be >= 0, got {}", ridge));
}

bool ResidualCompensator::fit(const Eigen::Ref<const Eigen::MatrixXd> &X,
                              const Eigen::Ref<const Eigen::VectorXd> &e) {
  fitted_ = false;
  const auto D = X.cols();
  if (X.rows() != e.size())
    throw std::invalid_argument(
        fmt::format("compensation: {} rows, {} errors", X.rows(), e.size()));
  if (X.rows() <= D || !X.allFinite() || !e.allFinite()) {
    theta_.setZero(D);
    return false;
  }
  A_.noalias() = X.transpose().lazyProduct(X);
  const double scale = std::max(A_.diagonal().sum() / static_cast<double>(D), 1e-300);
  A_.diagonal().array() += ridge_ * scale;
  rhs_.noalias() = X.transpose() * e;
  llt_.compute(A_);
  theta_ = llt_.solve(rhs_);
  fitted_ = theta_.allFinite();
  if (!fitted_)
    theta_.setZero(D);
  return fitted_;
}

double ResidualCompensator::correction(const Eigen::Ref<const Eigen::RowVectorXd> &newest) const {
  return fitted_ ? newest.dot(theta_) : 0.0;
}

} // namespace chaostrack::predictor
