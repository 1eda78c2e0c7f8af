// The OTP-SSCT predictor (Algorithm 1) and its residual compensation.
#include "chaostrack/predictor/factory.hpp"
#include "chaostrack/predictor/otp_ssct/otp_ssct.hpp"
#include "chaostrack/predictor/otp_ssct/residual_compensator.hpp"

#include "eigen_test_helpers.hpp"
#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <tuple>

#include <cmath>
#include <random>

using namespace chaostrack::predictor;

namespace {

TEST(ResidualCompensator, RemovesASystematicBias) {
  // Errors that are a linear function of the features are predicted exactly.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd X(30, 3);
  for (int i = 0; i < X.size(); ++i)
    X.data()[i] = u(rng);
  X.col(0).setOnes(); // a constant feature carries a bias
  Eigen::Vector3d theta(0.5, -0.2, 0.1);
  const Eigen::VectorXd e = X * theta;
  ResidualCompensator c(1e-12);
  ASSERT_TRUE(c.fit(X, e));
  EXPECT_EIGEN_NEAR(c.theta(), theta, 1e-9);
  Eigen::RowVector3d newest(1.0, 0.3, -0.4);
  EXPECT_NEAR(c.correction(newest), newest.dot(theta), 1e-9);
  // Too few rows: no fit, no correction.
  EXPECT_FALSE(c.fit(X.topRows(3), e.head(3)));
  EXPECT_EQ(c.correction(newest), 0.0);
}

// x(n+1) = 0.6 x(n) - 0.3 x(n-2) + 0.1 x(n) x(n-2) + 0.05 x(n-2)^2, a Volterra
// model with m = 2, tau = 2, p = 2, started from a fixed history.
Eigen::VectorXd volterra_series(int n) {
  Eigen::VectorXd x(n);
  x[0] = 0.9;
  x[1] = -0.4;
  x[2] = 0.7;
  for (int k = 2; k + 1 < n; ++k)
    x[k + 1] = 0.6 * x[k] - 0.3 * x[k - 2] + 0.1 * x[k] * x[k - 2] + 0.05 * x[k - 2] * x[k - 2] +
               0.5 * std::sin(0.7 * k); // an input keeps it from decaying
  return x;
}

TEST(OtpSsct, PredictsExactlyASeriesFromAKnownVolterraModel) {
  // A pure Volterra recursion (m 2, tau 2, p 2, constant): predicted exactly.
  Eigen::VectorXd x(120);
  x[0] = 0.5;
  x[1] = -0.2;
  x[2] = 0.3;
  for (int k = 2; k + 1 < x.size(); ++k)
    x[k + 1] =
        1.1 * x[k] - 0.45 * x[k - 2] + 0.2 * x[k] * x[k - 2] - 0.1 * x[k - 2] * x[k - 2] + 0.05;
  OtpSsctOptions o;
  o.exact = true;
  o.delay = 2;
  o.memory = 2;
  o.order = 2;
  o.constant = true;
  o.window = 20;
  OtpSsctPredictor p(o);
  int predicted = 0;
  for (int k = 0; k + 1 < x.size(); ++k) {
    const auto next = p.step(0.1 * k, x[k], 0.1 * (k + 1));
    if (k + 1 < 20) {
      EXPECT_FALSE(next.has_value()) << "no prediction before the first window";
      continue;
    }
    ASSERT_TRUE(next.has_value());
    EXPECT_NEAR(*next, x[k + 1], 1e-8 * (1 + std::abs(x[k + 1]))) << "k = " << k;
    ++predicted;
  }
  EXPECT_EQ(predicted, 100);
  EXPECT_EQ(p.fallbacks(), 0);
  EXPECT_EQ(p.structure()->kernel_count(), 6);
}

TEST(OtpSsct, MissingSamplesShortSeriesAndNeverNaN) {
  const Eigen::VectorXd x = volterra_series(80);
  for (bool exact : {true, false}) {
    OtpSsctOptions o;
    o.exact = exact;
    o.delay = 1;
    o.memory = 2;
    o.window = 20;
    o.pso.iterations = 50;
    OtpSsctPredictor p(o);
    EXPECT_FALSE(p.step(0.0, std::nullopt, 0.1).has_value()); // nothing yet
    for (int k = 0; k + 1 < x.size(); ++k) {
      const bool missing = k % 7 == 3;
      const auto next =
          p.step(0.1 * k, missing ? std::nullopt : std::optional<double>(x[k]), 0.1 * (k + 1));
      if (next) {
        EXPECT_TRUE(std::isfinite(*next));
      }
    }
    EXPECT_GT(p.identifications(), 50);
  }
  // A series shorter than the first window gives no prediction at all.
  OtpSsctOptions o;
  o.window = 30;
  OtpSsctPredictor p(o);
  for (int k = 0; k < 29; ++k)
    EXPECT_FALSE(p.step(k, x[k], k + 1).has_value());
}

TEST(OtpSsct, AWildPredictionFallsBackToConstantVelocity) {
  // A slow ramp, then a parabola: the cubic model fitted on the ramp's
  // window extrapolates the first curved samples far beyond ten of the
  // window's steps, so the guard replaces it by x(k) + x(k) - x(k-1).
  OtpSsctOptions o;
  o.exact = true;
  o.delay = 1;
  o.memory = 3;
  o.window = 20;
  o.dynamic_window = false;
  o.residual_compensation = false;
  OtpSsctPredictor p(o);
  std::vector<double> x;
  int before = 0, fired = 0;
  for (int k = 0; k < 40; ++k) {
    x.push_back(k < 30 ? 0.01 * k : 0.3 + 0.02 * (k - 30) * (k - 30));
    const auto next = p.step(k, x.back(), k + 1);
    if (p.fallbacks() > before) {
      ASSERT_TRUE(next.has_value());
      EXPECT_DOUBLE_EQ(*next, 2 * x[k] - x[k - 1]) << "k = " << k; // constant velocity
      ++fired;
    }
    before = p.fallbacks();
  }
  EXPECT_GE(fired, 1);
  EXPECT_EQ(fired, p.fallbacks());
}

// The logistic map x(n+1) = 3.8 x(n) (1 - x(n)): chaotic, and exactly a
// Volterra model of order 2 with a constant (m 2, tau 1: the lag-1 kernels are 0).
Eigen::VectorXd logistic_series(int n) {
  Eigen::VectorXd x(n);
  x[0] = x[1] = 0.3;
  for (int k = 1; k + 1 < n; ++k)
    x[k + 1] = 3.8 * x[k] * (1 - x[k]);
  return x;
}

OtpSsctOptions logistic_options() {
  OtpSsctOptions o;
  o.delay = 1;
  o.memory = 2;
  o.order = 2;
  o.constant = true;
  o.window = 20;
  o.pso.seed = 5;
  return o;
}

TEST(OtpSsct, ThePaperPsoFitsAVolterraMapWithinTheBoundItsFitnessGives) {
  // Plain fitness (no weights, no compensation, a fixed window): the window's
  // rows X (normalised), targets y exact for the true kernels h*, so the
  // PSO's fitness F = |X h - y|^2 / L = (h - h*)^T A (h - h*), A = X^T X / L,
  // and by Cauchy-Schwarz the normalised error of the next prediction,
  // (h - h*)^T phi, is at most sqrt(F phi^T A^-1 phi). Stated accuracy: RMSE
  // < 0.03 over 160 steps (persistence: 0.47; measured 0.012).
  const Eigen::VectorXd x = logistic_series(200);
  OtpSsctOptions o = logistic_options();
  o.spatiotemporal_weights = false;
  o.residual_compensation = false;
  o.dynamic_window = false;
  OtpSsctPredictor p(o);
  const VolterraStructure s(2, 1, 2, true);
  double ss = 0;
  int n = 0;
  for (int k = 0; k + 1 < x.size(); ++k) {
    const auto next = p.step(k, x[k], k + 1);
    if (!next)
      continue;
    ASSERT_EQ(p.window_length(), 20);
    const Eigen::VectorXd raw = x.segment(k - 19, 20);
    const auto norm = Normalisation::of(raw);
    const Eigen::VectorXd z = (raw.array() - norm.centre) / norm.scale;
    const Eigen::MatrixXd X = s.feature_matrix(z, s.span(), 18); // rows predict z(n + 1)
    const Eigen::VectorXd y = z.segment(s.span() + 1, X.rows());
    const Eigen::VectorXd h = p.kernels();
    const double F = (X * h - y).squaredNorm() / X.rows();
    const Eigen::MatrixXd A = X.transpose() * X / X.rows();
    const Eigen::MatrixXd phi = s.feature_matrix(z, 19, 19).transpose();
    const double bound = std::sqrt(F * (phi.transpose() * A.ldlt().solve(phi))(0, 0));
    const double e = (*next - x[k + 1]) / norm.scale;
    EXPECT_LE(std::abs(e), bound * (1 + 1e-6) + 1e-12) << "k = " << k;
    if (k >= 40) {
      ss += (*next - x[k + 1]) * (*next - x[k + 1]);
      ++n;
    }
  }
  EXPECT_EQ(n, 159);
  EXPECT_LT(std::sqrt(ss / n), 0.03);
}

TEST(OtpSsct, EveryIdentifierRunsInsideTheMethodAndBeatsPersistence) {
  // The whole method (weights, compensation, dynamic window) with each
  // search of experiment 2, and the exact WLS, on the logistic map. Measured
  // RMSE: PSO 0.021, IPSO 0.046, GA 0.017, BAS 0.062, WLS 3e-16; persistence 0.47.
  const Eigen::VectorXd x = logistic_series(200);
  using S = OtpSsctOptions::Search;
  for (const auto &[search, exact, limit] :
       std::vector<std::tuple<S, bool, double>>{{S::pso, false, 0.05},
                                                {S::ipso, false, 0.1},
                                                {S::ga, false, 0.05},
                                                {S::bas, false, 0.12},
                                                {S::pso, true, 1e-12}}) {
    SCOPED_TRACE(to_string(search) + (exact ? " (exact)" : ""));
    OtpSsctOptions o = logistic_options();
    o.search = search;
    o.exact = exact;
    OtpSsctPredictor p(o);
    double ss = 0;
    int n = 0;
    for (int k = 0; k + 1 < x.size(); ++k) {
      const auto next = p.step(k, x[k], k + 1);
      if (next && k >= 40) {
        ss += (*next - x[k + 1]) * (*next - x[k + 1]);
        ++n;
      }
    }
    EXPECT_EQ(n, 159);
    EXPECT_LT(std::sqrt(ss / n), limit);
    EXPECT_EQ(p.identifications(), 180); // one per step from the first window on
    EXPECT_EQ(p.fallbacks(), 0);
  }
}

TEST(OtpSsct, RowsTouchingAStandInAreLeftOutOfTheFit) {
  // The logistic map, exactly a Volterra model: samples 5 and 12 go missing
  // inside the first window, where the stand-in (no prediction yet: the last
  // value) is wrong. Left out of the fit, the rows touching them cannot bend
  // the exact WLS, so every prediction from a phase point of observed samples
  // is exact; with them in the fit the error reaches 0.12. Samples 60 and 61
  // go missing later, stood in for by (exact) predictions.
  const Eigen::VectorXd x = logistic_series(120);
  for (bool compensation : {false, true}) {
    OtpSsctOptions o = logistic_options();
    o.exact = true;
    o.residual_compensation = compensation;
    OtpSsctPredictor p(o);
    int exact = 0;
    for (int k = 0; k + 1 < x.size(); ++k) {
      const bool missing = k == 5 || k == 12 || k == 60 || k == 61;
      const auto next = p.step(k, missing ? std::nullopt : std::optional<double>(x[k]), k + 1);
      if (!next)
        continue;
      ASSERT_TRUE(std::isfinite(*next));
      if (k >= 60 && k <= 62) // the phase point (x(k), x(k-1)) holds a stand-in
        continue;
      EXPECT_NEAR(*next, x[k + 1], 1e-9) << "k = " << k;
      ++exact;
    }
    EXPECT_EQ(exact, 97); // k = 19..118 less 60, 61, 62
    EXPECT_EQ(p.fallbacks(), 0);
  }
}

TEST(OtpSsct, ResidualCompensationAddsEq24sCorrectionLearntFromTheModelsErrors) {
  // Two predictors in lockstep on a series a linear model cannot fit, one
  // with compensation and one without; their models are identified on the
  // same windows, so they differ by exactly the correction of Eqs. 23-24:
  // theta fitted (ridge LS, ResidualCompensator) from the window's phase-point
  // features to the model's online errors of the samples they predict, times
  // the newest phase point, in the window's units.
  Eigen::VectorXd x(200);
  for (int k = 0; k < x.size(); ++k)
    x[k] = std::sin(0.3 * k) + 0.3 * std::sin(0.71 * k);
  OtpSsctOptions o;
  o.exact = true;
  o.delay = 1;
  o.memory = 2;
  o.order = 1;
  o.window = 30;
  o.dynamic_window = false;
  o.residual_compensation = false;
  OtpSsctPredictor plain(o);
  o.residual_compensation = true;
  OtpSsctPredictor compensated(o);
  const VolterraStructure s(2, 1, 1);
  std::vector<double> model_error(x.size(), 0.0); // x(j) - the model's prediction of it
  int checked = 0;
  double largest = 0;
  for (int k = 0; k + 1 < x.size(); ++k) {
    const auto a = plain.step(k, x[k], k + 1), b = compensated.step(k, x[k], k + 1);
    ASSERT_EQ(a.has_value(), b.has_value());
    if (!a)
      continue;
    const Eigen::VectorXd raw = x.segment(k - 29, 30);
    const auto norm = Normalisation::of(raw);
    const Eigen::VectorXd z = (raw.array() - norm.centre) / norm.scale;
    const Eigen::MatrixXd X = s.feature_matrix(z, 1, 28); // phase points predicting 2..29
    Eigen::VectorXd e(X.rows());
    for (int l = 0; l < X.rows(); ++l)
      e[l] = model_error[k - 29 + 1 + l + 1] / norm.scale;
    ResidualCompensator c;
    const double want = c.fit(X, e) ? norm.scale * c.correction(s.feature_matrix(z, 29, 29)) : 0;
    EXPECT_NEAR(*b - *a, want, 1e-9 * (1 + std::abs(want))) << "k = " << k;
    largest = std::max(largest, std::abs(want));
    model_error[k + 1] = x[k + 1] - *a;
    ++checked;
  }
  EXPECT_EQ(checked, 170);  // k = 29..198
  EXPECT_GT(largest, 1e-3); // the correction is not nothing
  EXPECT_EQ(plain.fallbacks() + compensated.fallbacks(), 0);
}

TEST(OtpSsct, TheAutomaticEmbeddingIsChosenOnTheFirstWindow) {
  // tau and m 0: chosen by AMI and Cao on the first window (choose_embedding,
  // tested in test_embedding), not the fallback tau 1, m 2.
  Eigen::VectorXd x(200);
  for (int k = 0; k < x.size(); ++k)
    x[k] = std::sin(2 * 3.14159265358979 * k / 40) + 0.5 * std::sin(2 * 3.14159265358979 * k / 13);
  OtpSsctOptions o;
  o.exact = true;
  o.window = 100;
  OtpSsctPredictor p(o);
  for (int k = 0; k < 120; ++k)
    p.step(k, x[k], k + 1);
  ASSERT_TRUE(p.structure().has_value());
  const Embedding want = choose_embedding(x.head(100), 0, 0, o.max_delay, o.max_memory);
  EXPECT_EQ(p.structure()->delay(), want.delay);
  EXPECT_EQ(p.structure()->memory(), want.memory);
  EXPECT_FALSE(want.delay == 1 && want.memory == 2) << "the estimators fell back";
  const auto counters = p.counters();
  EXPECT_NE(std::find(counters.begin(), counters.end(),
                      std::pair<std::string, double>{"tau", want.delay}),
            counters.end());
}

TEST(OtpSsct, FactoryParametersAndBadValues) {
  Parameters params;
  params.set("tau", std::vector<double>{5, 6, 6});
  params.set("m", 2.0);
  params.set("window", 20.0);
  EXPECT_NO_THROW(make_predictor({"otp-ssct", "", params}, 3));
  EXPECT_NO_THROW(make_predictor({"otp-ssct-wls", "", params}, 3));
  params.set("tau", 2.5);
  EXPECT_THROW(make_predictor({"otp-ssct", "", params}, 3), ParameterError);
  params.set("tau", 1.0);
  params.set("window", 2.0);
  EXPECT_THROW(make_predictor({"otp-ssct", "", params}, 3), std::invalid_argument);
  OtpSsctOptions o;
  o.order = 0;
  EXPECT_THROW(OtpSsctPredictor{o}, std::invalid_argument);
  o = {};
  o.pso.population = 1;
  EXPECT_THROW(OtpSsctPredictor{o}, std::invalid_argument);
}

// What the largest model the settings allow would hold is checked when the
// predictor is made, before anything is allocated (hand counts: C(m + p, p) - 1
// kernels, rows + 4 x population doubles each).
TEST(OtpSsct, SettingsWhoseModelWouldNotFitAreRefusedNamingTheKey) {
  const auto message = [](const OtpSsctOptions &o) {
    return chaostrack::test::message_of([&] { OtpSsctPredictor{o}; });
  };
  OtpSsctOptions o;
  o.order = 6;
  o.max_memory = 20; // C(26, 6) - 1 = 230229 kernels
  EXPECT_EQ(message(o), "order 6 with max_m = 20 makes 230229 Volterra kernels, more than 10000: "
                        "lower order or max_m");
  o.max_memory = 10; // 8007 kernels x (4 x 20 rows + 4 x 100 particles) = 3.8e6 doubles: fits
  EXPECT_EQ(message(o), "");
  o.window = 20000; // 8007 x (80000 + 400) = 6.4e8 doubles = 4.8 GiB
  EXPECT_EQ(message(o), "order 6 with max_m = 10 makes 8007 Volterra kernels; with windows of up "
                        "to 80000 rows and 100 particles they need 4.8 GiB, more than 1 GiB: "
                        "lower order, max_m, max_window or population");
  o.memory = 2; // a fixed m replaces max_m: 27 kernels
  EXPECT_EQ(message(o), "");
  Parameters params;
  params.set("max_window", 1e8);
  EXPECT_EQ(chaostrack::test::message_of([&] {
              make_predictor({"otp-ssct-wls", "", params}, 3);
            }),
            "parameter 'max_window' must be in [0, 100000], got 100000000");
}

} // namespace

// Horizons iterate the identified model: on the logistic map, exactly a
// Volterra model the WLS identifies, the forecast h samples ahead is the map
// iterated h times from the newest sample.
TEST(OtpSsct, ForecastIteratesTheIdentifiedMap) {
  const Eigen::VectorXd x = logistic_series(80);
  OtpSsctOptions o = logistic_options();
  o.exact = true;
  OtpSsctPredictor p(o);
  int checked = 0;
  for (int k = 0; k + 1 < x.size(); ++k) {
    const auto next = p.step(k, x[k], k + 1);
    if (!next || k < 30)
      continue;
    ScalarForecast out;
    ASSERT_TRUE(p.forecast({k + 1.0, k + 2.0, k + 3.0, k + 5.0}, out));
    EXPECT_TRUE(out.variance.empty());
    EXPECT_EQ(out.mean[0], *next);
    double y = x[k];
    std::vector<double> iterated;
    for (int h = 1; h <= 5; ++h)
      iterated.push_back(y = 3.8 * y * (1 - y));
    EXPECT_NEAR(out.mean[1], iterated[1], 1e-7) << "k = " << k;
    EXPECT_NEAR(out.mean[2], iterated[2], 1e-7) << "k = " << k;
    EXPECT_NEAR(out.mean[3], iterated[4], 1e-6) << "k = " << k;
    ++checked;
  }
  EXPECT_GT(checked, 40);
}

// The iterates are guarded as predictions are, with the iterates counted as
// unobserved: by hand on a window 0 1 2 3 whose step's own prediction is 4.
TEST(IterateMap, GuardsEachIterateAgainstTheWindowsObservedSteps) {
  const Eigen::Vector4d window(0, 1, 2, 3);
  std::vector<double> out;
  const auto nan = [](const Eigen::Ref<const Eigen::VectorXd> &) { return std::nan(""); };
  iterate_map(window, nullptr, 4.0, 4, nan, out); // every iterate falls back to the step 3 - 2
  EXPECT_EQ(out, (std::vector<double>{4, 5, 6, 7}));
  const auto wild = [](const Eigen::Ref<const Eigen::VectorXd> &s) { return s[s.size() - 1] + 11; };
  iterate_map(window, nullptr, 4.0, 3, wild, out); // 11 > 10 x the largest observed step
  EXPECT_EQ(out, (std::vector<double>{4, 5, 6}));
  const auto half = [](const Eigen::Ref<const Eigen::VectorXd> &s) {
    return s[s.size() - 1] + 0.5;
  };
  iterate_map(window, nullptr, 4.0, 3, half, out);
  EXPECT_EQ(out, (std::vector<double>{4, 4.5, 5}));
  EXPECT_EQ(samples_ahead(10.0, 10.2, 11.0), 5);
  EXPECT_EQ(samples_ahead(10.0, 10.2, 10.1), 1); // at least the next sample
}
