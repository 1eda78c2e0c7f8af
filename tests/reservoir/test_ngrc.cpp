// NG-RC against an independent implementation of Gauthier et al.'s Eqs. 4-5
// (features by explicit loops, ridge by the normal equations), and exact cases.
#include "chaostrack/predictor/parameter_table.hpp"
#include "chaostrack/predictor/reservoir/ngrc.hpp"

#include "eigen_test_helpers.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

using namespace chaostrack::predictor;

namespace {

// Lorenz-63 sampled every 0.02 with RK4 substeps: a chaotic 3-D series.
Eigen::MatrixXd lorenz(int n) {
  Eigen::MatrixXd x(3, n);
  Eigen::Vector3d s(1, 1, 20);
  const auto f = [](const Eigen::Vector3d &v) {
    return Eigen::Vector3d(10 * (v[1] - v[0]), v[0] * (28 - v[2]) - v[1],
                           v[0] * v[1] - 8.0 / 3 * v[2]);
  };
  for (int i = 0; i < n; ++i) {
    x.col(i) = s;
    for (int k = 0; k < 4; ++k) {
      const double h = 0.005;
      const Eigen::Vector3d k1 = f(s), k2 = f(s + h / 2 * k1), k3 = f(s + h / 2 * k2),
                            k4 = f(s + h * k3);
      s += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
  }
  return x;
}

// The paper's feature vector for k = 2, s = 1, degree 2, written out.
Eigen::RowVectorXd reference_features(const Eigen::MatrixXd &z, int n) {
  Eigen::VectorXd lin(6);
  lin << z.col(n), z.col(n - 1);
  Eigen::RowVectorXd f(28);
  f[0] = 1;
  for (int i = 0; i < 6; ++i)
    f[1 + i] = lin[i];
  int k = 7;
  for (int i = 0; i < 6; ++i)
    for (int j = i; j < 6; ++j)
      f[k++] = lin[i] * lin[j];
  return f;
}

} // namespace

TEST(Ngrc, FeaturesAreTheConstantTheDelayedStatesAndTheirUniqueQuadratics) {
  NgrcPredictor p({}, 3);
  EXPECT_EQ(p.feature_count(), 1 + 6 + 21);
  const Eigen::MatrixXd z = lorenz(5);
  Eigen::RowVectorXd f(28);
  p.features(z, 3, f);
  EXPECT_EIGEN_NEAR(f, reference_features(z, 3), 0.0);
  NgrcOptions cubic;
  cubic.degree = 3;
  cubic.delays = 1;
  EXPECT_EQ(NgrcPredictor(cubic, 3).feature_count(), 1 + 3 + 6 + 10);
}

TEST(Ngrc, OneStepEqualsAnIndependentRidgeOnIncrements) {
  const int window = 60;
  const Eigen::MatrixXd x = lorenz(200);
  NgrcOptions o;
  o.window = window;
  NgrcPredictor p(o, 3);
  for (int i = 0; i < 150; ++i) {
    const Eigen::VectorXd obs = x.col(i);
    const Eigen::VectorXd *prediction = p.step(0.02 * i, obs, true, 0.02 * (i + 1));
    if (i < window - 1) {
      EXPECT_EQ(prediction, nullptr);
      continue;
    }
    ASSERT_NE(prediction, nullptr);
    if (i % 30 != 0)
      continue;
    // The reference: the window normalised (mean per axis, one scale), then Eqs. 4-5.
    const Eigen::MatrixXd raw = x.middleCols(i - window + 1, window);
    const Eigen::Vector3d centre = raw.rowwise().mean();
    const double scale = (raw.colwise() - centre).cwiseAbs().maxCoeff();
    const Eigen::MatrixXd z = (raw.colwise() - centre) / scale;
    Eigen::MatrixXd X(window - 2, 28), Y(window - 2, 3);
    for (int n = 1; n + 1 < window; ++n) {
      X.row(n - 1) = reference_features(z, n);
      Y.row(n - 1) = (z.col(n + 1) - z.col(n)).transpose();
    }
    const Eigen::MatrixXd A = X.transpose() * X + 2.5e-6 * Eigen::MatrixXd::Identity(28, 28);
    const Eigen::MatrixXd W = A.colPivHouseholderQr().solve(X.transpose() * Y);
    const Eigen::Vector3d expected =
        centre + scale * (z.col(window - 1) + (reference_features(z, window - 1) * W).transpose());
    EXPECT_EIGEN_NEAR(*prediction, expected, 1e-7 * scale);
    EXPECT_LT((*prediction - x.col(i + 1)).norm(), 0.05); // and it predicts Lorenz well
  }
}

TEST(Ngrc, AStraightLineIsPredictedExactlyAtEveryHorizon) {
  NgrcOptions o;
  o.window = 20;
  o.ridge = 1e-12;
  NgrcPredictor p(o, 3);
  const auto truth = [](double t) { return Eigen::Vector3d(100 + 20 * t, -5 * t, 1000 - 2 * t); };
  for (int i = 0; i < 30; ++i)
    p.step(i, truth(i), true, i + 1);
  Forecast f;
  ASSERT_TRUE(p.forecast({30, 34, 39}, f));
  EXPECT_EIGEN_NEAR(f.mean.col(0), truth(30), 1e-6);
  EXPECT_EIGEN_NEAR(f.mean.col(1), truth(34), 1e-5);
  EXPECT_EIGEN_NEAR(f.mean.col(2), truth(39), 1e-5);
  EXPECT_TRUE(f.covariance.empty());
}

TEST(Ngrc, TheDirectFitOfALinearRecurrenceIsExactAtEveryHorizon) {
  // x(n + 1) = A x(n) + c: x(n + h) - x(n) is affine in x(n) for every h, in
  // the span of the features, so each horizon's own ridge reproduces it.
  for (const auto forecast : {NgrcOptions::Forecast::direct, NgrcOptions::Forecast::iterated}) {
    NgrcOptions o;
    o.window = 40;
    o.ridge = 1e-12;
    o.forecast = forecast;
    NgrcPredictor p(o, 2);
    Eigen::Matrix2d A;
    A << 0.95, -0.2, 0.2, 0.95; // a decaying rotation
    const Eigen::Vector2d c(0.5, -0.3);
    std::vector<Eigen::Vector2d> x = {Eigen::Vector2d(5, 1)};
    for (int i = 1; i < 80; ++i)
      x.push_back(A * x.back() + c);
    for (int i = 0; i < 60; ++i)
      p.step(i, x[static_cast<std::size_t>(i)], true, i + 1);
    Forecast f;
    ASSERT_TRUE(p.forecast({60, 64, 69}, f));
    EXPECT_EIGEN_NEAR(f.mean.col(1), x[64], 1e-6);
    EXPECT_EIGEN_NEAR(f.mean.col(2), x[69], 1e-6);
    EXPECT_EQ(p.counters().at("direct_fits")[0],
              forecast == NgrcOptions::Forecast::direct ? 1.0 : 0.0);
  }
}

TEST(Ngrc, MissingSamplesAreBridgedWithoutNaN) {
  const Eigen::MatrixXd x = lorenz(121);
  NgrcOptions o;
  o.window = 40;
  NgrcPredictor p(o, 3);
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(NAN);
  for (int i = 0; i < 120; ++i) {
    const bool missing = i % 7 == 3 || (i >= 60 && i < 64);
    const Eigen::VectorXd obs = missing ? Eigen::VectorXd(nan) : Eigen::VectorXd(x.col(i));
    const Eigen::VectorXd *prediction = p.step(0.02 * i, obs, !missing, 0.02 * (i + 1));
    if (prediction) {
      EXPECT_TRUE(prediction->allFinite()) << "step " << i;
    }
    if (prediction && i > 100 && !missing) {
      EXPECT_LT((*prediction - x.col(i + 1)).norm(), 1.0) << "step " << i;
    }
  }
}

TEST(Ngrc, BadOptionsAreRefusedNamingTheKey) {
  NgrcOptions o;
  o.window = 5;
  try {
    o.validate();
    FAIL() << "window 5 accepted";
  } catch (const ParameterError &e) {
    EXPECT_EQ(e.key(), "window");
  }
  o = {};
  o.degree = 4;
  EXPECT_THROW(o.validate(), ParameterError);
  EXPECT_THROW(NgrcPredictor({}, 0), std::invalid_argument);
}
