// Weighted ridge regression with GCV and leave-one-out, against direct
// computations: the normal equations, the hat matrix, and n refits.
#include "chaostrack/predictor/identification/ridge.hpp"

#include "eigen_test_helpers.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace chaostrack::predictor;

namespace {

struct Data {
  Eigen::MatrixXd X;
  Eigen::VectorXd y, w, h;
};

Data make_data(int n, int D, double noise, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  Data d;
  d.X.resize(n, D);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < D; ++j)
      d.X(i, j) = g(rng) + (j == 1 ? 0.9 * d.X(i, 0) : 0.0); // two correlated columns
  d.h.resize(D);
  for (auto &v : d.h)
    v = g(rng);
  d.y = d.X * d.h;
  for (auto &v : d.y)
    v += noise * g(rng);
  d.w.resize(n);
  for (auto &v : d.w)
    v = 0.2 + std::abs(g(rng));
  d.w *= n / d.w.sum(); // mean 1, as the fit rescales them
  return d;
}

// The hat matrix of the weighted ridge at lambda, directly.
Eigen::MatrixXd hat(const Data &d, double lambda) {
  const Eigen::MatrixXd Xw = d.w.cwiseSqrt().asDiagonal() * d.X;
  const Eigen::MatrixXd A =
      Xw.transpose() * Xw + lambda * Eigen::MatrixXd::Identity(d.X.cols(), d.X.cols());
  return Xw * A.ldlt().solve(Xw.transpose());
}

double direct_gcv(const Data &d, double lambda) {
  const Eigen::VectorXd yw = d.w.cwiseSqrt().cwiseProduct(d.y);
  const Eigen::MatrixXd H = hat(d, lambda);
  const double n = static_cast<double>(d.y.size());
  const double rss = (yw - H * yw).squaredNorm();
  return rss / n / std::pow(1 - H.trace() / n, 2);
}

// Leave-one-out by n refits, each without row l.
double refit_loo(const Data &d, double lambda) {
  const auto n = d.X.rows(), D = d.X.cols();
  double sum = 0;
  for (Eigen::Index l = 0; l < n; ++l) {
    Eigen::MatrixXd A = lambda * Eigen::MatrixXd::Identity(D, D);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(D);
    for (Eigen::Index i = 0; i < n; ++i)
      if (i != l) {
        A += d.w[i] * d.X.row(i).transpose() * d.X.row(i);
        b += d.w[i] * d.X.row(i).transpose() * d.y[i];
      }
    const double e = d.y[l] - d.X.row(l).dot(A.ldlt().solve(b));
    sum += d.w[l] * e * e;
  }
  return sum / static_cast<double>(n);
}

double grid_unit(const Data &d) {
  const Eigen::MatrixXd Xw = d.w.cwiseSqrt().asDiagonal() * d.X;
  return (Xw.transpose() * Xw).trace() / static_cast<double>(d.X.cols());
}

// The (lambda, score) minimising score(lambda) over the fit's grid from hi
// down to lo, by brute force.
template <class Score>
std::pair<double, double> grid_minimum(const Data &d, double lo, double hi, Score score) {
  const double unit = grid_unit(d);
  double best = INFINITY, best_lambda = 0;
  for (double k = hi; k >= lo - 1e-9; k -= 0.25) {
    const double s = score(d, unit * std::pow(10, k));
    if (s < best)
      best = s, best_lambda = unit * std::pow(10, k);
  }
  return {best_lambda, best};
}

} // namespace

TEST(Ridge, FixedLambdaSolvesTheRegularisedNormalEquations) {
  const Data d = make_data(30, 4, 0.3, 1);
  RidgeRegression ridge(RidgeCriterion::fixed, 2.5);
  RidgeFit fit;
  ridge.fit(d.X, d.y, d.w, fit);
  const Eigen::MatrixXd A =
      d.X.transpose() * d.w.asDiagonal() * d.X + 2.5 * Eigen::MatrixXd::Identity(4, 4);
  const Eigen::VectorXd h = A.ldlt().solve(d.X.transpose() * d.w.asDiagonal() * d.y);
  EXPECT_EIGEN_NEAR(fit.coefficients, h, 1e-12);
  EXPECT_NEAR(fit.dof, hat(d, 2.5).trace(), 1e-12);
  const Eigen::VectorXd e = d.y - d.X * h;
  EXPECT_NEAR(fit.rss, e.dot(d.w.asDiagonal() * e), 1e-10);
  const double n = 30;
  EXPECT_NEAR(fit.aicc, std::log(fit.rss / n) + 1 + 2 * (fit.dof + 1) / (n - fit.dof - 2), 1e-12);
}

TEST(Ridge, UnweightedEqualsUnitWeightsAndWeightsAreScaleFree) {
  const Data d = make_data(25, 3, 0.2, 2);
  RidgeRegression ridge(RidgeCriterion::gcv);
  RidgeFit a, b, c;
  ridge.fit(d.X, d.y, Eigen::VectorXd(), a);
  ridge.fit(d.X, d.y, Eigen::VectorXd::Constant(25, 7.0), b);
  EXPECT_EIGEN_NEAR(a.coefficients, b.coefficients, 1e-12);
  ridge.fit(d.X, d.y, d.w, a);
  ridge.fit(d.X, d.y, 1e3 * d.w, c);
  EXPECT_EIGEN_NEAR(a.coefficients, c.coefficients, 1e-12);
}

TEST(Ridge, GcvPicksTheGridMinimumOfTheDirectGcv) {
  const Data d = make_data(40, 6, 0.8, 3);
  RidgeRegression ridge(RidgeCriterion::gcv, 0.0, -6, 3);
  RidgeFit fit;
  ridge.fit(d.X, d.y, d.w, fit);
  const auto [best_lambda, best] = grid_minimum(d, -6, 3, direct_gcv);
  EXPECT_NEAR(fit.lambda / best_lambda, 1.0, 1e-9);
  EXPECT_NEAR(fit.score, best, 1e-9 * best);
  EXPECT_NEAR(fit.dof, hat(d, fit.lambda).trace(), 1e-10);
}

TEST(Ridge, LeaveOneOutEqualsNRefits) {
  const Data d = make_data(20, 5, 0.5, 4);
  RidgeRegression ridge(RidgeCriterion::loo, 0.0, -4, 2);
  RidgeFit fit;
  ridge.fit(d.X, d.y, d.w, fit);
  const auto [best_lambda, best] = grid_minimum(d, -4, 2, refit_loo);
  EXPECT_NEAR(fit.lambda / best_lambda, 1.0, 1e-9);
  EXPECT_NEAR(fit.score, best, 1e-9 * best);
}

TEST(Ridge, NoiseShrinksToZeroAndAnExactModelIsRecovered) {
  // Targets unrelated to the features: GCV takes a large ridge, coefficients near 0.
  Data noise = make_data(40, 5, 0.0, 5);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0, 1);
  for (auto &v : noise.y)
    v = g(rng);
  RidgeRegression ridge(RidgeCriterion::gcv);
  RidgeFit fit;
  ridge.fit(noise.X, noise.y, Eigen::VectorXd(), fit);
  Eigen::VectorXd ls = noise.X.colPivHouseholderQr().solve(noise.y);
  EXPECT_LT(fit.coefficients.norm(), 0.5 * ls.norm());
  EXPECT_LT(fit.dof, 2.5);
  // Noiseless: the least-squares solution, a small ridge.
  const Data exact = make_data(40, 5, 0.0, 6);
  ridge.fit(exact.X, exact.y, exact.w, fit);
  EXPECT_EIGEN_NEAR(fit.coefficients, exact.h, 1e-5);
  EXPECT_GT(fit.dof, 4.99);
}

TEST(Ridge, MoreUnknownsThanRowsStaysFinite) {
  const Data d = make_data(6, 12, 0.1, 7);
  for (const auto criterion : {RidgeCriterion::gcv, RidgeCriterion::loo}) {
    RidgeRegression ridge(criterion);
    RidgeFit fit;
    ridge.fit(d.X, d.y, d.w, fit);
    EXPECT_TRUE(fit.coefficients.allFinite()) << to_string(criterion);
    EXPECT_LT(fit.dof, 6.0);
    EXPECT_TRUE(std::isinf(fit.aicc)); // n - dof - 2 <= 0 at any useful ridge
  }
}

TEST(Ridge, BadInputIsRefusedNamingIt) {
  EXPECT_THROW(RidgeRegression(RidgeCriterion::fixed, -1.0), std::invalid_argument);
  EXPECT_THROW(RidgeRegression(RidgeCriterion::gcv, 0.0, 2, -2), std::invalid_argument);
  EXPECT_THROW(parse_ridge_criterion("aic"), std::invalid_argument);
  EXPECT_EQ(parse_ridge_criterion("loo"), RidgeCriterion::loo);
  RidgeRegression ridge;
  RidgeFit fit;
  const Eigen::MatrixXd X = Eigen::MatrixXd::Ones(4, 2);
  EXPECT_THROW(ridge.fit(X, Eigen::VectorXd::Ones(3), Eigen::VectorXd(), fit),
               std::invalid_argument);
  EXPECT_THROW(ridge.fit(X, Eigen::VectorXd::Ones(4), -Eigen::VectorXd::Ones(4), fit),
               std::invalid_argument);
}
