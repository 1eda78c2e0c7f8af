// Recorded CSV tracks: parsing, bad input, geodetic conversion, resampling.
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/run_outputs.hpp"
#include "chaostrack/scenarios/run/runner.hpp"
#include "chaostrack/scenarios/tracks/recorded_track.hpp"

#include "eigen_test_helpers.hpp"
#include "test_helpers.hpp"

#include <Eigen/Dense>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace chaostrack::scenarios;
namespace fs = std::filesystem;

namespace {

fs::path write(const std::string &name, const std::string &text) {
  return chaostrack::test::write_temp_file("chaostrack_tracks", name, text);
}

std::string error_of(const std::string &text, const std::string &columns = "auto") {
  const auto path = write("bad.csv", text);
  try {
    load_track_csv(path, TrackFormat{columns, {}, "s"}, std::nullopt);
  } catch (const ScenarioError &e) {
    const std::string what = e.what();
    return what.substr(path.string().size()); // from the ':' after the file name
  }
  return "(no error)";
}

TEST(RecordedTrack, ReadsXyz) {
  const auto t = load_track_csv(write("ok.csv", "t,x,y,z\n0,1,2,3\n0.5,1.5,2,3\n\n1.25,2,2,3\n"),
                                TrackFormat{}, std::nullopt);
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
            ":1:1: header 't,x,y' lacks one of x, y, z (columns: auto; names are found in any "
            "case and order: t, time or timestamp; x, y, z; or lat, lon, alt; else give columns: "
            "{t: time, x: X, y: Y, z: Z})");
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2,3\n"), ": needs at least 2 samples, has 1");
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2\n"), ":2: 3 fields, the header has 4");
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2,3\n"
                     "1,2,3,4\n",
                     "geodetic"),
            ":1:1: header 't,x,y,z' lacks one of lat, lon, alt (columns: geodetic; names are found "
            "in any case and order: t, time or timestamp; x, y, z; or lat, lon, alt; else give "
            "columns: {t: time, x: X, y: Y, z: Z})");
  // Extreme values: refused at their line, before their squares overflow the metrics.
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2,3\n0.5,1e308,2,3\n"),
            ":3: position (1e+308, 2, 3) m is beyond +-1e+09 m, the largest coordinate a track "
            "may hold");
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2,3\n0.5,2e308,2,3\n"),
            ":3:5: x '2e308' is beyond the range of a double");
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
                                TrackFormat{}, std::nullopt);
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

// Track files as they come: every way of naming the columns reads the same track.
TEST(RecordedTrack, EveryColumnFormReadsTheSameTrack) {
  const auto reference = load_track_csv(
      write("ref.csv", "t,x,y,z\n0,1,2,3\n0.5,1.5,2.5,3\n2,4,5,6\n"), TrackFormat{}, std::nullopt);
  const auto same = [&](const std::string &name, const std::string &text, const TrackFormat &f) {
    const auto t = load_track_csv(write(name, text), f, std::nullopt);
    ASSERT_EQ(t.t.size(), 3u) << name;
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_EQ(t.t[k] - t.t[0], reference.t[k]) << name << " sample " << k;
      EXPECT_EQ(t.position[k], reference.position[k]) << name << " sample " << k;
    }
  };
  same("case.csv", "Time,X,Y,Z\n0,1,2,3\n0.5,1.5,2.5,3\n2,4,5,6\n", {});
  same("order.csv", "z,x,note,timestamp,y\n3,1,a,0,2\n3,1.5,b,0.5,2.5\n6,4,c,2,5\n", {});
  same("names.csv", "time_s,east,north,up,speed\n0,1,2,3,9\n0.5,1.5,2.5,3,9\n2,4,5,6,9\n",
       {"map", {{"t", "TIME_S"}, {"x", "east"}, {"y", "North"}, {"z", "up"}}, "s"});
  same("numbers.csv", "a,b,c,d,e\n9,0,1,2,3\n9,0.5,1.5,2.5,3\n9,2,4,5,6\n",
       {"map", {{"t", "#2"}, {"x", "#3"}, {"y", "#4"}, {"z", "#5"}}, "s"});
  same("ms.csv", "t,x,y,z\n0,1,2,3\n500,1.5,2.5,3\n2000,4,5,6\n", {"auto", {}, "ms"});
  same("iso.csv",
       "time,x,y,z\n2024-05-01T12:00:00Z,1,2,3\n2024-05-01 12:00:00.5Z,1.5,2.5,3\n"
       "2024-05-01T14:00:02+02:00,4,5,6\n",
       {"auto", {}, "iso8601"});
}

TEST(RecordedTrack, ColumnMapsAndTimesNameWhatIsWrong) {
  const auto error = [](const std::string &text, const TrackFormat &f) {
    const auto path = write("bad-map.csv", text);
    try {
      load_track_csv(path, f, std::nullopt);
    } catch (const ScenarioError &e) {
      return std::string(e.what()).substr(path.string().size());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(error("a,b,c,d\n0,1,2,3\n1,1,2,3\n",
                  {"map", {{"t", "a"}, {"x", "b"}, {"y", "c"}, {"z", "height"}}, "s"}),
            ":1:1: column 'height' (for z) is not in the header 'a,b,c,d'");
  EXPECT_EQ(error("a,b,c,d\n0,1,2,3\n1,1,2,3\n",
                  {"map", {{"t", "#1"}, {"x", "#2"}, {"y", "#3"}, {"z", "#7"}}, "s"}),
            ":1:1: column #7 (for z) is not among the header's 4 columns");
  EXPECT_EQ(error("t,time,x,y,z\n0,0,1,2,3\n", {}),
            ":1:1: header 't,time,x,y,z' has two t columns ('t' and 'time'): give columns: {t: "
            "...}");
  EXPECT_EQ(error("time,x,y,z\n2024-05-01T12:00:00Z,1,2,3\n2024-05-01T12,1,2,3\n",
                  {"auto", {}, "iso8601"}),
            ":3:1: '2024-05-01T12' is not an ISO 8601 time (expected YYYY-MM-DDThh:mm:ss; "
            "e.g. 2024-05-01T12:00:00.25Z)");
}

TEST(Iso8601, SecondsSinceTheEpochByHand) {
  EXPECT_EQ(iso8601_seconds("1970-01-01T00:00:00Z"), 0.0);
  EXPECT_EQ(iso8601_seconds("1969-12-31T23:59:59Z"), -1.0);
  EXPECT_EQ(iso8601_seconds("2000-03-01T00:00:00"), 951868800.0); // after a leap day of a /400 year
  EXPECT_EQ(iso8601_seconds("2024-05-01T12:00:00.25+02:00"), 1714557600.25);
  EXPECT_EQ(iso8601_seconds("2024-05-01 07:30:00.25-0230"), 1714557600.25);
  EXPECT_THROW(iso8601_seconds("2023-02-29T00:00:00Z"), std::invalid_argument);
  EXPECT_THROW(iso8601_seconds("2024-13-01T00:00:00Z"), std::invalid_argument);
  EXPECT_THROW(iso8601_seconds("2024-05-01T12:00:00 CET"), std::invalid_argument);
  EXPECT_THROW(iso8601_seconds("yesterday"), std::invalid_argument);
}

// In a scenario: a column map by name, and the recorded times kept as they are.
// Milliseconds read as seconds step by 200 "s": warned as a likely unit
// mistake, as is a step below 1 ms; a time_unit written says what is meant.
TEST(RecordedTrack, ATimeStepThatLooksLikeAnotherUnitIsWarned) {
  const auto csv = write("ms.csv", "t,x,y,z\n0,0,0,100\n200,1,0,100\n400,2,0,100\n600,3,0,100\n");
  const auto series_of = [&](const std::string &extra) {
    return make_series(parse_scenario("name: t\nsource: {type: csv, file: ms.csv" + extra +
                                          "}\npredictors: [{type: persistence}]\n",
                                      "s.yaml", csv.parent_path()));
  };
  const auto warned = series_of("");
  ASSERT_EQ(warned.warnings.size(), 1u);
  EXPECT_EQ(warned.warnings[0], csv.string() +
                                    ": the median time step is 200 s, reading the times as seconds "
                                    "(the default); if they are milliseconds, give time_unit "
                                    "(time_unit: ms)");
  EXPECT_TRUE(series_of(", time_unit: ms").warnings.empty());
  EXPECT_TRUE(series_of(", time_unit: s").warnings.empty()); // said so: taken as written
  const auto fine = write("us.csv", "t,x,y,z\n0,0,0,100\n0.0002,1,0,100\n0.0004,2,0,100\n");
  const auto tiny = make_series(parse_scenario(
      "name: t\nsource: {type: csv, file: us.csv}\npredictors: [{type: persistence}]\n", "s.yaml",
      fine.parent_path()));
  ASSERT_EQ(tiny.warnings.size(), 1u);
  EXPECT_NE(tiny.warnings[0].find("the median time step is 0.0002 s"), std::string::npos)
      << tiny.warnings[0];
}

TEST(RecordedTrack, AScenarioKeepsRecordedTimesWithResampleNone) {
  const auto csv = write("irregular.csv", "Time,East,North,Up\n0,0,0,100\n0.2,1,0,100\n"
                                          "0.5,2.5,0,100\n0.6,3,0,100\n0.8,4,0,100\n1.0,5,0,100\n");
  const std::string head = "name: t\nsource: {type: csv, file: irregular.csv, columns: {t: time, "
                           "x: east, y: north, z: up}";
  const auto kept = parse_scenario(head + ", resample: none}\npredictors: [{type: persistence}]\n",
                                   "s.yaml", csv.parent_path());
  const auto series = make_series(kept);
  EXPECT_EQ(series.t, (std::vector<double>{0, 0.2, 0.5, 0.6, 0.8, 1.0}));
  EXPECT_EQ(series.truth(2, 0), 2.5);
  // Linear (the default) puts it on the median step's grid, 0.2 s: 6 samples.
  const auto grid = make_series(
      parse_scenario(head + "}\npredictors: [{type: persistence}]\n", "s.yaml", csv.parent_path()));
  ASSERT_EQ(grid.size(), 6u);
  EXPECT_DOUBLE_EQ(grid.truth(2, 0), 2.0); // 0.4 s, between 1 m at 0.2 s and 2.5 m at 0.5 s
  // The saved scenario keeps the map and the choice.
  const auto saved = parse_scenario(save_scenario(kept), "saved.yaml", csv.parent_path());
  const auto &c = std::get<CsvSource>(saved.source);
  EXPECT_EQ(c.columns, "map");
  EXPECT_EQ(c.column_map.at("x"), "east");
  EXPECT_EQ(c.resample, "none");
}

// On a recording the only truth is the measurement: consistency is against it
// with P + R, R the predictor's measurement_noise (2 m here), and says so.
TEST(RecordedTrack, ConsistencyIsAgainstTheMeasurementWithPPlusR) {
  std::string text = "t,x,y,z\n";
  for (int k = 0; k < 60; ++k) // a wobbling line: the filter's errors are not all zero
    text += fmt::format("{},{},{},100\n", 0.2 * k, 3.0 * k + (k % 3 == 0 ? 0.7 : -0.35), 0.5 * k);
  const auto csv = write("wobble.csv", text);
  const auto sc =
      parse_scenario("name: t\nsource: {type: csv, file: wobble.csv}\npredictors: [{type: "
                     "cv-kalman, measurement_noise: 2}]\nmetrics: {warmup: 5}\n",
                     "s.yaml", csv.parent_path());
  const auto r = run_scenario(sc);
  const auto &h = r.predictors[0].next();
  ASSERT_TRUE(h.consistency.has_value());
  EXPECT_EQ(h.consistency_against, "the measurement, with P + R");
  // By hand: e' (P + 4 I)^-1 e against the measurement, from sample 5 on.
  double sum = 0;
  int n = 0;
  for (int k = 5; k < 60; ++k) {
    if (!h.predicted[k] || !h.covariance_valid[k])
      continue;
    Eigen::Matrix3d S;
    for (int c = 0; c < 3; ++c)
      for (int a = 0; a < 3; ++a)
        S(a, c) = h.covariance(k, c * 3 + a) + (a == c ? 4.0 : 0.0);
    const Eigen::Vector3d e = (h.prediction.row(k) - r.series.measured.row(k)).transpose();
    sum += e.dot(S.ldlt().solve(e));
    ++n;
  }
  ASSERT_GT(n, 40);
  EXPECT_EQ(h.consistency->scored, static_cast<std::size_t>(n));
  EXPECT_NEAR(h.consistency->nees, sum / n, 1e-9);
  EXPECT_EQ(metrics_json(sc, r,
                         nlohmann::json::array())["predictors"][0]["consistency"]["own"]["against"],
            "the measurement, with P + R");
}

TEST(RecordedTrack, AOneAxisTrackIsReadAndRunOnItsAxis) {
  // A researcher's 1-D series: t and x only, read with observe: x.
  std::string text = "t,x\n";
  for (int k = 0; k < 60; ++k)
    text += std::to_string(0.5 * k) + "," + std::to_string(2.0 * k) + "\n";
  const auto csv = write("one-axis.csv", text);
  TrackFormat f;
  f.observe = "x";
  const auto t = load_track_csv(csv, f, std::nullopt);
  ASSERT_EQ(t.t.size(), 60u);
  EXPECT_EIGEN_NEAR(t.position[3], Eigen::Vector3d(6, 0, 0), 0.0);
  // Without observe it is refused with the way out named.
  EXPECT_NE(error_of(text).find("(for a track of one axis, give the source observe: x, y or z)"),
            std::string::npos)
      << error_of(text);
  const auto sc =
      parse_scenario("name: t\nsource: {type: csv, file: one-axis.csv, observe: x}\npredictors: "
                     "[{type: persistence}, {type: cv-kalman}]\nmetrics: {warmup: 5}\n",
                     "s.yaml", csv.parent_path());
  EXPECT_EQ(scenario_axes(sc), 1);
  const auto r = run_scenario(sc);
  ASSERT_EQ(r.series.axes, (std::vector<std::string>{"x"}));
  // Persistence on a line at 1 m per 0.5 s sample... 2 m per sample: off by 2 m.
  EXPECT_NEAR(r.predictors[0].next().against_truth.rmse_3d, 2.0, 1e-12);
  const auto saved = parse_scenario(save_scenario(sc), "saved.yaml", csv.parent_path());
  EXPECT_EQ(std::get<CsvSource>(saved.source).observe, "x");
}
