// The IMM over constant velocity (6 states), coordinated turn (7 states) and, optionally, constant
// acceleration (9).
#include "chaostrack/predictor/filters/imm.hpp"
#include "chaostrack/predictor/filters/kalman.hpp"

#include "eigen_test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace chaostrack::predictor;

namespace {

std::string fmt_values(double a, double b, double c) {
  return std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c);
}

ImmPredictor::Ct turning_state(double omega) {
  ImmPredictor::Ct x;
  x << 100, 30, -50, 10, omega, 1000, 2;
  return x;
}

// Closed form: a coordinated turn keeps the speed and the distance v / |w|
// from the centre p + (-vy, vx) / w; the height moves at vz.
TEST(CoordinatedTurn, StaysOnItsCircle) {
  const double w = 0.2;
  const ImmPredictor::Ct x0 = turning_state(w);
  const double v = std::hypot(x0[1], x0[3]);
  const double cx = x0[0] - x0[3] / w, cy = x0[2] + x0[1] / w;
  for (double t : {0.2, 1.0, 7.5, 31.4}) {
    const auto x = ImmPredictor::ct_transition(x0, t, nullptr);
    EXPECT_NEAR(std::hypot(x[0] - cx, x[2] - cy), v / w, 1e-9) << t;
    EXPECT_NEAR(std::hypot(x[1], x[3]), v, 1e-9) << t;
    // heading turned by w t
    EXPECT_NEAR(std::remainder(std::atan2(x[3], x[1]) - std::atan2(x0[3], x0[1]) - w * t, 2 * M_PI),
                0.0, 1e-9);
    EXPECT_NEAR(x[5], 1000 + 2 * t, 1e-9);
  }
  // Ten steps of 0.1 s are one step of 1 s.
  ImmPredictor::Ct x = x0;
  for (int k = 0; k < 10; ++k)
    x = ImmPredictor::ct_transition(x, 0.1, nullptr);
  EXPECT_EIGEN_NEAR(x, ImmPredictor::ct_transition(x0, 1.0, nullptr), 1e-9);
}

TEST(CoordinatedTurn, JacobianMatchesFiniteDifferences) {
  for (double w : {0.15, 1e-7, 0.0}) { // the closed form and the series near w = 0
    const ImmPredictor::Ct x0 = turning_state(w);
    ImmPredictor::CtCov F;
    ImmPredictor::ct_transition(x0, 0.5, &F);
    ImmPredictor::CtCov numeric;
    for (int j = 0; j < 7; ++j) {
      const double h = j == 4 ? 1e-6 : 1e-4;
      ImmPredictor::Ct up = x0, down = x0;
      up[j] += h;
      down[j] -= h;
      numeric.col(j) = (ImmPredictor::ct_transition(up, 0.5, nullptr) -
                        ImmPredictor::ct_transition(down, 0.5, nullptr)) /
                       (2 * h);
    }
    EXPECT_EIGEN_NEAR(F, numeric, 1e-6);
  }
}

// Straight flight without noise: both models predict it exactly.
TEST(Imm, PredictsStraightFlightExactly) {
  ImmParameters p;
  p.measurement_noise = 0.01;
  ImmPredictor imm(p);
  Eigen::Vector3d z;
  for (int k = 0; k < 100; ++k) {
    const double t = 0.2 * k;
    z << 5 + 30 * t, -2 + 12 * t, 800 + 1.5 * t;
    const auto *next = imm.step(t, z, true, t + 0.2);
    if (k == 0) {
      EXPECT_EQ(next, nullptr);
      continue;
    }
    ASSERT_NE(next, nullptr);
    const Eigen::Vector3d truth(5 + 30 * (t + 0.2), -2 + 12 * (t + 0.2), 800 + 1.5 * (t + 0.2));
    EXPECT_EIGEN_NEAR(*next, truth, 1e-6);
  }
}

// Straight for 40 s, a coordinated turn at 0.2 rad/s (about a 31 deg bank at
// 30 m/s) for 40 s, straight again; 0.5 m noise. The turn model's probability
// rises in the turn and falls after it.
TEST(Imm, ModeProbabilityMovesToTheTurnModelDuringATurn) {
  ImmParameters p;
  p.measurement_noise = 0.5;
  ImmPredictor imm(p);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.5);
  const double v = 30, w = 0.2, dt = 0.2;
  double straight = 0, turning = 0, after = 0;
  int n_straight = 0, n_turning = 0, n_after = 0;
  for (int k = 0; k <= 600; ++k) {
    const double t = k * dt;
    double x, y;
    if (t <= 40) {
      x = v * t;
      y = 0;
    } else if (t <= 80) { // centre (v * 40, v / w), counter-clockwise
      const double a = w * (t - 40);
      x = v * 40 + v / w * std::sin(a);
      y = v / w * (1 - std::cos(a));
    } else {
      const double a = w * 40;
      const double x1 = v * 40 + v / w * std::sin(a), y1 = v / w * (1 - std::cos(a));
      x = x1 + v * std::cos(a) * (t - 80);
      y = y1 + v * std::sin(a) * (t - 80);
    }
    const Eigen::Vector3d z(x + noise(rng), y + noise(rng), 1000 + noise(rng));
    imm.step(t, z, true, t + dt);
    const double ct = imm.mode_probabilities()[1];
    EXPECT_NEAR(imm.mode_probabilities()[0] + ct, 1.0, 1e-12);
    if (t > 20 && t <= 40)
      straight += ct, ++n_straight;
    else if (t > 50 && t <= 80)
      turning += ct, ++n_turning;
    else if (t > 100)
      after += ct, ++n_after;
  }
  straight /= n_straight;
  turning /= n_turning;
  after /= n_after;
  EXPECT_GT(turning, 0.75) << straight << " " << after;
  EXPECT_LT(straight, 0.5);
  RecordProperty("mu_ct", fmt_values(straight, turning, after));
  EXPECT_LT(after, 0.5);
  EXPECT_GT(turning, straight + 0.4) << straight << " " << turning << " " << after;
}

TEST(Imm, PredictsThroughMissingSamples) {
  ImmPredictor imm;
  Eigen::Vector3d z;
  for (int k = 0; k < 10; ++k) {
    z << 10.0 * k, 0, 100;
    imm.step(k, z, true, k + 1);
  }
  const auto *next = imm.step(10, z, false, 11);
  ASSERT_NE(next, nullptr);
  EXPECT_NEAR((*next)[0], 110.0, 1e-3);
}

TEST(Imm, BadParametersThrowNamingTheValue) {
  const auto message = [](ImmParameters p) {
    try {
      ImmPredictor{p};
    } catch (const std::invalid_argument &e) {
      return std::string(e.what());
    }
    return std::string();
  };
  ImmParameters p;
  p.stay_probability = 1.0;
  EXPECT_EQ(message(p), "parameter 'stay_probability' must be in (0, 1), got 1");
  p = {};
  p.measurement_noise = 0;
  EXPECT_EQ(message(p), "parameter 'measurement_noise' must be > 0, got 0");
  p = {};
  p.turn_rate_noise = -1;
  EXPECT_EQ(message(p), "parameter 'turn_rate_noise' must be >= 0, got -1");
  ImmPredictor imm;
  EXPECT_THROW(imm.step(0, Eigen::Vector2d(1, 2), true, 1), std::invalid_argument);
}

} // namespace

namespace {

// [p v] white-noise acceleration over dt, written from Bar-Shalom 6.3.2.
Eigen::Matrix2d dwna_by_hand(double dt, double sigma) {
  Eigen::Matrix2d q;
  q << std::pow(dt, 4) / 4, std::pow(dt, 3) / 2, std::pow(dt, 3) / 2, dt * dt;
  return sigma * sigma * q;
}

// Horizons by hand from each model's estimate: CV and CT each predicted h
// steps of dt (the CT by its exact transition and Jacobian), weights
// (Pi^T)^h mu, and the position mixture with the spread of the means.
TEST(Imm, ForecastIsTheMixtureOfBothModelsPredictionsWithMarkovWeights) {
  ImmParameters p;
  p.measurement_noise = 0.5;
  ImmPredictor imm(p);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.5);
  const double v = 30, w = 0.2, dt = 0.2;
  const Eigen::VectorXd *next = nullptr;
  double t = 0;
  for (int k = 0; k <= 120; ++k) { // a turn from the start
    t = k * dt;
    const double a = w * t;
    const Eigen::Vector3d z(v / w * std::sin(a) + noise(rng),
                            v / w * (1 - std::cos(a)) + noise(rng), 1000 + noise(rng));
    next = imm.step(t, z, true, t + dt);
  }
  ASSERT_NE(next, nullptr);
  const Eigen::Vector3d step_prediction = *next;
  const Eigen::Matrix3d step_covariance = *imm.covariance();
  const std::vector<int> horizons = {1, 3, 10};
  std::vector<double> times;
  for (int h : horizons)
    times.push_back(t + h * dt);
  Forecast out;
  ASSERT_TRUE(imm.forecast(times, out));
  ASSERT_EQ(out.mean.cols(), 3);
  ASSERT_EQ(out.covariance.size(), 3u);
  EXPECT_EIGEN_NEAR(out.mean.col(0), step_prediction, 0.0);
  EXPECT_EIGEN_NEAR(out.covariance[0], step_covariance, 0.0);

  for (std::size_t i = 0; i < horizons.size(); ++i) {
    ImmPredictor::Cv xv = imm.cv_state();
    ImmPredictor::CvCov Pv = imm.cv_covariance();
    ImmPredictor::Ct xc = imm.ct_state();
    ImmPredictor::CtCov Pc = imm.ct_covariance();
    double mu = imm.mode_probabilities()[0];
    for (int s = 0; s < horizons[i]; ++s) {
      ImmPredictor::CvCov F = ImmPredictor::CvCov::Identity(), Q = ImmPredictor::CvCov::Zero();
      for (int a = 0; a < 3; ++a) {
        F(2 * a, 2 * a + 1) = dt;
        Q.block<2, 2>(2 * a, 2 * a) = dwna_by_hand(dt, p.cv_process_noise);
      }
      xv = F * xv;
      Pv = F * Pv * F.transpose() + Q;
      ImmPredictor::CtCov J, Qc = ImmPredictor::CtCov::Zero();
      xc = ImmPredictor::ct_transition(xc, dt, &J);
      Qc.block<2, 2>(0, 0) = Qc.block<2, 2>(2, 2) = dwna_by_hand(dt, p.ct_process_noise);
      Qc.block<2, 2>(5, 5) = dwna_by_hand(dt, p.cv_process_noise);
      Qc(4, 4) = std::pow(p.turn_rate_noise * dt, 2);
      Pc = J * Pc * J.transpose() + Qc;
      mu = p.stay_probability * mu + (1 - p.stay_probability) * (1 - mu);
    }
    const Eigen::Vector3d a(xv[0], xv[2], xv[4]), b(xc[0], xc[2], xc[5]);
    const Eigen::Vector3d mean = mu * a + (1 - mu) * b;
    Eigen::Matrix3d Pa, Pb;
    const int cv[3] = {0, 2, 4}, ct[3] = {0, 2, 5};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        Pa(r, c) = Pv(cv[r], cv[c]);
        Pb(r, c) = Pc(ct[r], ct[c]);
      }
    const Eigen::Matrix3d P = mu * (Pa + (a - mean) * (a - mean).transpose()) +
                              (1 - mu) * (Pb + (b - mean) * (b - mean).transpose());
    SCOPED_TRACE("h " + std::to_string(horizons[i]));
    EXPECT_EIGEN_NEAR(out.mean.col(i), mean, 1e-9 * mean.norm());
    EXPECT_EIGEN_NEAR(out.covariance[i], P, 1e-9 * P.norm());
  }
  // Uncertainty grows with the horizon.
  EXPECT_LT(out.covariance[0].trace(), out.covariance[1].trace());
  EXPECT_LT(out.covariance[1].trace(), out.covariance[2].trace());
}

} // namespace

// The CA model of `models: cv-ct-ca` is ca-kalman's per axis, on [x vx y vy z vz ax ay az].
TEST(ImmWithCa, TheCaModelIsTheConstantAccelerationKalmansPerAxis) {
  const double dt = 0.4, sigma = 1.5;
  const Eigen::MatrixXd F = ImmPredictor::ca_transition(dt);
  const Eigen::MatrixXd Q = ImmPredictor::ca_process_covariance(dt, sigma);
  const auto F1 = ConstantAccelerationKalman::transition(dt);
  const auto Q1 = ConstantAccelerationKalman::process_covariance(dt, sigma);
  for (int k = 0; k < 3; ++k) {
    const int at[3] = {2 * k, 2 * k + 1, 6 + k};
    Eigen::Matrix3d f, q;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        f(r, c) = F(at[r], at[c]);
        q(r, c) = Q(at[r], at[c]);
      }
    EXPECT_EIGEN_NEAR(f, F1, 0.0);
    EXPECT_EIGEN_NEAR(q, Q1, 1e-15);
  }
  // No coupling between axes.
  EXPECT_EQ(F(0, 3), 0.0);
  EXPECT_EQ(Q(0, 7), 0.0);
}

TEST(ImmWithCa, FollowsAnAccelerationWithTheCaModeAndBeatsTheTwoModelImm) {
  // Straight and level for 20 s, then 3 m/s^2 along track for 20 s, 0.2 s samples, 0.5 m noise.
  ImmParameters p;
  p.measurement_noise = 0.5;
  ImmParameters with = p;
  with.with_ca = true;
  ImmPredictor two(p), three(with);
  std::mt19937_64 rng(8);
  std::normal_distribution<double> noise(0.0, 0.5);
  const auto truth = [](double t) {
    const double x = t <= 20 ? 30 * t : 600 + 30 * (t - 20) + 1.5 * (t - 20) * (t - 20);
    return Eigen::Vector3d(x, 0.5 * x, 1000);
  };
  double e2 = 0, e3 = 0, ca = 0;
  int n = 0;
  const double dt = 0.2;
  for (int k = 0; k <= 200; ++k) {
    const double t = k * dt;
    const Eigen::Vector3d z = truth(t) + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const Eigen::VectorXd *a = two.step(t, z, true, t + dt);
    const Eigen::VectorXd *b = three.step(t, z, true, t + dt);
    double sum = 0;
    for (double m : three.mode_probabilities())
      sum += m;
    EXPECT_NEAR(sum, 1.0, 1e-12);
    if (t > 25 && a && b) {
      e2 += (*a - truth(t + dt)).squaredNorm();
      e3 += (*b - truth(t + dt)).squaredNorm();
      ca += three.mode_probabilities()[2];
      ++n;
    }
  }
  EXPECT_GT(ca / n, 0.6); // the CA mode holds the accelerating segment
  EXPECT_LT(e3, 0.8 * e2) << std::sqrt(e3 / n) << " " << std::sqrt(e2 / n);
  EXPECT_EQ(three.counters().count("ca_probability"), 1u);
  EXPECT_EQ(two.counters().count("ca_probability"), 0u);
  // A horizon of one sample is the step's own prediction, exactly.
  const Eigen::VectorXd step = *three.step(40.2, truth(40.2), true, 40.4);
  Forecast f;
  ASSERT_TRUE(three.forecast({40.4, 41.4}, f));
  EXPECT_EIGEN_NEAR(f.mean.col(0), step, 0.0);
  EXPECT_EQ(three.ca_state().size(), 9);
}
