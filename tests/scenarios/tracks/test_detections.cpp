// Detection files: scans grouped by time, each covariance form, the origin
// kept, a round trip through the writer, truths per target, and bad files
// refused at their line and column.
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/tracks/detections.hpp"
#include "chaostrack/sim/radar.hpp"
#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace chaostrack::scenarios;
namespace fs = std::filesystem;

namespace {
fs::path write(const std::string &name, const std::string &text) {
  return chaostrack::test::write_temp_file("chaostrack_detections", name, text);
}
std::string error_of(const std::string &text) {
  const auto path = write("bad.csv", text);
  try {
    load_detections_csv(path);
  } catch (const ScenarioError &e) {
    return std::string(e.what()).substr(path.string().size());
  }
  return "(no error)";
}
} // namespace

TEST(Detections, RowsOfOneTimeAreOneScanWithTheirOriginAndCovariance) {
  const auto path = write("scans.csv", "T,X,Y,Z,Origin,sigma,extra\n"
                                       "0,1,2,3,a,2,q\n0,10,20,30,clutter,1,q\n"
                                       "1,1.5,2,3,a,2,q\n\n2,5,5,5,b,0.5,q\n");
  const auto scans = load_detections_csv(path);
  ASSERT_EQ(scans.size(), 3u);
  EXPECT_EQ(scans[0].t, 0);
  ASSERT_EQ(scans[0].detections.size(), 2u);
  EXPECT_EQ(scans[0].detections[1].origin, "clutter");
  EXPECT_EQ(scans[0].detections[1].position, Eigen::Vector3d(10, 20, 30));
  EXPECT_EQ(*scans[0].detections[0].covariance, Eigen::Matrix3d::Identity() * 4);
  EXPECT_EQ(scans[2].detections[0].origin, "b");
  // Written and read again: the same scans, one sigma where every
  // covariance is a multiple of the identity; six covariance terms where a
  // covariance is not a multiple of the identity.
  const auto plain = fs::temp_directory_path() / "chaostrack_detections" / "plain.csv";
  write_detections_csv(plain, scans);
  std::ifstream first(plain);
  std::string head;
  std::getline(first, head);
  EXPECT_EQ(head, "t,x,y,z,origin,sigma");
  const auto read = load_detections_csv(plain);
  ASSERT_EQ(read.size(), 3u);
  EXPECT_EQ(*read[2].detections[0].covariance, *scans[2].detections[0].covariance);
  EXPECT_EQ(read[1].detections[0].position, scans[1].detections[0].position);
  auto full = scans;
  full[1].detections[0].covariance =
      (Eigen::Matrix3d() << 4, 1, 0, 1, 3, 0.5, 0, 0.5, 2).finished();
  const auto out = fs::temp_directory_path() / "chaostrack_detections" / "again.csv";
  write_detections_csv(out, full);
  const auto again = load_detections_csv(out);
  ASSERT_EQ(again.size(), 3u);
  EXPECT_EQ(*again[1].detections[0].covariance, *full[1].detections[0].covariance);
  EXPECT_EQ(again[0].detections[1].origin, "clutter");
  std::ifstream in(out);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,x,y,z,origin,sxx,sxy,sxz,syy,syz,szz");
}

TEST(Detections, TruthsArePerTargetInTimeOrder) {
  const auto truths = load_truths_csv(
      write("truths.csv", "t,target,x,y,z\n0,a,0,0,0\n0,b,5,5,5\n1,a,1,0,0\n1,b,6,5,5\n"));
  ASSERT_EQ(truths.size(), 2u);
  EXPECT_EQ(truths.at("a").t, (std::vector<double>{0, 1}));
  EXPECT_EQ(truths.at("b").position[1], Eigen::Vector3d(6, 5, 5));
  const auto path = write("back.csv", "t,target,x,y,z\n1,a,0,0,0\n1,a,1,0,0\n");
  try {
    load_truths_csv(path);
    ADD_FAILURE() << "a repeated time was taken";
  } catch (const ScenarioError &e) {
    EXPECT_EQ(std::string(e.what()).substr(path.string().size()),
              ":3:1: target a's time 1 is not after its previous one (1)");
  }
}

TEST(Detections, BadFilesNameTheLineAndColumn) {
  EXPECT_EQ(error_of("t,x,y\n0,1,2\n"), ":1:1: the header lacks a column z (m)");
  EXPECT_EQ(error_of("t,x,y,z\n1,0,0,0\n0.5,0,0,0\n"),
            ":3:1: time 0.5 is before the previous row's (1): rows are in time order, a scan's "
            "rows at one time");
  EXPECT_EQ(error_of("t,x,y,z\n0,a,0,0\n"), ":2:2: x 'a' is not a number");
  EXPECT_EQ(error_of("t,x,y,z\n0,nan,0,0\n"), ":2:2: x is nan, not a finite number");
  EXPECT_EQ(error_of("t,x,y,z,sigma\n0,0,0,0,-1\n"), ":2:5: sigma -1 is negative");
  EXPECT_EQ(error_of("t,x,y,z,sxx,syy\n0,0,0,0,1,1\n"),
            ":1:1: give all six of sxx, sxy, sxz, syy, syz, szz, or one sigma, or no covariance");
  EXPECT_EQ(error_of("t,x,y,z,sxx,sxy,sxz,syy,syz,szz\n0,0,0,0,1,2,0,1,0,1\n"),
            ":2:5: the covariance is not positive semi-definite (its least eigenvalue is -1)");
  EXPECT_EQ(error_of("t,x,y,z\n0,0,0\n"), ":2: 3 fields, the header has 4");
}

TEST(Detections, ARadarsLogIsConvertedAboutItsSiteWithItsConvertedCovariance) {
  // A target 5 km off at azimuth 30 deg and elevation 10 deg from the site
  // (100, -200, 5): x = 100 + 5000 cos 10 cos 30, y = -200 + 5000 cos 10
  // sin 30, z = 5 + 5000 sin 10; its own azimuth sigma 0.2 deg, the rest the
  // scenario's (10 m, 0.1 deg).
  const auto path = write("radar.csv", "t,range,azimuth,elevation,origin,azimuth_sigma\n"
                                       "0,5000,30,10,a,0.2\n1,4000,-90,0,clutter,0.1\n");
  const RadarForm radar{{100, -200, 5}, 10, 0.1, 0.1};
  const auto scans = load_detections_csv(path, radar);
  ASSERT_EQ(scans.size(), 2u);
  const double d = M_PI / 180;
  const auto &a = scans[0].detections.at(0);
  EXPECT_NEAR(a.position[0], 100 + 5000 * std::cos(10 * d) * std::cos(30 * d), 1e-9);
  EXPECT_NEAR(a.position[1], -200 + 5000 * std::cos(10 * d) * std::sin(30 * d), 1e-9);
  EXPECT_NEAR(a.position[2], 5 + 5000 * std::sin(10 * d), 1e-9);
  // J diag(10^2, (0.2 deg)^2, (0.1 deg)^2) J^T, J the conversion's Jacobian.
  const chaostrack::sim::Polar p{5000, 30 * d, 10 * d};
  const Eigen::Matrix3d J = chaostrack::sim::conversion_jacobian(p);
  const Eigen::Matrix3d expected =
      J * Eigen::Vector3d(100, std::pow(0.2 * d, 2), std::pow(0.1 * d, 2)).asDiagonal() *
      J.transpose();
  ASSERT_TRUE(a.covariance);
  EXPECT_LT((*a.covariance - expected).norm(), 1e-9 * expected.norm());
  EXPECT_EQ(scans[1].detections.at(0).origin, "clutter");
  EXPECT_NEAR(scans[1].detections[0].position[1], -200 - 4000, 1e-9);
  EXPECT_EQ(error_of("t,range,azimuth,elevation\n0,1,2,3\n"),
            ":1:1: range, azimuth and elevation are a radar's: give its site (detections: {site: "
            "[x, y, z]})");
}
