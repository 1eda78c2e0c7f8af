// Experiment 3's learners on the dynamic split window: KLMS, KRLS (dlib),
// epsilon-SVR (libsvm) and the LSTM, each replacing the mapping f of Eq. 2.
#include "chaostrack/predictor/factory.hpp"
#include "chaostrack/predictor/learners/kernel_learners.hpp"
#include "chaostrack/predictor/learners/lstm.hpp"
#include "chaostrack/predictor/learners/windowed_regression.hpp"

#include "eigen_test_helpers.hpp"
#include "test_helpers.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <string>

using namespace chaostrack::predictor;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::unique_ptr<WindowRegressor> learner(const std::string &which, std::uint64_t seed = 1) {
  if (which == "klms")
    return std::make_unique<Klms>();
  if (which == "krls")
    return std::make_unique<Krls>();
  if (which == "svr")
    return std::make_unique<EpsilonSvr>();
  LstmOptions o;
  o.seed = seed;
  return std::make_unique<Lstm>(o);
}

// The largest |prediction - truth| from sample `from` on, over a series.
double worst_error(WindowedRegressionPredictor &p, const std::function<double(int)> &x, int n,
                   int from) {
  double worst = 0;
  for (int k = 0; k + 1 < n; ++k) {
    const auto next = p.step(k, x(k), k + 1);
    if (k + 1 >= from) {
      EXPECT_TRUE(next.has_value()) << "no prediction of sample " << k + 1;
      if (next)
        worst = std::max(worst, std::abs(*next - x(k + 1)));
    }
  }
  return worst;
}

class EveryLearner : public ::testing::TestWithParam<std::string> {};

// A ramp: the increments are constant, so f(X) = x(n) + the mean increment
// is exact whatever the learner.
TEST_P(EveryLearner, PredictsALinearSeriesExactly) {
  WindowedRegressionOptions o;
  o.delay = 2;
  o.memory = 2;
  WindowedRegressionPredictor p(o, learner(GetParam()));
  const auto ramp = [](int k) { return 3.0 + 0.7 * k; };
  EXPECT_LT(worst_error(p, ramp, 120, 20), 1e-9);
}

// On the ramp every horizon is exact too: the iterated map keeps adding the
// constant increment.
TEST_P(EveryLearner, ForecastsALinearSeriesExactlyAtEveryHorizon) {
  WindowedRegressionOptions o;
  o.delay = 2;
  o.memory = 2;
  WindowedRegressionPredictor p(o, learner(GetParam()));
  const auto ramp = [](int k) { return 3.0 + 0.7 * k; };
  for (int k = 0; k < 60; ++k) {
    const auto next = p.step(k, ramp(k), k + 1);
    if (!next)
      continue;
    ScalarForecast out;
    ASSERT_TRUE(p.forecast({k + 1.0, k + 5.0, k + 25.0}, out));
    EXPECT_EQ(out.mean[0], *next);
    EXPECT_NEAR(out.mean[1], ramp(k + 5), 1e-9);
    EXPECT_NEAR(out.mean[2], ramp(k + 25), 1e-8);
    EXPECT_TRUE(out.variance.empty());
  }
}

// A sine of period 25 samples, window 50: the delay vector (tau 6, about a
// quarter period) traces a closed curve the learner interpolates.
TEST_P(EveryLearner, PredictsASineAfterWarmUp) {
  WindowedRegressionOptions o;
  o.delay = 6;
  o.memory = 2;
  o.window = 50;
  WindowedRegressionPredictor p(o, learner(GetParam()));
  const auto sine = [](int k) { return 5.0 * std::sin(2 * kPi * k / 25.0); };
  const double worst = worst_error(p, sine, 300, 100);
  // Per learner, what it reaches with margin; the amplitude is 5 and one
  // step changes the sine by up to 1.25.
  const double tol = GetParam() == "krls"   ? 5e-3
                     : GetParam() == "svr"  ? 0.02
                     : GetParam() == "lstm" ? 0.04
                                            : 0.05;
  EXPECT_LT(worst, tol) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Experiment3, EveryLearner,
                         ::testing::Values("klms", "krls", "svr", "lstm"));

// Samples of a smooth function of two inputs on [-1, 1]^2.
struct Data {
  Eigen::MatrixXd X;
  Eigen::VectorXd y;
};
Data smooth_data(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Data d{Eigen::MatrixXd(n, 2), Eigen::VectorXd(n)};
  for (int i = 0; i < n; ++i) {
    d.X(i, 0) = u(rng);
    d.X(i, 1) = u(rng);
    d.y[i] = std::sin(2 * d.X(i, 0)) + 0.5 * d.X(i, 1) * d.X(i, 1);
  }
  return d;
}

// The kernel dlib's krls works with: the Gaussian plus a constant 0.01
// (dlib's tau, an implicit bias term).
Eigen::MatrixXd krls_kernel(const Eigen::MatrixXd &A, const Eigen::MatrixXd &B, double gamma) {
  Eigen::MatrixXd K(A.rows(), B.rows());
  for (int i = 0; i < A.rows(); ++i)
    for (int j = 0; j < B.rows(); ++j)
      K(i, j) = std::exp(-gamma * (A.row(i) - B.row(j)).squaredNorm()) + 0.01;
  return K;
}

// With a tolerance so small that every sample enters the dictionary, KRLS is
// kernel ridge regression (ridge -> 0) on those samples: a = K^-1 y.
TEST(Krls, MatchesBatchKernelRegressionWhenEverySampleIsInTheDictionary) {
  const Data d = smooth_data(20, 4);
  KrlsOptions o;
  o.kernel_width = 0.3;
  o.tolerance = 1e-10;
  Krls krls(o);
  krls.fit(d.X, d.y);
  ASSERT_EQ(krls.dictionary().rows(), 20);
  const double gamma = 1.0 / (2 * 0.3 * 0.3);
  EXPECT_DOUBLE_EQ(krls.gamma(), gamma);
  const Eigen::VectorXd a = krls_kernel(d.X, d.X, gamma).ldlt().solve(d.y);
  const Data test = smooth_data(30, 5);
  const Eigen::VectorXd batch = krls_kernel(test.X, d.X, gamma) * a;
  for (int i = 0; i < test.X.rows(); ++i)
    EXPECT_NEAR(krls.predict(test.X.row(i)), batch[i], 1e-8) << "test point " << i;
}

// With sparsification, Engel's KRLS solves min |y - A K_DD a|^2 over the
// dictionary D, where row i of A is sample i's projection onto the dictionary
// as it stood when the sample arrived (a unit row for a sample that joined
// it). Rebuilt here in batch from the dictionary KRLS chose.
TEST(Krls, MatchesTheBatchSolutionOnItsSparseDictionary) {
  const Data d = smooth_data(80, 4);
  KrlsOptions o;
  o.kernel_width = 0.5;
  o.tolerance = 1e-3;
  Krls krls(o);
  krls.fit(d.X, d.y);
  const Eigen::MatrixXd D = krls.dictionary();
  const int n = static_cast<int>(D.rows());
  ASSERT_GT(n, 5);
  ASSERT_LT(n, 80); // ALD left samples out
  const double gamma = krls.gamma();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(80, n);
  int joined = 0;
  for (int i = 0; i < 80; ++i) {
    if (joined < n && d.X.row(i) == D.row(joined)) {
      A(i, joined++) = 1.0;
      continue;
    }
    const Eigen::MatrixXd Dk = D.topRows(joined);
    const Eigen::VectorXd k = krls_kernel(Dk, d.X.row(i), gamma);
    A.row(i).head(joined) = krls_kernel(Dk, Dk, gamma).ldlt().solve(k).transpose();
  }
  ASSERT_EQ(joined, n);
  const Eigen::MatrixXd Kdd = krls_kernel(D, D, gamma);
  const Eigen::VectorXd a = Kdd.ldlt().solve((A.transpose() * A).ldlt().solve(A.transpose() * d.y));
  const Data test = smooth_data(30, 5);
  const Eigen::VectorXd batch = krls_kernel(test.X, D, gamma) * a;
  for (int i = 0; i < test.X.rows(); ++i)
    EXPECT_NEAR(krls.predict(test.X.row(i)), batch[i], 1e-6) << "test point " << i;
}

TEST(Klms, DictionaryStaysWithinItsCap) {
  const Data d = smooth_data(200, 6);
  KlmsOptions o;
  o.max_dictionary = 12;
  o.novelty_distance = 0.0; // every sample novel: only the cap limits it
  Klms klms(o);
  klms.fit(d.X, d.y);
  EXPECT_EQ(klms.dictionary_size(), 12);
  o.max_dictionary = 100;
  o.novelty_distance = 0.5; // half a kernel width apart
  Klms sparse(o);
  sparse.fit(d.X, d.y);
  EXPECT_LT(sparse.dictionary_size(), 100);
  EXPECT_GT(sparse.dictionary_size(), 3);
}

// One KLMS update by hand: the first sample becomes a centre with
// coefficient eta * y, so f(x) = eta y1 k(x1, x).
TEST(Klms, FirstUpdateByHand) {
  KlmsOptions o;
  o.kernel_width = 1.0;
  o.passes = 1;
  Klms klms(o);
  Eigen::MatrixXd X(1, 2);
  X << 0.5, -0.5;
  const Eigen::VectorXd y = Eigen::VectorXd::Constant(1, 2.0);
  klms.fit(X, y);
  Eigen::RowVectorXd q(2);
  q << 0.0, 0.0;
  // |q - x1|^2 = 0.5, gamma = 1/2: f(q) = 0.5 * 2 * exp(-0.25).
  EXPECT_NEAR(klms.predict(q), 0.5 * 2.0 * std::exp(-0.25), 1e-15);
}

// Quantised KLMS (Chen, Zhao, Zhu and Principe 2012) written out step by step
// on 6 samples and 2 passes: a sample within delta_1 of a centre updates that
// centre's coefficient instead of adding one. Nine of the twelve updates here
// merge, so the quantised branch is what is checked.
TEST(Klms, QuantisedUpdatesMatchAStepByStepRecomputation) {
  KlmsOptions o;
  o.kernel_width = 1.0; // gamma = 1/2
  o.novelty_distance = 0.9;
  o.step_size = 0.4;
  o.passes = 2;
  Eigen::MatrixXd X(6, 2);
  X << 0, 0, 0.3, 0.1, 2, 1, 2.2, 1.1, -1, 0.5, 0.1, -0.2;
  Eigen::VectorXd y(6);
  y << 1, 1.2, -0.5, -0.4, 0.8, 0.9;
  Klms klms(o);
  klms.fit(X, y);

  std::vector<Eigen::RowVectorXd> centres;
  std::vector<double> a;
  const double gamma = 0.5, delta2 = 0.9 * 0.9 * 1.0; // (delta_1 s)^2
  const auto f = [&](const Eigen::RowVectorXd &x) {
    double v = 0;
    for (std::size_t j = 0; j < centres.size(); ++j)
      v += a[j] * std::exp(-gamma * (centres[j] - x).squaredNorm());
    return v;
  };
  int merged = 0;
  for (int pass = 0; pass < 2; ++pass)
    for (int l = 0; l < 6; ++l) {
      const Eigen::RowVectorXd x = X.row(l);
      const double e = y[l] - f(x);
      if (std::abs(e) <= 1e-3)
        continue;
      std::size_t nearest = 0;
      for (std::size_t j = 1; j < centres.size(); ++j)
        if ((centres[j] - x).squaredNorm() < (centres[nearest] - x).squaredNorm())
          nearest = j;
      if (centres.empty() || (centres[nearest] - x).squaredNorm() > delta2) {
        centres.push_back(x);
        a.push_back(0.4 * e);
      } else {
        a[nearest] += 0.4 * e;
        ++merged;
      }
    }
  EXPECT_EQ(klms.dictionary_size(), static_cast<int>(centres.size()));
  EXPECT_EQ(merged, 9);
  const std::vector<Eigen::RowVectorXd> queries = {X.row(0), X.row(3),
                                                   Eigen::RowVectorXd::Constant(2, 0.7)};
  for (const auto &q : queries)
    EXPECT_NEAR(klms.predict(q), f(q), 1e-14);
}

TEST(MedianDistance, ByHand) {
  Eigen::MatrixXd X(3, 1);
  X << 0, 1, 3; // distances 1, 3, 2
  EXPECT_DOUBLE_EQ(median_distance(X), 2.0);
  EXPECT_DOUBLE_EQ(median_distance(Eigen::MatrixXd::Zero(4, 2)), 1.0); // all coincide
}

// The hand-written backpropagation through time against central differences.
TEST(Lstm, GradientMatchesFiniteDifferences) {
  LstmOptions o;
  o.hidden = 3;
  o.seed = 9;
  Lstm lstm(o);
  const Data d = smooth_data(6, 8);
  Eigen::VectorXd g;
  lstm.loss(d.X, d.y, &g);
  const Eigen::VectorXd theta = lstm.parameters();
  ASSERT_EQ(theta.size(), 4 * 3 * (3 + 2) + 3 + 1);
  Eigen::VectorXd numeric(theta.size());
  const double h = 1e-6;
  for (Eigen::Index k = 0; k < theta.size(); ++k) {
    Eigen::VectorXd t = theta;
    t[k] += h;
    lstm.set_parameters(t);
    const double up = lstm.loss(d.X, d.y, nullptr);
    t[k] -= 2 * h;
    lstm.set_parameters(t);
    numeric[k] = (up - lstm.loss(d.X, d.y, nullptr)) / (2 * h);
  }
  EXPECT_EIGEN_NEAR(g, numeric, 1e-8);
  EXPECT_GT(g.cwiseAbs().maxCoeff(), 1e-3); // not a vacuous comparison
}

TEST(Lstm, TrainingLowersTheLossAndIsSeeded) {
  const Data d = smooth_data(40, 10);
  LstmOptions o;
  o.seed = 5;
  Lstm a(o), b(o);
  o.seed = 6;
  Lstm c(o);
  const double before = a.loss(d.X, d.y, nullptr);
  a.fit(d.X, d.y);
  b.fit(d.X, d.y);
  c.fit(d.X, d.y);
  EXPECT_LT(a.loss(d.X, d.y, nullptr), 0.1 * before);
  EXPECT_EQ(a.parameters(), b.parameters());
  EXPECT_NE(a.parameters(), c.parameters());
}

using chaostrack::test::message_of;

TEST(Learners, BadParametersThrowNamingTheValue) {
  KlmsOptions k;
  k.step_size = 2.5;
  EXPECT_EQ(message_of([&] { Klms{k}; }), "parameter 'step_size' must be in (0, 2), got 2.5");
  KrlsOptions r;
  r.max_dictionary = 0;
  EXPECT_EQ(message_of([&] { Krls{r}; }),
            "parameter 'max_dictionary' must be in [1, 100000], got 0");
  SvrOptions s;
  s.C = -1;
  EXPECT_EQ(message_of([&] { EpsilonSvr{s}; }), "parameter 'C' must be > 0, got -1");
  LstmOptions l;
  l.hidden = 0;
  EXPECT_EQ(message_of([&] { Lstm{l}; }), "parameter 'hidden' must be in [1, 256], got 0");
  WindowedRegressionOptions w;
  w.window = 2;
  EXPECT_EQ(message_of([&] { WindowedRegressionPredictor(w, std::make_unique<Klms>()); }),
            "parameter 'window' must be in [3, 100000], got 2");
  // Through the factory, the error names the parameter.
  Parameters p;
  p.set("kernel_width", -1.0);
  try {
    make_predictor({"krls", "", p}, 3);
    ADD_FAILURE() << "no error";
  } catch (const ParameterError &e) {
    EXPECT_EQ(e.key(), "kernel_width");
  }
}

TEST(Learners, SameSeedSameBitsThroughTheFactory) {
  const auto run = [](double seed) {
    Parameters p;
    p.set("seed", seed);
    p.set("initial_epochs", 20.0);
    p.set("epochs", 5.0);
    auto lstm = make_predictor({"lstm", "", p}, 1);
    std::vector<double> out;
    Eigen::VectorXd x(1);
    for (int k = 0; k < 60; ++k) {
      x[0] = std::sin(0.3 * k) + 0.01 * k * k;
      if (const auto *next = lstm->step(k, x, true, k + 1))
        out.push_back((*next)[0]);
    }
    return out;
  };
  EXPECT_FALSE(run(1).empty());
  EXPECT_EQ(run(1), run(1));
  EXPECT_NE(run(1), run(2));
}

} // namespace

namespace {

// The wild-prediction guard by hand: the limit is ten of the window's largest
// steps; with flags, only steps between observed samples count.
TEST(GuardPrediction, LimitsToTenLargestObservedSteps) {
  Eigen::VectorXd w(6);
  w << 0, 1, 2, 3, 50, 5; // sample 4 a stand-in that was far off
  double p = 60;
  EXPECT_FALSE(guard_prediction(w, p)); // |60 - 5| < 10 x 47
  EXPECT_EQ(p, 60);
  const char observed[] = {1, 1, 1, 1, 0, 1};
  EXPECT_TRUE(guard_prediction(w, p, observed)); // largest observed step 1: limit 10
  EXPECT_EQ(p, 5 + 1);                           // constant velocity from the step 2 -> 3
  p = 14.5;
  EXPECT_FALSE(guard_prediction(w, p, observed));
  p = std::nan("");
  EXPECT_TRUE(guard_prediction(w, p));
  EXPECT_EQ(p, 5 + (5 - 50)); // without flags, the newest step
}

// Rows built on a stand-in are left out of the fit. At step k the window
// holds samples k-19..k; row l (L = 17 rows) uses samples k-19+l, k-17+l
// (the phase point, m = 2, tau = 2) and k-16+l (its target), so the missing
// sample 30 removes the rows l in {49-k, 47-k, 46-k} that lie in [0, 16].
class RowCounter final : public WindowRegressor {
public:
  std::vector<int> rows;
  void fit(const Eigen::Ref<const Eigen::MatrixXd> &X,
           const Eigen::Ref<const Eigen::VectorXd> &) override {
    rows.push_back(static_cast<int>(X.rows()));
  }
  double predict(const Eigen::Ref<const Eigen::RowVectorXd> &) override { return 0.0; }
};

// A mapping that predicts the same standardised increment c everywhere: each
// iterate adds the step's own increment again, x(n + h) = x(n) + h (x(n+1) - x(n)).
class ConstantIncrement final : public WindowRegressor {
public:
  void fit(const Eigen::Ref<const Eigen::MatrixXd> &,
           const Eigen::Ref<const Eigen::VectorXd> &) override {}
  double predict(const Eigen::Ref<const Eigen::RowVectorXd> &) override { return 0.3; }
};

TEST(WindowedRegression, ForecastFeedsTheMapItsOwnPredictions) {
  WindowedRegressionOptions o;
  o.delay = 1;
  o.memory = 2;
  WindowedRegressionPredictor p(o, std::make_unique<ConstantIncrement>());
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0.0, 0.1);
  int checked = 0;
  for (int k = 0; k < 60; ++k) {
    const double x = std::sin(0.2 * k) + noise(rng);
    const auto next = p.step(k, x, k + 1);
    if (!next)
      continue;
    ScalarForecast out;
    ASSERT_TRUE(p.forecast({k + 1.0, k + 2.0, k + 4.0}, out));
    const double increment = *next - x;
    EXPECT_NEAR(out.mean[1], x + 2 * increment, 1e-12 * (1 + std::abs(x)));
    EXPECT_NEAR(out.mean[2], x + 4 * increment, 1e-12 * (1 + std::abs(x)));
    ++checked;
  }
  EXPECT_GT(checked, 30);
}

TEST(WindowedRegression, RowsOnAStandInAreLeftOutOfTheFit) {
  WindowedRegressionOptions o;
  o.delay = 2;
  o.memory = 2;
  o.window = 20;
  o.dynamic_window = false;
  auto counter = std::make_unique<RowCounter>();
  RowCounter *seen = counter.get();
  WindowedRegressionPredictor p(o, std::move(counter));
  for (int k = 0; k < 60; ++k) {
    const double x = 0.01 * k * k; // increments vary: the regressor is used
    p.step(k, k == 30 ? std::nullopt : std::optional<double>(x), k + 1);
  }
  ASSERT_EQ(seen->rows.size(), 41u); // fits at k = 19..59
  for (int k = 19; k < 60; ++k) {
    int removed = 0;
    for (int l : {49 - k, 47 - k, 46 - k})
      removed += l >= 0 && l <= 16 ? 1 : 0;
    EXPECT_EQ(seen->rows[k - 19], 17 - removed) << "k = " << k;
  }
  EXPECT_EQ(seen->rows[33 - 19], 14); // e.g. k = 33: all three rows in the window
}

} // namespace
