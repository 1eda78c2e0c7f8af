// Recorded CSV tracks: parsing, bad input, geodetic conversion, resampling.
#include "chaostrack/scenarios/recorded_track.hpp"
#include "chaostrack/scenarios/scenario.hpp"

#include "eigen_test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace chaostrack::scenarios;
namespace fs = std::filesystem;

namespace {

fs::path write(const std::string &name, const std::string &text) {
  const auto dir = fs::temp_directory_path() / "chaostrack_tracks";
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

std::string error_of(const std::string &text, const std::string &columns = "auto") {
  const auto path = write("bad.csv", text);
  try {
    load_track_csv(path, columns, std::nullopt);
  } catch (const ScenarioError &e) {
    const std::string what = e.what();
    return what.substr(path.string().size()); // from the ':' after the file name
  }
  return "(no error)";
}

TEST(RecordedTrack, ReadsXyz) {
  const auto t = load_track_csv(write("ok.csv", "t,x,y,z\n0,1,2,3\n0.5,1.5,2,3\n\n1.25,2,2,3\n"),
                                "auto", std::nullopt);
  ASSERT_EQ(t.t.size(), 3u);
  EXPECT_EQ(t.t[2], 1.25);
  EXPECT_EIGEN_NEAR(t.position[1], Eigen::Vector3d(1.5, 2, 3), 0.0);
}

TEST(RecordedTrack, BadInputNamesLineAndColumn) {
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2,3\n0.5,1,x2,3\n"), ":3:7: y 'x2' is not a number");
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2,3\n0.5,1,nan,3\n"), ":3:7: y is nan, not a finite number");
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2,3\n1,1,2,3\n1,1,2,3\n"),
            ":4:1: timestamp 1 duplicates the previous one (1): timestamps must increase");
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2,3\n2,1,2,3\n1,1,2,3\n"),
            ":4:1: timestamp 1 is before the previous one (2): timestamps must increase");
  EXPECT_EQ(error_of("t,x,y\n0,1,2\n"),
            ":1:1: header 't,x,y' must be t,x,y,z or t,lat,lon,alt (columns: auto)");
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2,3\n"), ": needs at least 2 samples, has 1");
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2\n"), ":2: expected 4 fields (0,1,2), got 3");
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2,3\n"
                     "1,2,3,4\n",
                     "geodetic"),
            ":1:1: header 't,x,y,z' must be t,lat,lon,alt (columns: geodetic)");
}

TEST(RecordedTrack, GeodeticToEnuClosedForms) {
  const std::array<double, 3> origin{0.0, 0.0, 0.0};
  // Straight up.
  EXPECT_EIGEN_NEAR(geodetic_to_enu({0.0, 0.0, 100.0}, origin), Eigen::Vector3d(0, 0, 100), 1e-9);
  // Along the equator by dlon: east = a sin(dlon), up = a (cos(dlon) - 1).
  const double a = 6378137.0, dlon = 0.01 * M_PI / 180;
  EXPECT_EIGEN_NEAR(geodetic_to_enu({0.0, 0.01, 0.0}, origin),
                    Eigen::Vector3d(a * std::sin(dlon), 0, a * (std::cos(dlon) - 1)), 1e-6);
  // Along a meridian at the equator: north over the meridian radius of curvature
  // M = a (1 - e^2) near the equator, to first order.
  const double f = 1 / 298.257223563, e2 = f * (2 - f);
  const Eigen::Vector3d n = geodetic_to_enu({0.001, 0.0, 0.0}, origin);
  EXPECT_NEAR(n[1], a * (1 - e2) * 0.001 * M_PI / 180, 1e-3);
  EXPECT_NEAR(n[0], 0.0, 1e-9);
  // At the origin itself, any origin.
  EXPECT_EIGEN_NEAR(geodetic_to_enu({47.3, 8.5, 400}, {47.3, 8.5, 400}), Eigen::Vector3d::Zero(),
                    1e-9);
}

TEST(RecordedTrack, GeodeticFileUsesTheFirstSampleAsOrigin) {
  const auto t = load_track_csv(write("geo.csv", "t,lat,lon,alt\n0,47.3,8.5,400\n1,47.3,8.5,450\n"),
                                "auto", std::nullopt);
  EXPECT_EIGEN_NEAR(t.position[0], Eigen::Vector3d::Zero(), 1e-9);
  EXPECT_EIGEN_NEAR(t.position[1], Eigen::Vector3d(0, 0, 50), 1e-6);
}

TEST(RecordedTrack, ResamplingInterpolatesAndGapsBecomeMissing) {
  RecordedTrack track;
  track.t = {0.0, 0.9, 1.6, 5.0, 6.0};
  for (double t : track.t)
    track.position.emplace_back(t, 2 * t, 0);
  const auto r = resample(track, 1.0, 1.0, std::nullopt);
  ASSERT_EQ(r.t.size(), 7u); // 0..6
  // t = 1 lies between 0.9 and 1.6 (0.7 s apart): interpolated; 2, 3 and 4 lie
  // in the 3.4 s gap between 1.6 and 5: missing; 5 and 6 are recorded.
  const std::vector<bool> valid = {true, true, false, false, false, true, true};
  EXPECT_EQ(r.valid, valid);
  EXPECT_EIGEN_NEAR(r.position.row(1).transpose(), Eigen::Vector3d(1, 2, 0), 1e-12);
  EXPECT_EIGEN_NEAR(r.position.row(5).transpose(), Eigen::Vector3d(5, 10, 0), 0.0);
  EXPECT_EIGEN_NEAR(r.position.row(3).transpose(), Eigen::Vector3d::Zero(), 0.0);
  // A fixed sample count may run past the recording: those samples are missing.
  const auto longer = resample(track, 1.0, 1.0, 9);
  // A wider max_gap bridges the 3.4 s gap.
  EXPECT_TRUE(resample(track, 1.0, 3.5, std::nullopt).valid[3]);
  EXPECT_FALSE(longer.valid[7]);
  EXPECT_FALSE(longer.valid[8]);
}

} // namespace
