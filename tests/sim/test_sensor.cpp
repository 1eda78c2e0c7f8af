// Sensor noise statistics against their distributions, composition and seeding.
#include "chaostrack/sim/sensor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

using namespace chaostrack::sim;

namespace {

// A straight-line truth with n samples at dt.
Trajectory line(int n, double dt = 0.1) {
  Trajectory t;
  t.state_names = {"x", "y", "z"};
  t.states.resize(n, 3);
  for (int k = 0; k < n; ++k) {
    t.t.push_back(k * dt);
    t.states.row(k) << 3.0 * k * dt, -1.0 + 0.5 * k * dt, 100.0;
  }
  return t;
}

std::vector<double> errors(const std::vector<Measurement> &m, const Trajectory &truth, int axis) {
  std::vector<double> e;
  for (std::size_t k = 0; k < m.size(); ++k)
    if (m[k].valid)
      e.push_back(m[k].position[axis] - truth.states(k, axis));
  return e;
}

double mean(const std::vector<double> &v) {
  double s = 0;
  for (double x : v)
    s += x;
  return s / v.size();
}

double stddev(const std::vector<double> &v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v)
    s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

constexpr int kN = 40000;

TEST(Sensor, NoiseFreeSensorReturnsTheTruth) {
  const auto truth = line(50);
  SensorModel model;
  model.interval = 0.1;
  const auto m = sense(model, truth);
  ASSERT_EQ(m.size(), 50u);
  for (std::size_t k = 0; k < m.size(); ++k) {
    EXPECT_TRUE(m[k].valid);
    EXPECT_EQ(m[k].t, truth.t[k]);
    EXPECT_EQ(m[k].position, truth.position(k));
  }
}

TEST(Sensor, SamplesEveryStrideOfTheTruth) {
  const auto truth = line(100, 0.1);
  SensorModel model;
  model.interval = 0.5;
  const auto m = sense(model, truth);
  ASSERT_EQ(m.size(), 20u);
  EXPECT_DOUBLE_EQ(m[3].t, truth.t[15]);
  model.interval = 0.25; // not a multiple of 0.1
  EXPECT_THROW(sense(model, truth), std::invalid_argument);
}

TEST(Sensor, GaussianMeanAndStandardDeviationWithinConfidenceBounds) {
  const auto truth = line(kN);
  SensorModel model;
  model.interval = 0.1;
  model.gaussian = GaussianNoise{Eigen::Vector3d(0.5, 2.0, 0.0), 99};
  const auto m = sense(model, truth);
  for (int a = 0; a < 2; ++a) {
    const double sigma = model.gaussian->sigma[a];
    const auto e = errors(m, truth, a);
    EXPECT_NEAR(mean(e), 0.0, 5 * sigma / std::sqrt(kN));           // 5-sigma bound
    EXPECT_NEAR(stddev(e), sigma, 5 * sigma / std::sqrt(2.0 * kN)); // sd of the sample sd
  }
  EXPECT_EQ(stddev(errors(m, truth, 2)), 0.0);
}

TEST(Sensor, BiasIsAddedExactlyAndQuantizationRoundsToTheGrid) {
  const auto truth = line(200);
  SensorModel model;
  model.interval = 0.1;
  model.bias = Eigen::Vector3d(1.5, -2.0, 0.25);
  auto m = sense(model, truth);
  for (std::size_t k = 0; k < m.size(); ++k)
    EXPECT_EQ(m[k].position, truth.position(k) + model.bias);
  model.quantization = 0.5;
  model.gaussian = GaussianNoise{Eigen::Vector3d::Constant(0.3), 5};
  m = sense(model, truth);
  for (const auto &s : m)
    for (int a = 0; a < 3; ++a) {
      const double q = s.position[a] / 0.5;
      EXPECT_EQ(q, std::round(q));
    }
}

TEST(Sensor, ContaminationOutlierRateWithinBinomialBounds) {
  const auto truth = line(kN);
  SensorModel model;
  model.interval = 0.1;
  model.outliers = OutlierNoise{OutlierNoise::Kind::contamination, 0.05, 20.0, 3.0, 7};
  const auto m = sense(model, truth);
  const auto e = errors(m, truth, 0);
  std::vector<double> hits;
  for (double x : e)
    if (x != 0.0)
      hits.push_back(x);
  const double rate = static_cast<double>(hits.size()) / kN;
  EXPECT_NEAR(rate, 0.05, 5 * std::sqrt(0.05 * 0.95 / kN));
  EXPECT_NEAR(stddev(hits), 20.0, 5 * 20.0 / std::sqrt(2.0 * hits.size()));
}

TEST(Sensor, StudentTOutliersHaveTheirVarianceAndMedian) {
  const auto truth = line(kN);
  SensorModel model;
  model.interval = 0.1;
  const double scale = 0.8, dof = 5.0;
  model.outliers = OutlierNoise{OutlierNoise::Kind::student_t, 0.0, scale, dof, 8};
  auto e = errors(sense(model, truth), truth, 1);
  // Var = scale^2 dof / (dof - 2); median |t_5| = 0.72669 (t_5 quantile 0.75).
  EXPECT_NEAR(stddev(e), scale * std::sqrt(dof / (dof - 2)),
              0.05 * scale * std::sqrt(dof / (dof - 2)));
  for (double &x : e)
    x = std::abs(x);
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  EXPECT_NEAR(e[e.size() / 2] / scale, 0.72669, 0.02);
}

TEST(Sensor, DropoutFractionAndBurstLengths) {
  const auto truth = line(kN);
  SensorModel model;
  model.interval = 0.1;
  const double p = 0.02;
  const int L = 4;
  model.dropout = DropoutModel{p, L, 13};
  const auto m = sense(model, truth);
  int missing = 0, run = 0;
  std::vector<int> bursts;
  for (const auto &s : m) {
    if (!s.valid) {
      ++missing;
      ++run;
    } else if (run > 0) {
      bursts.push_back(run);
      run = 0;
    }
  }
  const double expected = p * L / (1 - p + p * L);
  // Missing = L x (bursts started), about Poisson: a 5-sigma bound on the count.
  const double expected_bursts = kN * expected / L;
  EXPECT_NEAR(static_cast<double>(missing) / kN, expected, 5 * L * std::sqrt(expected_bursts) / kN);
  // A burst that starts right after another one merges with it: lengths are multiples of L.
  for (int b : bursts)
    EXPECT_EQ(b % L, 0) << b;
  for (const auto &s : m) {
    if (!s.valid) {
      EXPECT_EQ(s.position, Eigen::Vector3d::Zero());
    }
  }
}

TEST(Sensor, SameSeedsGiveBitIdenticalOutputAndModelsAreIndependent) {
  const auto truth = line(2000);
  SensorModel model;
  model.interval = 0.1;
  model.gaussian = GaussianNoise{Eigen::Vector3d::Constant(1.0), 21};
  model.outliers = OutlierNoise{OutlierNoise::Kind::contamination, 0.1, 10.0, 3.0, 22};
  model.dropout = DropoutModel{0.05, 3, 23};
  const auto a = sense(model, truth);
  const auto b = sense(model, truth);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].valid, b[k].valid);
    EXPECT_EQ(a[k].position, b[k].position); // bit-identical
  }
  // A different Gaussian seed changes the positions but not the dropouts.
  auto other = model;
  other.gaussian->seed = 31;
  const auto c = sense(other, truth);
  int same_positions = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].valid, c[k].valid);
    same_positions += a[k].valid && a[k].position == c[k].position;
  }
  EXPECT_EQ(same_positions, 0);
}

TEST(Sensor, BadParametersThrow) {
  const auto truth = line(10);
  const auto bad = [&](auto mutate) {
    SensorModel m;
    m.interval = 0.1;
    mutate(m);
    EXPECT_THROW(sense(m, truth), std::invalid_argument);
  };
  bad([](SensorModel &m) { m.interval = 0.0; });
  bad([](SensorModel &m) { m.interval = std::nan(""); });
  bad([](SensorModel &m) { m.gaussian = GaussianNoise{Eigen::Vector3d(-1, 0, 0), 1}; });
  bad([](SensorModel &m) { m.gaussian = GaussianNoise{Eigen::Vector3d(std::nan(""), 0, 0), 1}; });
  bad([](SensorModel &m) {
    m.outliers = OutlierNoise{OutlierNoise::Kind::contamination, 1.5, 1, 3, 1};
  });
  bad([](SensorModel &m) {
    m.outliers = OutlierNoise{OutlierNoise::Kind::student_t, 0, 1, 0.0, 1};
  });
  bad([](SensorModel &m) { m.dropout = DropoutModel{1.0, 1, 1}; });
  bad([](SensorModel &m) { m.dropout = DropoutModel{0.1, 0, 1}; });
  bad([](SensorModel &m) { m.bias = Eigen::Vector3d(INFINITY, 0, 0); });
  bad([](SensorModel &m) { m.quantization = -0.1; });
}

} // namespace

// A missing fraction asked for is the fraction missing: burst starts are a
// Bernoulli trial at each valid sample with p = f / (L (1 - f) + f), so the
// starts among the trials stay within a binomial bound and the fraction
// missing (L per start, up to the last burst's cut) within L times it.
TEST(Sensor, AMissingFractionGivesThatFractionMissing) {
  const auto truth = line(kN);
  for (const auto &[f, L] : {std::pair{0.05, 3}, std::pair{0.2, 1}, std::pair{0.0577, 3}}) {
    const double p = DropoutModel::probability_for(f, L);
    const DropoutModel d{p, L, 21};
    EXPECT_NEAR(d.missing_fraction(), f, 1e-15);
    SensorModel model;
    model.interval = 0.1;
    model.dropout = d;
    const auto m = sense(model, truth);
    int missing = 0, starts = 0, trials = 0;
    for (const auto &s : m)
      missing += !s.valid;
    // Count starts: runs of missing samples are whole bursts (the last may be cut).
    int run = 0;
    for (std::size_t k = 0; k <= m.size(); ++k) {
      if (k < m.size() && !m[k].valid) {
        ++run;
        continue;
      }
      starts += (run + L - 1) / L;
      run = 0;
    }
    trials = kN - missing + starts; // each start is a trial at a sample that then goes missing
    const double sd = std::sqrt(trials * p * (1 - p));
    EXPECT_NEAR(starts, trials * p, 4 * sd) << "f " << f << " L " << L;
    EXPECT_NEAR(static_cast<double>(missing) / kN, f, 4 * L * sd / kN + static_cast<double>(L) / kN)
        << "f " << f << " L " << L;
  }
  // The shipped "2 % in bursts of 3" removes 5.77 %, as measured when it was chosen.
  EXPECT_NEAR((DropoutModel{0.02, 3, 1}.missing_fraction()), 0.0577, 1e-4);
  EXPECT_THROW(DropoutModel::probability_for(1.0, 3), std::invalid_argument);
  EXPECT_THROW(DropoutModel::probability_for(0.1, 0), std::invalid_argument);
}
