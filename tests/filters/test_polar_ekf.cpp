// The EKF on a radar's raw readings: its measurement function and Jacobian
// against a closed form and finite differences, its agreement with the
// converted-measurement filter of the same model at short range, and a
// raw-reading predictor refused on a sensor that gives none.
#include "chaostrack/predictor/filters/polar_ekf.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/runner.hpp"

#include "scenarios/file/scenario_error.hpp"

#include <gtest/gtest.h>

#include <cmath>

using chaostrack::predictor::PolarEkf;
using namespace chaostrack;

TEST(PolarEkf, TheReadingOfAStateIsItsRangeAnglesAndRangeRateWithTheirJacobian) {
  PolarEkf::State x;
  x << 4, 6, 12, 1, -2, 0.5; // 3, 4, 12 from the site (1, 2, 0): range 13
  const Eigen::Vector3d site(1, 2, 0);
  const Eigen::VectorXd h = PolarEkf::measure(x, site, true);
  EXPECT_NEAR(h[0], 13, 1e-12);
  EXPECT_NEAR(h[1], std::atan2(4, 3), 1e-12);
  EXPECT_NEAR(h[2], std::atan2(12, 5), 1e-12);
  EXPECT_NEAR(h[3], (3 * 1 + 4 * -2 + 12 * 0.5) / 13.0, 1e-12);
  const Eigen::MatrixXd H = PolarEkf::jacobian(x, site, true);
  for (int j = 0; j < 6; ++j) { // central differences
    PolarEkf::State up = x, down = x;
    up[j] += 1e-6;
    down[j] -= 1e-6;
    const Eigen::VectorXd numeric =
        (PolarEkf::measure(up, site, true) - PolarEkf::measure(down, site, true)) / 2e-6;
    for (int i = 0; i < 4; ++i)
      EXPECT_NEAR(H(i, j), numeric[i], 1e-7) << "row " << i << ", state " << j;
  }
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

TEST(PolarEkf, AtShortRangeTheRawAndTheConvertedFilterAgreeWithin2Percent) {
  const auto sc = scenarios::parse_scenario(
      short_range("[{type: cv-ekf, process_noise: 0.3}, {type: cv-ekf, label: converted, "
                  "process_noise: 0.3, measurement: converted}]"),
      "s.yaml");
  const auto r = scenarios::run_scenario(sc);
  const double raw = r.predictors.at(0).next().against_truth.rmse_3d,
               converted = r.predictors.at(1).next().against_truth.rmse_3d;
  std::printf("1-step 3-D RMSE: polar %.4f m, converted %.4f m\n", raw, converted);
  EXPECT_LT(std::abs(raw / converted - 1), 0.02);
  EXPECT_GT(r.predictors[0].counters.at("polar_updates")[0], 100);
  EXPECT_EQ(r.predictors[1].counters.at("polar_updates")[0], 0);
}

TEST(PolarEkf, ARawReadingPredictorNeedsARadar) {
  const std::string positions = R"(name: p
source: {type: kinematic}
sensor: {gaussian: {sigma: 1}}
predictors:
  - {type: cv-ekf}
)";
  EXPECT_EQ(test::scenario_error_of(positions),
            "s.yaml:5:5: cv-ekf takes a radar's raw readings (range, azimuth, elevation), but the "
            "sensor gives positions only: give it a radar, or measurement: converted");
  EXPECT_EQ(test::scenario_error_of(positions.substr(0, positions.size() - 2) +
                                    ", measurement: converted}\n"),
            "(no error)");
}
