// Fitness (Eqs. 18, 21) and the exact weighted least squares.
#include "chaostrack/predictor/identification/identification.hpp"
#include "chaostrack/predictor/identification/volterra.hpp"

#include "eigen_test_helpers.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace chaostrack::predictor;

namespace {

struct Data {
  Eigen::MatrixXd X;
  Eigen::VectorXd y, h, w;
};

// A series driven through a known Volterra model with random kernels.
Data make_data(int m, int tau, int p, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const VolterraStructure s(m, tau, p, true);
  Eigen::VectorXd x(n);
  for (auto &v : x)
    v = u(rng);
  Data d;
  d.X = s.feature_matrix(x, s.span(), n - 1);
  d.h.resize(s.kernel_count());
  for (auto &v : d.h)
    v = u(rng);
  d.y = d.X * d.h;
  d.w.resize(d.y.size());
  for (auto &v : d.w)
    v = 0.1 + std::abs(u(rng));
  d.w /= d.w.sum();
  return d;
}

TEST(WeightedLeastSquares, RecoversKnownKernelsForSeveralStructures) {
  for (auto [m, tau, p] : {std::tuple{2, 1, 1}, std::tuple{3, 1, 3}, std::tuple{4, 2, 2},
                           std::tuple{5, 8, 3}, std::tuple{2, 6, 3}}) {
    const Data d = make_data(m, tau, p, 300, 7u + m + tau + p);
    WeightedLeastSquares wls;
    const auto plain = wls.identify({d.X, d.y});
    EXPECT_EIGEN_NEAR(plain.kernels, d.h, 1e-9) << "m " << m << " tau " << tau << " p " << p;
    const IdentificationProblem::Weights w(d.w);
    const auto weighted = wls.identify({d.X, d.y, &w});
    EXPECT_EIGEN_NEAR(weighted.kernels, d.h, 1e-9);
    EXPECT_LT(weighted.fitness, 1e-20);
  }
}

TEST(WeightedLeastSquares, WeightsChangeTheFitOfInconsistentData) {
  // y = [0, 0, 3] fitted by a constant: unweighted mean 1; weights [1, 1, 2]/4: 1.5.
  Eigen::MatrixXd X = Eigen::MatrixXd::Ones(3, 1);
  Eigen::VectorXd y(3), w(3);
  y << 0, 0, 3;
  w << 0.25, 0.25, 0.5;
  WeightedLeastSquares wls;
  EXPECT_NEAR(wls.identify({X, y}).kernels[0], 1.0, 1e-14);
  const IdentificationProblem::Weights wv(w);
  const auto r = wls.identify({X, y, &wv});
  EXPECT_NEAR(r.kernels[0], 1.5, 1e-14);
  // Eq. 21 with the 1/L of the paper: (0.25 * 2.25 * 2 + 0.5 * 2.25) / 3.
  EXPECT_NEAR(r.fitness, (0.25 * 2.25 * 2 + 0.5 * 2.25) / 3, 1e-14);
}

TEST(WeightedLeastSquares, RankDeficientProblemsGetARidgeNeverNaN) {
  Data d = make_data(3, 1, 2, 100, 3);
  Eigen::MatrixXd X(d.X.rows(), d.X.cols() + 1);
  X << d.X, d.X.col(1); // a duplicated column
  WeightedLeastSquares wls;
  const auto r = wls.identify({X, d.y});
  EXPECT_TRUE(wls.last_used_ridge());
  ASSERT_TRUE(r.kernels.allFinite());
  EXPECT_LT(r.fitness, 1e-12); // still fits the data
  const Eigen::MatrixXd zeros = Eigen::MatrixXd::Zero(10, 3);
  const Eigen::VectorXd y = Eigen::VectorXd::Ones(10);
  const auto z = wls.identify({zeros, y});
  EXPECT_TRUE(z.kernels.allFinite());
}

TEST(Fitness, QuadraticFormEqualsTheResidualsForAWholeSwarm) {
  const Data d = make_data(3, 2, 3, 120, 11);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0, 1);
  Eigen::MatrixXd P(7, d.h.size());
  for (int i = 0; i < P.size(); ++i)
    P.data()[i] = n(rng);
  const IdentificationProblem::Weights wv(d.w);
  for (const IdentificationProblem::Weights *w :
       {static_cast<const IdentificationProblem::Weights *>(nullptr), &wv}) {
    const IdentificationProblem problem{d.X, d.y, w};
    QuadraticFitness q(problem);
    Eigen::VectorXd f(P.rows());
    q.evaluate(P, f);
    for (int i = 0; i < P.rows(); ++i)
      EXPECT_NEAR(f[i], fitness(problem, P.row(i).transpose()), 1e-10 * (1 + f[i]));
  }
}

TEST(Identification, BadProblemsThrow) {
  Data d = make_data(2, 1, 1, 20, 1);
  WeightedLeastSquares wls;
  Eigen::VectorXd y = d.y;
  y[3] = std::nan("");
  EXPECT_THROW(wls.identify({d.X, y}), std::invalid_argument);
  Eigen::VectorXd shorter = d.y.head(5);
  EXPECT_THROW(wls.identify({d.X, shorter}), std::invalid_argument);
  Eigen::VectorXd negative = -d.w;
  const IdentificationProblem::Weights w(negative);
  EXPECT_THROW(wls.identify({d.X, d.y, &w}), std::invalid_argument);
  EXPECT_THROW(WeightedLeastSquares(-1.0), std::invalid_argument);
}

} // namespace
