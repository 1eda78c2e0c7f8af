#include "chaostrack/predictor/identification/ridge.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace chaostrack::predictor {

RidgeCriterion parse_ridge_criterion(const std::string &name) {
  if (name == "fixed")
    return RidgeCriterion::fixed;
  if (name == "gcv")
    return RidgeCriterion::gcv;
  if (name == "loo")
    return RidgeCriterion::loo;
  throw std::invalid_argument(
      fmt::format("unknown ridge criterion '{}' (expected fixed, gcv or loo)", name));
}

MultiHorizonFit parse_multi_horizon_fit(const std::string &name) {
  if (name == "direct")
    return MultiHorizonFit::direct;
  if (name == "iterated")
    return MultiHorizonFit::iterated;
  throw std::invalid_argument(
      fmt::format("unknown forecast '{}' (expected direct or iterated)", name));
}

std::string to_string(MultiHorizonFit fit) {
  return fit == MultiHorizonFit::direct ? "direct" : "iterated";
}

std::string to_string(RidgeCriterion criterion) {
  switch (criterion) {
  case RidgeCriterion::fixed:
    return "fixed";
  case RidgeCriterion::gcv:
    return "gcv";
  default:
    return "loo";
  }
}

RidgeRegression::RidgeRegression(RidgeCriterion criterion, double fixed_lambda, double min_exponent,
                                 double max_exponent)
    : criterion_(criterion), fixed_lambda_(fixed_lambda), min_exponent_(min_exponent),
      max_exponent_(max_exponent) {
  if (!(fixed_lambda >= 0) || !std::isfinite(fixed_lambda))
    throw std::invalid_argument(
        fmt::format("ridge: lambda {} must be finite and >= 0", fixed_lambda));
  if (!std::isfinite(min_exponent) || !std::isfinite(max_exponent) || min_exponent > max_exponent)
    throw std::invalid_argument(fmt::format(
        "ridge: grid exponents [{}, {}] must be finite and ordered", min_exponent, max_exponent));
}

double RidgeRegression::loo_score(double lambda) const {
  const auto n = Z_.rows();
  double sum = 0.0;
  for (Eigen::Index l = 0; l < n; ++l) {
    double h = 0.0, fit = 0.0;
    for (Eigen::Index j = 0; j < s_.size(); ++j) {
      const double inv = 1.0 / (s_[j] + lambda);
      h += Z_(l, j) * Z_(l, j) * inv;
      fit += Z_(l, j) * b_[j] * inv;
    }
    const double e = (yw_[l] - fit) / std::max(1.0 - h, 1e-12);
    sum += e * e;
  }
  return sum / static_cast<double>(n);
}

void RidgeRegression::fit(const Eigen::Ref<const Eigen::MatrixXd> &X,
                          const Eigen::Ref<const Eigen::VectorXd> &y,
                          const Eigen::Ref<const Eigen::VectorXd> &weights, RidgeFit &out) {
  const auto n = X.rows(), D = X.cols();
  if (n < 1 || D < 1 || y.size() != n || (weights.size() != 0 && weights.size() != n))
    throw std::invalid_argument(
        fmt::format("ridge: {}x{} features, {} targets and {} weights do not match", n, D, y.size(),
                    weights.size()));
  if (weights.size() != 0) {
    const double total = weights.sum();
    if (!(total > 0) || !std::isfinite(total) || (weights.array() < 0).any())
      throw std::invalid_argument("ridge: weights must be finite, >= 0, not all 0");
    sqrt_w_ = (weights * (static_cast<double>(n) / total)).cwiseSqrt();
  } else {
    sqrt_w_.setOnes(n);
  }
  Xw_.noalias() = sqrt_w_.asDiagonal() * X;
  G_.setZero(D, D);
  G_.selfadjointView<Eigen::Lower>().rankUpdate(Xw_.transpose());
  eigen_.compute(G_, Eigen::ComputeEigenvectors);
  s_ = eigen_.eigenvalues().cwiseMax(0.0);
  const double s_max = s_.maxCoeff();
  mean_s_ = s_.mean();
  const double tol = s_max * 1e-13 * static_cast<double>(std::max(n, D));
  for (Eigen::Index j = 0; j < D; ++j)
    if (s_[j] <= tol) // no direction of the data: contributes nothing to the fit
      s_[j] = 0.0;
  if (criterion_ == RidgeCriterion::loo)
    Z_.noalias() = Xw_ * eigen_.eigenvectors();
  solve(y, out);
}

void RidgeRegression::solve(const Eigen::Ref<const Eigen::VectorXd> &y, RidgeFit &out) {
  const auto n = Xw_.rows(), D = Xw_.cols();
  if (n < 1 || y.size() != n)
    throw std::invalid_argument(
        fmt::format("ridge: {} targets for the last fit's {} rows", y.size(), n));
  yw_ = sqrt_w_.cwiseProduct(y);
  b_.noalias() = eigen_.eigenvectors().transpose() * (Xw_.transpose() * yw_);
  d_.resize(D);
  for (Eigen::Index j = 0; j < D; ++j) {
    if (s_[j] == 0.0)
      b_[j] = 0.0;
    d_[j] = s_[j] > 0 ? b_[j] * b_[j] / s_[j] : 0.0;
  }
  yy_ = yw_.squaredNorm();
  const double nn = static_cast<double>(n);
  const auto rss_at = [&](double lambda) {
    double rss = yy_;
    for (Eigen::Index j = 0; j < D; ++j) {
      const double shrink = s_[j] > 0 ? lambda / (s_[j] + lambda) : 1.0;
      rss -= d_[j] * (1.0 - shrink * shrink);
    }
    return std::max(rss, 0.0);
  };
  const auto dof_at = [&](double lambda) {
    double dof = 0.0;
    for (Eigen::Index j = 0; j < D; ++j)
      dof += s_[j] > 0 ? s_[j] / (s_[j] + lambda) : 0.0;
    return dof;
  };
  const auto gcv_at = [&](double lambda) {
    const double denominator = 1.0 - dof_at(lambda) / nn;
    return denominator > 1e-12 ? rss_at(lambda) / nn / (denominator * denominator)
                               : std::numeric_limits<double>::infinity();
  };
  double lambda = fixed_lambda_;
  if (criterion_ != RidgeCriterion::fixed) {
    const double unit = mean_s_ > 0 ? mean_s_ : 1.0; // all-zero features: any lambda fits 0
    double best = std::numeric_limits<double>::infinity();
    lambda = unit * std::pow(10.0, max_exponent_);
    for (double k = max_exponent_; k >= min_exponent_ - 1e-9; k -= 0.25) {
      const double candidate = unit * std::pow(10.0, k);
      const double score =
          criterion_ == RidgeCriterion::gcv ? gcv_at(candidate) : loo_score(candidate);
      if (score < best) { // ties keep the larger ridge: closer to the prior (zero)
        best = score;
        lambda = candidate;
      }
    }
    out.score = best;
  }
  out.coefficients.resize(D);
  for (Eigen::Index j = 0; j < D; ++j)
    d_[j] = s_[j] + lambda > 0 ? b_[j] / (s_[j] + lambda) : 0.0;
  out.coefficients.noalias() = eigen_.eigenvectors() * d_;
  fitted_.noalias() = Xw_ * out.coefficients;
  out.rss = (yw_ - fitted_).squaredNorm();
  out.dof = dof_at(lambda);
  out.lambda = lambda;
  if (criterion_ == RidgeCriterion::fixed)
    out.score = out.rss / nn;
  const double gap = nn - out.dof - 2.0;
  out.aicc = gap > 0 ? std::log(std::max(out.rss / nn, 1e-300)) + 1.0 + 2.0 * (out.dof + 1.0) / gap
                     : std::numeric_limits<double>::infinity();
}

} // namespace chaostrack::predictor
