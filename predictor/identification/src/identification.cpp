#include "chaostrack/predictor/identification/identification.hpp"

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {

void validate(const IdentificationProblem &p) {
  const auto rows = p.features.rows();
  if (rows < 1 || p.features.cols() < 1)
    throw std::invalid_argument(fmt::format("identification: features are {}x{}, need at least one "
                                            "row and column",
                                            rows, p.features.cols()));
  if (p.targets.size() != rows)
    throw std::invalid_argument(
        fmt::format("identification: {} targets for {} feature rows", p.targets.size(), rows));
  if (!p.features.allFinite())
    throw std::invalid_argument("identification: the features hold a NaN or Inf");
  if (!p.targets.allFinite())
    throw std::invalid_argument("identification: the targets hold a NaN or Inf");
  if (p.weights) {
    if (p.weights->size() != rows)
      throw std::invalid_argument(
          fmt::format("identification: {} weights for {} rows", p.weights->size(), rows));
    if (!p.weights->allFinite() || (p.weights->array() < 0).any() || p.weights->sum() <= 0)
      throw std::invalid_argument("identification: weights must be finite, >= 0, not all 0");
  }
  if (p.warm_start && (p.warm_start->size() != p.features.cols() || !p.warm_start->allFinite()))
    throw std::invalid_argument(
        fmt::format("identification: warm start has {} entries for {} kernels or is not finite",
                    p.warm_start->size(), p.features.cols()));
}

double fitness(const IdentificationProblem &p, const Eigen::Ref<const Eigen::VectorXd> &h) {
  double sum = 0; // row by row: no temporary
  const auto L = p.features.rows();
  for (Eigen::Index l = 0; l < L; ++l) {
    const double e = p.targets[l] - p.features.row(l).dot(h);
    sum += (p.weights ? (*p.weights)[l] : 1.0) * e * e;
  }
  return sum / static_cast<double>(L);
}

void QuadraticFitness::assign(const IdentificationProblem &p) {
  validate(p);
  const double L = static_cast<double>(p.features.rows());
  const auto rows = p.features.rows(), D = p.features.cols();
  // Grow-only storage: a window that changes length does not allocate.
  if (weighted_.rows() < rows || weighted_.cols() != D)
    weighted_.resize(std::max(rows, weighted_.rows()), D);
  if (weighted_targets_.size() < rows)
    weighted_targets_.resize(rows);
  auto Y = weighted_.topRows(rows);       // sqrt(W) X
  auto wy = weighted_targets_.head(rows); // W y
  if (p.weights) {
    Y.noalias() = p.weights->cwiseSqrt().asDiagonal() * p.features;
    wy = p.weights->cwiseProduct(p.targets);
    c_ = (p.weights->array() * p.targets.array().square()).sum() / L;
  } else {
    Y = p.features;
    wy = p.targets;
    c_ = p.targets.squaredNorm() / L;
  }
  // A = X^T W X / L: small systems by a coefficient-wise product (no packing),
  // large ones by a symmetric rank update (half the work of a product).
  if (D <= 32 && rows <= 512) {
    A_.noalias() = Y.transpose().lazyProduct(Y) / L;
  } else {
    A_.setZero(D, D);
    A_.selfadjointView<Eigen::Lower>().rankUpdate(Y.transpose(), 1.0 / L);
    A_.triangularView<Eigen::StrictlyUpper>() = A_.transpose();
  }
  b_.noalias() = p.features.transpose() * wy;
  b_ /= L;
}

void QuadraticFitness::evaluate(const Eigen::MatrixXd &P, Eigen::VectorXd &out) const {
  scratch_.noalias() = P * A_; // the one matrix product per iteration
  pb_.noalias() = P * b_;
  out.resize(P.rows());
  out.array() = c_ - 2.0 * pb_.array() + (scratch_.array() * P.array()).rowwise().sum();
}

WeightedLeastSquares::WeightedLeastSquares(double rcond_limit, double ridge)
    : rcond_limit_(rcond_limit), ridge_(ridge) {
  if (!(rcond_limit >= 0 && rcond_limit < 1))
    throw std::invalid_argument(
        fmt::format("WLS rcond_limit must be in [0, 1), got {}", rcond_limit));
  if (!(ridge > 0) || !std::isfinite(ridge))
    throw std::invalid_argument(fmt::format("WLS ridge must be positive, got {}", ridge));
}

void WeightedLeastSquares::identify_into(const IdentificationProblem &p,
                                         IdentificationResult &out) {
  quadratic_.assign(p); // validates; A = X^T W X / L, b = X^T W y / L
  const auto rows = p.features.rows(), D = p.features.cols();
  const double L = static_cast<double>(rows);
  A_ = quadratic_.A();
  b_ = quadratic_.b();
  if (r_.size() < rows)
    r_.resize(rows);
  auto r = r_.head(rows);
  used_ridge_ = false;
  const double scale = std::max(A_.diagonal().sum() / static_cast<double>(D), 1e-300);
  // Ill-conditioning test from the Cholesky factor: cond(A) >= (max L_ii / min L_ii)^2.
  auto &llt = llt_;
  llt.compute(A_);
  const auto conditioned = [&] {
    if (llt.info() != Eigen::Success)
      return false;
    const auto d = llt.matrixLLT().diagonal().cwiseAbs();
    const double ratio = d.minCoeff() / d.maxCoeff();
    return ratio * ratio >= rcond_limit_;
  };
  if (!conditioned()) {
    A_.diagonal().array() += ridge_ * scale;
    llt.compute(A_);
    used_ridge_ = true;
  }
  h_ = llt.solve(b_);
  // One step of refinement with the residual of the data itself (corrected
  // semi-normal equations) recovers most of the accuracy the normal equations
  // lose to the squared condition number.
  r = p.targets;
  r.noalias() -= p.features * h_;
  if (p.weights)
    r.array() *= p.weights->array();
  b_.noalias() = p.features.transpose() * r;
  b_ /= L;
  llt.solveInPlace(b_);
  h_ += b_;
  if (!h_.allFinite() || llt.info() != Eigen::Success) { // last resort: a strong ridge, never NaN
    A_.diagonal().array() += 1e-6 * scale + 1e-300;
    h_ = A_.selfadjointView<Eigen::Lower>().ldlt().solve(quadratic_.b());
    used_ridge_ = true;
    if (!h_.allFinite())
      h_.setZero();
  }
  out.kernels = h_;
  out.fitness = fitness(p, h_);
  out.evaluations = 1;
}

} // namespace chaostrack::predictor
