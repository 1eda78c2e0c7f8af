// Forecasting by analogues: closed forms (a line, a circle at constant
// speed) and a brute-force reference of the same definition (features by
// explicit loops, the K nearest by sorting every live window).
#include "chaostrack/predictor/analogues/analog.hpp"
#include "chaostrack/predictor/parameters.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

using namespace chaostrack::predictor;

namespace {

RunInfo run_info(std::vector<int> horizons) {
  RunInfo info;
  info.interval = 1;
  info.horizons = std::move(horizons);
  info.axes = {"x", "y", "z"};
  return info;
}

// Steps through `track` (3 x n, 1 s apart); after each step at k >= from,
// checks every horizon h against track.col(k + h) with `check`.
template <class Check>
void fly(AnalogPredictor &p, const Eigen::MatrixXd &track, const std::vector<int> &horizons,
         int from, Check &&check) {
  Forecast f;
  for (int k = 0; k + horizons.back() < track.cols(); ++k) {
    const Eigen::VectorXd *next = p.step(k, track.col(k), true, k + 1);
    if (k < from)
      continue;
    ASSERT_NE(next, nullptr) << "sample " << k;
    std::vector<double> times;
    for (int h : horizons)
      times.push_back(k + h);
    ASSERT_TRUE(p.forecast(times, f));
    for (std::size_t i = 0; i < horizons.size(); ++i)
      check(k, horizons[i], f.mean.col(static_cast<Eigen::Index>(i)), track.col(k + horizons[i]));
  }
}

Eigen::MatrixXd circle(int n, double radius, double speed, double climb) {
  Eigen::MatrixXd x(3, n);
  for (int k = 0; k < n; ++k) {
    const double a = speed / radius * k;
    x.col(k) << radius * std::cos(a), radius * std::sin(a), climb * k;
  }
  return x;
}

} // namespace

TEST(Analog, OnALineEveryHorizonIsExactFromTheSecondSample) {
  Eigen::MatrixXd line(3, 200);
  for (int k = 0; k < 200; ++k)
    line.col(k) << 3.0 * k + 10, -2.0 * k, 0.5 * k + 100;
  AnalogPredictor p({}, 3);
  p.prepare(run_info({1, 5, 25}));
  fly(p, line, {1, 5, 25}, 1,
      [](int k, int h, const Eigen::VectorXd &got, const Eigen::VectorXd &want) {
        EXPECT_LT((got - want).norm(), 1e-9 * want.norm()) << "sample " << k << ", horizon " << h;
      });
  EXPECT_GT(p.library_size(), 100); // the analogues, not the fallback, predicted most of it
}

TEST(Analog, ACircleAtConstantSpeedIsPredictedWithin1PercentOfItsRadiusOnceFlownOnce) {
  const double radius = 100, speed = 10; // 62.8 samples a turn
  const int turn = static_cast<int>(std::ceil(2 * M_PI * radius / speed));
  const std::vector<int> horizons = {1, 5, 10, 25};
  const Eigen::MatrixXd track = circle(4 * turn, radius, speed, 0.5);
  for (bool mirror : {true, false}) {
    AnalogOptions o;
    o.mirror = mirror;
    AnalogPredictor p(o, 3);
    p.prepare(run_info(horizons));
    // A full turn of windows with known futures: the window, 25 s of futures and a turn.
    const int from = o.windows + horizons.back() + turn;
    double worst = 0;
    fly(p, track, horizons, from,
        [&](int, int, const Eigen::VectorXd &got, const Eigen::VectorXd &want) {
          worst = std::max(worst, (got - want).norm());
        });
    EXPECT_LT(worst, 0.01 * radius) << "mirror " << mirror;
  }
}

TEST(Analog, AMirroredLibraryPredictsATurnOnlyEverFlownTheOtherWay) {
  // Left turns, a gap longer than a window and its futures (no window spans
  // it), then right turns elsewhere: until right-turn windows with known
  // futures enter, only the mirrored left turns are analogues of the right turn.
  const double radius = 80, speed = 8;
  const int left = 300, gap = 30, right = 60, H = 10;
  Eigen::MatrixXd track(3, left + gap + right);
  track.leftCols(left) = circle(left, radius, speed, 0);
  for (int k = 0; k < gap + right; ++k) { // clockwise about (1000, 0)
    const double a = -speed / radius * k;
    track.col(left + k) << 1000 + radius * std::cos(a), radius * std::sin(a), 0;
  }
  for (bool mirror : {true, false}) {
    AnalogOptions o;
    o.mirror = mirror;
    o.decay = 1; // every increment of the window counts alike
    AnalogPredictor p(o, 3);
    p.prepare(run_info({H}));
    double worst = 0;
    Forecast f;
    const int from = left + gap + o.windows; // a window of right turns
    for (int k = 0; k + H < track.cols(); ++k) {
      const bool observed = k < left || k >= left + gap;
      p.step(k, track.col(k), observed, k + 1);
      if (k >= from && k < from + H) {
        ASSERT_TRUE(p.forecast({static_cast<double>(k + H)}, f));
        worst = std::max(worst, (f.mean.col(0) - track.col(k + H)).norm());
      }
    }
    if (mirror)
      EXPECT_LT(worst, 0.01 * radius);
    else
      EXPECT_GT(worst, 0.1 * radius);
  }
}

// The brute-force reference, invariant to heading (windows rotated and
// mirrored) or to position only (neither: `mirror` is then ignored).
void match_a_brute_force_search(bool heading) {
  // A wandering 3-D track with noise, a small library (its oldest windows
  // dropped, the tree rebuilt many times) and a few missing samples.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.3);
  const int n = 700, m = 4, K = 5, limit = 150, H = 3;
  Eigen::MatrixXd track(3, n);
  std::vector<char> observed(n, 1);
  for (int k = 0; k < n; ++k) {
    const double t = k;
    track.col(k) << 60 * std::sin(0.03 * t) + 2 * t + noise(rng),
        40 * std::cos(0.05 * t) + noise(rng), 5 * std::sin(0.01 * t) + noise(rng);
    observed[k] = k % 97 != 50;
  }
  AnalogOptions o;
  o.windows = m;
  o.neighbours = K;
  o.library = limit;
  o.decay = 0.7;
  o.weighting = AnalogOptions::Weighting::inverse;
  o.invariance = heading ? AnalogOptions::Invariance::heading : AnalogOptions::Invariance::position;
  AnalogPredictor p(o, 3);
  p.prepare(run_info({1, H}));

  // The reference keeps the series with its stand-ins as the predictor does.
  Eigen::MatrixXd seen(3, n);
  struct Window {
    Eigen::VectorXd features, futures;
  };
  // One library per scored horizon (a tier): tier 1's windows enter with
  // their 1-step future known, tier H's with their H-step one.
  const int tiers[2] = {1, H};
  std::vector<Window> windows[2];
  const auto embed = [&](int end, Eigen::VectorXd &f, double &c, double &s) {
    f.resize(3 * m);
    for (int k = 0; k < m; ++k)
      f.segment(3 * k, 3) = seen.col(end - k) - seen.col(end - k - 1);
    c = 1, s = 0;
    for (int k = 0; k < m && heading; ++k) {
      const double r = std::hypot(f[3 * k], f[3 * k + 1]);
      if (r > 1e-9) {
        c = f[3 * k] / r, s = f[3 * k + 1] / r;
        break;
      }
    }
    for (int k = 0; k < m; ++k) {
      const double x = f[3 * k], y = f[3 * k + 1];
      f[3 * k] = c * x + s * y, f[3 * k + 1] = -s * x + c * y;
      f.segment(3 * k, 3) *= std::pow(o.decay, k);
    }
  };
  Forecast got;
  int compared = 0;
  Eigen::Vector3d last_prediction = Eigen::Vector3d::Zero();
  for (int k = 0; k + H < n; ++k) {
    const Eigen::VectorXd *next = p.step(k, track.col(k), observed[k], k + 1);
    // A missing sample's stand-in is the prediction made for it.
    seen.col(k) = observed[k] ? Eigen::Vector3d(track.col(k)) : last_prediction;
    ASSERT_NE(next, nullptr);
    last_prediction = *next;
    for (int tier = 0; tier < 2; ++tier) {
      const int T = tiers[tier], j = k - T;
      if (j - m < 0 || !observed[j])
        continue;
      Window w;
      double c, s;
      embed(j, w.features, c, s);
      w.futures.resize(3 * T);
      for (int h = 1; h <= T; ++h) {
        Eigen::Vector3d d = seen.col(j + h) - seen.col(j);
        if (!observed[j + h])
          d.setConstant(NAN);
        w.futures.segment(3 * (h - 1), 3) << c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2];
      }
      windows[tier].push_back(w);
      if (heading) { // and mirrored
        Window mirrored = w;
        for (int q = 0; q < m; ++q)
          mirrored.features[3 * q + 1] *= -1;
        for (int h = 0; h < T; ++h)
          mirrored.futures[3 * h + 1] *= -1;
        windows[tier].push_back(mirrored);
      }
    }
    if (k < m + 1)
      continue;
    Eigen::VectorXd q;
    double c, s;
    embed(k, q, c, s);
    ASSERT_TRUE(p.forecast({k + 1.0, k + static_cast<double>(H)}, got));
    for (int col = 0; col < 2; ++col) {
      const auto &library = windows[col];
      if (static_cast<int>(library.size()) < K)
        continue;
      const int first = std::max(0, static_cast<int>(library.size()) - limit);
      std::vector<std::pair<double, int>> d2;
      for (int i = first; i < static_cast<int>(library.size()); ++i)
        d2.push_back({(library[i].features - q).squaredNorm(), i});
      std::sort(d2.begin(), d2.end(),
                [](const auto &a, const auto &b) { return a.first < b.first; });
      const int h = col == 0 ? 1 : H;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      double total = 0;
      for (int i = 0; i < K; ++i) {
        const Eigen::Vector3d f = library[d2[i].second].futures.segment(3 * (h - 1), 3);
        if (std::isnan(f[0]))
          continue;
        const double w = 1 / std::sqrt(d2[i].first);
        mean += w * f;
        total += w;
      }
      if (!(total > 0))
        continue;
      mean /= total;
      const Eigen::Vector3d world(c * mean[0] - s * mean[1], s * mean[0] + c * mean[1], mean[2]);
      const Eigen::Vector3d want = seen.col(k) + world;
      EXPECT_LT((got.mean.col(col) - want).norm(), 1e-9 * (1 + want.norm()))
          << "sample " << k << ", horizon " << h;
      ++compared;
    }
  }
  EXPECT_GT(compared, 1000);
  EXPECT_EQ(p.library_size(), limit);
  EXPECT_GT(p.counters().at("rebuilds")[0], 5);
}

TEST(Analog, MatchesABruteForceSearchOfTheSameDefinition) { match_a_brute_force_search(true); }

TEST(Analog, InvariantToPositionOnlyMatchesABruteForceSearchToo) {
  match_a_brute_force_search(false);
}

TEST(Analog, OneStepForecastsDoNotDependOnTheOtherHorizons) {
  // A window serves a horizon as soon as that horizon's future is known: the
  // 1-step predictions with horizons [1] and [1, 5, 25, 110] are the same bits.
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.5);
  Eigen::MatrixXd track = circle(300, 80, 9, 0.15);
  for (int k = 0; k < track.cols(); ++k)
    track.col(k) += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  AnalogPredictor one({}, 3), many({}, 3);
  one.prepare(run_info({1}));
  many.prepare(run_info({1, 5, 25, 110}));
  int same = 0;
  for (int k = 0; k < track.cols(); ++k) {
    const Eigen::VectorXd *a = one.step(k, track.col(k), true, k + 1);
    const Eigen::VectorXd *b = many.step(k, track.col(k), true, k + 1);
    ASSERT_EQ(a == nullptr, b == nullptr) << "sample " << k;
    if (a) {
      ASSERT_EQ(*a, *b) << "sample " << k;
      ++same;
    }
  }
  EXPECT_GT(same, 290);
  // library_size is the 1-step tier's: the same windows in both.
  EXPECT_EQ(one.library_size(), many.library_size());
}

TEST(Analog, MeasurementsArrivingLateFillTheirStandIns) {
  // Every measurement arrives two samples late (missing at its step, then
  // inserted): on a line the predictions are exact once a window is known,
  // and the library fills as if they had come in time.
  Eigen::MatrixXd line(3, 120);
  for (int k = 0; k < 120; ++k)
    line.col(k) << 4.0 * k, 1.0 - 2.0 * k, 50 + 0.25 * k;
  AnalogPredictor p({}, 3);
  RunInfo info = run_info({1, 5});
  info.late_samples = 2;
  p.prepare(info);
  Forecast f;
  for (int k = 0; k < 110; ++k) {
    if (k >= 2) {
      ASSERT_TRUE(p.insert(k - 2, line.col(k - 2)));
    }
    p.step(k, line.col(k), false, k + 1);
    if (k >= 40) {
      ASSERT_TRUE(p.forecast({k + 1.0, k + 5.0}, f));
      EXPECT_LT((f.mean.col(1) - line.col(k + 5)).norm(), 1e-9) << "sample " << k;
    }
  }
  EXPECT_GT(p.library_size(), 100);
}

TEST(Analog, ThinningKeepsTheLibraryWithinItsLimit) {
  AnalogOptions o;
  o.library = 100;
  o.neighbours = 5;
  o.forget = AnalogOptions::Forget::thin;
  AnalogPredictor p(o, 3);
  p.prepare(run_info({1}));
  const Eigen::MatrixXd track = circle(1000, 50, 7, 0.1);
  for (int k = 0; k < track.cols(); ++k) {
    p.step(k, track.col(k), true, k + 1);
    ASSERT_LE(p.library_size(), 100);
  }
  EXPECT_GE(p.library_size(), 50);
}

TEST(Analog, CovarianceIsSymmetricAndPositiveAndForecastsStopAtTheLargestHorizon) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 1);
  AnalogOptions o;
  o.spread = true; // by default none is stated: the spread is no error covariance
  AnalogPredictor p(o, 3), quiet({}, 3);
  p.prepare(run_info({1, 10}));
  quiet.prepare(run_info({1, 10}));
  Eigen::MatrixXd track = circle(400, 60, 6, 0.2);
  for (int k = 0; k < track.cols(); ++k)
    track.col(k) += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  Forecast f;
  for (int k = 0; k < track.cols(); ++k) {
    p.step(k, track.col(k), true, k + 1);
    quiet.step(k, track.col(k), true, k + 1);
  }
  ASSERT_TRUE(quiet.forecast({400, 409}, f));
  EXPECT_TRUE(f.covariance.empty());
  EXPECT_EQ(quiet.covariance(), nullptr);
  ASSERT_NE(p.covariance(), nullptr);
  ASSERT_TRUE(p.forecast({400, 409}, f));
  ASSERT_EQ(f.covariance.size(), 2u);
  for (const Eigen::MatrixXd &S : f.covariance) {
    EXPECT_LT((S - S.transpose()).norm(), 1e-12 * S.norm());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S).eigenvalues().minCoeff(), 0);
  }
  EXPECT_GT(f.covariance[1].trace(), f.covariance[0].trace()); // 10 s spreads more than 1 s
  EXPECT_FALSE(p.forecast({410}, f));                          // 11 samples: beyond 10
}

TEST(Analog, OneAxisComparesUpToPositionAndRejectsHeading) {
  AnalogPredictor p({}, 1); // auto: position
  p.prepare(run_info({1, 3}));
  for (int k = 0; k < 200; ++k) { // a sine: its increments repeat every 40 samples
    const Eigen::VectorXd x = Eigen::VectorXd::Constant(1, std::sin(2 * M_PI * k / 40.0));
    const Eigen::VectorXd *next = p.step(k, x, true, k + 1);
    if (k > 150) {
      ASSERT_NE(next, nullptr);
      EXPECT_NEAR((*next)[0], std::sin(2 * M_PI * (k + 1) / 40.0), 1e-9);
    }
  }
  AnalogOptions heading;
  heading.invariance = AnalogOptions::Invariance::heading;
  EXPECT_THROW(AnalogPredictor(heading, 1), std::invalid_argument);
}

TEST(Analog, OptionsAreCheckedWithTheOffendingKey) {
  AnalogOptions o;
  o.neighbours = 50;
  o.library = 20;
  try {
    AnalogPredictor p(o, 3);
    FAIL() << "no error";
  } catch (const ParameterError &e) {
    EXPECT_EQ(e.key(), "neighbours");
    EXPECT_NE(std::string(e.what()).find("50"), std::string::npos) << e.what();
  }
  AnalogOptions zero;
  zero.windows = 0;
  EXPECT_THROW(AnalogPredictor(zero, 3), ParameterError);
  // Futures to 5000 samples ahead for 10 000 windows: 1.3 GiB, refused before allocating.
  AnalogPredictor far({}, 3);
  try {
    far.prepare(run_info({1, 5000}));
    FAIL() << "no error";
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("GiB"), std::string::npos) << e.what();
  }
}
