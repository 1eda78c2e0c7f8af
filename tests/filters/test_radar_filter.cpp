// The filters on a radar's raw readings: the reading and the motion models
// against closed forms and finite differences, the unbiased conversion
// against sampled readings, the EKF, UKF, converted, unbiased and particle
// filters agreeing at short range, and raw-reading predictors refused on a
// sensor that gives none.
#include "chaostrack/predictor/filters/particle_filter.hpp"
#include "chaostrack/predictor/filters/radar_filter.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/runner.hpp"

#include "scenarios/file/scenario_error.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace chaostrack;
using predictor::MotionModel;
using predictor::RadarState;

TEST(RadarFilter, TheReadingOfAStateIsItsRangeAnglesAndRangeRateWithTheirJacobian) {
  RadarState x(6);
  x << 4, 6, 12, 1, -2, 0.5; // 3, 4, 12 from the site (1, 2, 0): range 13
  const Eigen::Vector3d site(1, 2, 0);
  const auto h = predictor::radar_reading(x, site, true);
  EXPECT_NEAR(h[0], 13, 1e-12);
  EXPECT_NEAR(h[1], std::atan2(4, 3), 1e-12);
  EXPECT_NEAR(h[2], std::atan2(12, 5), 1e-12);
  EXPECT_NEAR(h[3], (3 * 1 + 4 * -2 + 12 * 0.5) / 13.0, 1e-12);
  const auto H = predictor::radar_jacobian(x, site, true);
  for (int j = 0; j < 6; ++j) { // central differences
    RadarState up = x, down = x;
    up[j] += 1e-6;
    down[j] -= 1e-6;
    const Eigen::VectorXd numeric =
        (predictor::radar_reading(up, site, true) - predictor::radar_reading(down, site, true)) /
        2e-6;
    for (int i = 0; i < 4; ++i)
      EXPECT_NEAR(H(i, j), numeric[i], 1e-7) << "row " << i << ", state " << j;
  }
}

TEST(RadarFilter, TheCoordinatedTurnTurnsTheVelocityByOmegaDtWithItsJacobian) {
  RadarState x(7);
  x << 10, 20, 30, 40, 0, 2, 0.1; // 40 m/s along x, turning at 0.1 rad/s
  const double dt = 2;
  predictor::RadarStateCov F;
  const RadarState y = predictor::motion_step(MotionModel::ct, x, dt, &F);
  // A circle of radius v / w = 400 m about (10, 420): after w dt = 0.2 rad.
  EXPECT_NEAR(y[0], 10 + 400 * std::sin(0.2), 1e-9);
  EXPECT_NEAR(y[1], 20 + 400 * (1 - std::cos(0.2)), 1e-9);
  EXPECT_NEAR(y[2], 34, 1e-12);
  EXPECT_NEAR(y[3], 40 * std::cos(0.2), 1e-12);
  EXPECT_NEAR(y[4], 40 * std::sin(0.2), 1e-12);
  for (const double w : {0.1, 1e-7}) { // and by the series near w = 0
    x[6] = w;
    predictor::motion_step(MotionModel::ct, x, dt, &F);
    for (int j = 0; j < 7; ++j) {
      RadarState up = x, down = x;
      up[j] += 1e-5;
      down[j] -= 1e-5;
      const RadarState numeric = (predictor::motion_step(MotionModel::ct, up, dt) -
                                  predictor::motion_step(MotionModel::ct, down, dt)) /
                                 2e-5;
      for (int i = 0; i < 7; ++i)
        EXPECT_NEAR(F(i, j), numeric[i], 1e-5) << "w " << w << ", row " << i << ", col " << j;
    }
  }
  RadarState a(9);
  a << 0, 0, 0, 1, 2, 3, 0.5, -1, 2;
  const RadarState b = predictor::motion_step(MotionModel::ca, a, 2);
  EXPECT_NEAR(b[0], 2 + 0.5 * 0.5 * 4, 1e-12); // p + v dt + a dt^2 / 2
  EXPECT_NEAR(b[4], 2 - 2, 1e-12);
}

namespace {
predictor::RawReading far_reading() {
  predictor::RawReading r;
  r.site = {100, -200, 5};
  r.range = 20000;
  r.azimuth = 0.7;
  r.elevation = 0.3;
  r.range_sigma = 10;
  r.azimuth_sigma = 0.05; // about 3 deg: 1 km across at 20 km
  r.elevation_sigma = 0.04;
  return r;
}
} // namespace

TEST(RadarFilter, TheUnbiasedConversionIsUnbiasedWithTheSampledCovariance) {
  // Readings sampled about one true position: the plain conversion's mean
  // falls short by the bias factors, the unbiased one's does not, and its
  // covariance about the truth is the closed form's (200000 draws; each
  // tolerance 5 standard errors).
  const auto truth = far_reading();
  const Eigen::Vector3d p = predictor::converted_point(truth).first;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0, 1);
  const int draws = 200000;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), plain = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (int i = 0; i < draws; ++i) {
    auto r = truth;
    r.range += r.range_sigma * n(rng);
    r.azimuth += r.azimuth_sigma * n(rng);
    r.elevation += r.elevation_sigma * n(rng);
    const Eigen::Vector3d u = predictor::unbiased_point(r) - p;
    mean += u / draws;
    second += u * u.transpose() / draws;
    plain += (predictor::converted_point(r).first - p) / draws;
  }
  const Eigen::Matrix3d C = predictor::unbiased_covariance(truth, p);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(mean[k], 0, 5 * std::sqrt(C(k, k) / draws)) << "axis " << k;
  EXPECT_GT((plain).norm(), 10 * std::sqrt(C.trace() / draws)); // the bias the conversion has
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) // var of u_i u_j is at most 3 sqrt(C_ii C_jj)^2 for Gaussians
      EXPECT_NEAR(second(i, j), C(i, j), 5 * std::sqrt(3 * C(i, i) * C(j, j) / draws))
          << i << ", " << j;
}

namespace {
// A straight, gently noisy flight 1.5-3 km from a radar of small angle errors.
std::string short_range(const std::string &predictors, const std::string &radar_extra = "") {
  return R"(name: short-range
source: {type: kinematic, process_noise: 0.3, position: [1500, 0, 300], velocity: [0, 20, 0]}
sampling: {interval: 1, samples: 121}
sensor:
  radar: {site: [0, 0, 0], range_sigma: 5, azimuth_sigma: 0.05, elevation_sigma: 0.05,
          covariance: true)" +
         radar_extra + R"(}
predictors: )" +
         predictors + "\nmetrics: {warmup: 10}\n";
}
} // namespace

TEST(RadarFilter, AtShortRangeEkfUkfConvertedAndUnbiasedAgreeWithin2PercentParticlesWithin10) {
  const auto sc = scenarios::parse_scenario(
      short_range("[{type: cv-ekf, process_noise: 0.3}, {type: cv-ukf, process_noise: 0.3}, "
                  "{type: cv-ekf, label: converted, process_noise: 0.3, measurement: converted}, "
                  "{type: cv-ekf, label: unbiased, process_noise: 0.3, measurement: unbiased}, "
                  "{type: pf, process_noise: 0.3, particles: 4000}]"),
      "s.yaml");
  const auto r = scenarios::run_scenario(sc);
  const double converted = r.predictors.at(2).next().against_truth.rmse_3d;
  for (std::size_t i = 0; i < r.predictors.size(); ++i) {
    const double rmse = r.predictors[i].next().against_truth.rmse_3d;
    std::printf("1-step 3-D RMSE: %-10s %.4f m\n", r.predictors[i].name.c_str(), rmse);
    // The particles' own sampling noise costs a few per cent (3.1 % with 4000).
    EXPECT_LT(std::abs(rmse / converted - 1), r.predictors[i].name == "pf" ? 0.1 : 0.02)
        << r.predictors[i].name;
  }
  EXPECT_GT(r.predictors[0].counters.at("polar_updates")[0], 100);
  EXPECT_GT(r.predictors[1].counters.at("polar_updates")[0], 100);
  EXPECT_EQ(r.predictors[2].counters.at("polar_updates")[0], 0);
  EXPECT_EQ(r.predictors[3].counters.at("polar_updates")[0], 0);
}

TEST(RadarFilter, TheTurnAndAccelerationModelsUnderBothUpdatesFollowATurningTarget) {
  // A 15 deg bank at 30 m/s, 5 deg/s: the coordinated turn beats constant velocity
  // one step ahead under either update, and the UKF and EKF are close.
  const auto sc = scenarios::parse_scenario(R"(name: turn
source:
  type: uav3dof
  initial: {x: 0, y: 0, z: 500, v: 30, theta: 0, psi: 0}
  maneuvers: [{maneuver: turn, duration: 100, bank: 15}]
sampling: {interval: 1}
sensor:
  radar: {site: [-2000, 0, 0], range_sigma: 3, azimuth_sigma: 0.05, elevation_sigma: 0.05,
          range_rate_sigma: 0.3}
predictors:
  - {type: cv-ekf, process_noise: 1}
  - {type: ct-ekf, process_noise: 0.2}
  - {type: ct-ukf, process_noise: 0.2}
  - {type: ca-ukf, process_noise: 0.3}
metrics: {warmup: 20}
)",
                                            "s.yaml");
  const auto r = scenarios::run_scenario(sc);
  const auto rmse = [&](std::size_t i) { return r.predictors.at(i).next().against_truth.rmse_3d; };
  std::printf("1-step RMSE: cv-ekf %.3f, ct-ekf %.3f, ct-ukf %.3f, ca-ukf %.3f m\n", rmse(0),
              rmse(1), rmse(2), rmse(3));
  EXPECT_LT(rmse(1), 0.8 * rmse(0));
  EXPECT_LT(rmse(2), 0.8 * rmse(0));
  EXPECT_LT(std::abs(rmse(2) / rmse(1) - 1), 0.1);
  EXPECT_LT(rmse(3), 2 * rmse(1));
}

TEST(RadarFilter, BehindTheRadarAcrossPlusMinusPiTheAzimuthIsWrapped) {
  // A target flying out along the -x axis (azimuth +-pi) 2-4 km behind the
  // radar, its readings on either side of +-pi at random: each
  // filter (without the range rate, which the converted one cannot use) as
  // close as at short range to the converted-measurement filter, which never
  // sees an angle.
  const auto sc = scenarios::parse_scenario(R"(name: behind
source: {type: kinematic, process_noise: 0, position: [-2000, 0, 300], velocity: [-15, 0, 0]}
sampling: {interval: 1, samples: 121}
sensor:
  radar: {site: [0, 0, 0], range_sigma: 5, azimuth_sigma: 0.05, elevation_sigma: 0.05,
          range_rate_sigma: 0.5, covariance: true}
predictors:
  - {type: cv-ekf, label: converted, process_noise: 0.3, measurement: converted}
  - {type: cv-ekf, process_noise: 0.3, range_rate: false}
  - {type: cv-ukf, process_noise: 0.3, range_rate: false}
  - {type: pf, process_noise: 0.3, particles: 4000, range_rate: false}
metrics: {warmup: 10}
)",
                                            "s.yaml");
  const auto r = scenarios::run_scenario(sc);
  const double converted = r.predictors.at(0).next().against_truth.rmse_3d;
  for (std::size_t i = 1; i < r.predictors.size(); ++i) {
    const double rmse = r.predictors[i].next().against_truth.rmse_3d;
    std::printf("1-step 3-D RMSE behind the radar: %-10s %.4f m (converted %.4f)\n",
                r.predictors[i].name.c_str(), rmse, converted);
    EXPECT_LT(std::abs(rmse / converted - 1), r.predictors[i].name == "pf" ? 0.1 : 0.05)
        << r.predictors[i].name;
  }
}

namespace {
// A reading of position p, velocity v from the origin, noise-free, with the
// sigmas of far_reading(); its range rate `extra` m/s above the true one.
predictor::RawReading reading_of(const Eigen::Vector3d &p, const Eigen::Vector3d &v, double extra) {
  predictor::RawReading r;
  r.range = p.norm();
  r.azimuth = std::atan2(p[1], p[0]);
  r.elevation = std::atan2(p[2], std::hypot(p[0], p[1]));
  r.range_rate = p.dot(v) / p.norm() + extra;
  r.range_sigma = 5;
  r.azimuth_sigma = r.elevation_sigma = 0.01;
  r.range_rate_sigma = 0.1;
  return r;
}
} // namespace

TEST(RadarFilter, TheRangeRatePullsTheRadialVelocityToTheReadingsWithoutItItStays) {
  // Two readings start the filter; the third reads a range rate 10 m/s above
  // the truth with a 0.1 m/s sigma: the radial velocity moves more than half
  // way to it where the range rate is used (EKF 9.9 m/s, UKF 6.8: its sigma
  // points spread 30 m/s across, where the range rate bends), and by less
  // than 1 m/s where it is not.
  const Eigen::Vector3d v(0, 30, 0);
  for (const auto update : {predictor::RadarUpdate::ekf, predictor::RadarUpdate::ukf})
    for (const bool use : {true, false}) {
      predictor::RadarFilterParameters p;
      p.update = update;
      p.range_rate = use;
      predictor::RadarFilter f(p);
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d at = Eigen::Vector3d(3000, 0, 500) + k * v;
        const auto r = reading_of(at, v, k == 2 ? 10.0 : 0.0);
        ASSERT_TRUE(f.set_raw_reading(r));
        f.step(k, predictor::converted_point(r).first, true, k + 1.0);
      }
      const Eigen::Vector3d at = Eigen::Vector3d(3000, 0, 500) + 2 * v;
      const double radial = f.state().segment<3>(3).dot(at / at.norm()),
                   truth = v.dot(at / at.norm());
      std::printf("%s, range rate %s: radial velocity %+.3f m/s off\n",
                  update == predictor::RadarUpdate::ekf ? "ekf" : "ukf", use ? "used" : "unused",
                  radial - truth);
      if (use)
        EXPECT_GT(radial - truth, 5) << (update == predictor::RadarUpdate::ekf ? "ekf" : "ukf");
      else
        EXPECT_LT(std::abs(radial - truth), 1)
            << (update == predictor::RadarUpdate::ekf ? "ekf" : "ukf");
    }
}

TEST(RadarFilter, TheUnbiasedFilterWeighsItsPointByTheCovarianceAboutThePrediction) {
  // The decorrelated filter's third update by hand: the prediction of the
  // filtered state by F, Q of white-noise acceleration (Bar-Shalom 6.3.2),
  // then the Kalman update on the unbiased point with R = the unbiased
  // conversion's covariance about the predicted position (not the point).
  predictor::RadarFilterParameters p;
  p.measurement = predictor::RadarMeasurement::unbiased;
  p.process_noise = 2;
  predictor::RadarFilter f(p);
  auto r = far_reading();
  for (int k = 0; k < 2; ++k) {
    r.azimuth = 0.7 + 0.001 * k;
    ASSERT_TRUE(f.set_raw_reading(r));
    f.step(k, predictor::unbiased_point(r), true, k + 1.0);
  }
  const Eigen::VectorXd x = f.state();
  const Eigen::MatrixXd P = f.state_covariance();
  Eigen::MatrixXd F = Eigen::MatrixXd::Identity(6, 6), Q = Eigen::MatrixXd::Zero(6, 6);
  F.topRightCorner(3, 3) = Eigen::MatrixXd::Identity(3, 3); // dt = 1
  for (int k = 0; k < 3; ++k) {                             // 4 [1/4 1/2; 1/2 1]
    Q(k, k) = 1;
    Q(k, 3 + k) = Q(3 + k, k) = 2;
    Q(3 + k, 3 + k) = 4;
  }
  const Eigen::VectorXd xp = F * x;
  const Eigen::MatrixXd Pp = F * P * F.transpose() + Q;
  r.azimuth = 0.705;
  const Eigen::Vector3d z = predictor::unbiased_point(r);
  const Eigen::Matrix3d R = predictor::unbiased_covariance(r, xp.head<3>());
  const Eigen::MatrixXd K = Pp.leftCols(3) * (Pp.topLeftCorner(3, 3) + R).inverse();
  const Eigen::VectorXd expected = xp + K * (z - xp.head<3>());
  ASSERT_TRUE(f.set_raw_reading(r));
  f.step(2, z, true, 3);
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(f.state()[i], expected[i], 1e-6 * (1 + std::abs(expected[i]))) << "state " << i;
}

TEST(RadarFilter, AnAzimuthAFullTurnAroundIsTheSameReading) {
  // A radar that reports azimuths in [0, 2 pi) rather than (-pi, pi]: every
  // filter's estimate is the same, to rounding, with each azimuth + 2 pi.
  using predictor::Predictor;
  const auto make = [](int which) -> std::unique_ptr<Predictor> {
    if (which == 2) {
      predictor::ParticleFilterParameters p;
      p.particles = 500;
      return std::make_unique<predictor::ParticleFilter>(p);
    }
    predictor::RadarFilterParameters p;
    p.update = which == 0 ? predictor::RadarUpdate::ekf : predictor::RadarUpdate::ukf;
    return std::make_unique<predictor::RadarFilter>(p);
  };
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, 1);
  for (int which = 0; which < 3; ++which) {
    auto plain = make(which), turned = make(which);
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d at(-2000 + 10.0 * k, 30.0 * k, 400);
      auto r = reading_of(at, Eigen::Vector3d(10, 30, 0), 0.3 * n(rng));
      r.azimuth += 0.01 * n(rng);
      const Eigen::Vector3d z = predictor::converted_point(r).first;
      ASSERT_TRUE(plain->set_raw_reading(r));
      plain->step(k, z, true, k + 1.0);
      r.azimuth += 2 * M_PI;
      ASSERT_TRUE(turned->set_raw_reading(r));
      turned->step(k, z, true, k + 1.0);
    }
    ASSERT_NE(plain->estimate(), nullptr);
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR((*plain->estimate())[a], (*turned->estimate())[a], 1e-6) << which << ", " << a;
  }
}

TEST(RadarFilter, TheParticleFilterGivesTheSameBitsForTheSameSeedAndOthersForAnother) {
  const auto run = [](const std::string &seed) {
    return scenarios::run_scenario(scenarios::parse_scenario(
        short_range("[{type: pf, particles: 300, seed: " + seed + "}]"), "s.yaml"));
  };
  const auto a = run("3"), b = run("3"), c = run("4");
  const double ra = a.predictors[0].next().against_truth.rmse_3d;
  EXPECT_EQ(ra, b.predictors[0].next().against_truth.rmse_3d);
  EXPECT_NE(ra, c.predictors[0].next().against_truth.rmse_3d);
  EXPECT_GT(a.predictors[0].counters.at("resamples")[0], 0);
}

TEST(RadarFilter, ARawReadingPredictorNeedsARadar) {
  const std::string positions = R"(name: p
source: {type: kinematic}
sensor: {gaussian: {sigma: 1}}
predictors:
  - {type: cv-ukf}
)";
  EXPECT_EQ(test::scenario_error_of(positions),
            "s.yaml:5:5: cv-ukf takes a radar's raw readings (range, azimuth, elevation), but the "
            "sensor gives positions only: give it a radar, or measurement: converted");
  EXPECT_EQ(test::scenario_error_of(positions.substr(0, positions.size() - 2) +
                                    ", measurement: converted}\n"),
            "(no error)");
  EXPECT_EQ(test::scenario_error_of(positions.substr(0, positions.size() - 15) + "{type: pf}\n"),
            "s.yaml:5:5: pf takes a radar's raw readings (range, azimuth, elevation), but the "
            "sensor gives positions only: give it a radar");
}
