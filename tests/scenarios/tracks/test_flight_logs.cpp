// IGC and GPX flight logs made here: coordinates by hand, midnight rollover,
// invalid fixes, the altitude chosen, and bad input named by file and line.
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/runner.hpp"
#include "chaostrack/scenarios/tracks/flight_logs.hpp"

#include "eigen_test_helpers.hpp"
#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace chaostrack::scenarios;
namespace fs = std::filesystem;

namespace {

fs::path write(const std::string &name, const std::string &text) {
  return chaostrack::test::write_temp_file("chaostrack_flight_logs", name, text);
}

// Header, extension record, four fixes (one invalid) across UTC midnight.
const std::string kIgc = "AFLY001\r\nHFDTEDATE:260322,01\r\nI013638FXA\r\n"
                         "B2359584730000N00830000EA0050000600012\r\n"
                         "B2359594730030N00830060EA0050100602012\r\n"
                         "LFLY a comment record\r\n"
                         "B0000004730060N00830120EV0050200604012\r\n"
                         "B0000014730090N00830180EA0050300606012\r\n";

std::string igc_error(const std::string &text) {
  const auto path = write("bad.igc", text);
  try {
    load_track_igc(path, IgcAltitude::gps, std::nullopt);
  } catch (const ScenarioError &e) {
    return std::string(e.what()).substr(path.string().size());
  }
  return "(no error)";
}

std::string gpx_error(const std::string &text) {
  const auto path = write("bad.gpx", text);
  try {
    load_track_gpx(path, std::nullopt);
  } catch (const ScenarioError &e) {
    return std::string(e.what()).substr(path.string().size());
  }
  return "(no error)";
}

std::string gpx_point(double lat, double lon, double ele, const std::string &time) {
  return "  <trkpt lat=\"" + std::to_string(lat) + "\" lon='" + std::to_string(lon) +
         "'>\n    <ele>" + std::to_string(ele) + "</ele>\n    <time>" + time +
         "</time>\n  </trkpt>\n";
}

} // namespace

TEST(FlightLogs, IgcFixesByHandAcrossMidnightWithoutTheInvalidOne) {
  const auto track = load_track_igc(write("a.igc", kIgc), IgcAltitude::gps, std::nullopt);
  ASSERT_EQ(track.t.size(), 3u); // the V fix is missing
  EXPECT_EQ(track.t[0], 0.0);
  EXPECT_EQ(track.t[1], 1.0);
  EXPECT_EQ(track.t[2], 3.0); // 00:00:01 the next day
  // 47 deg 30.090' N, 8 deg 30.180' E, GPS altitude 606 m, about the first fix.
  const std::array<double, 3> first{47.5, 8.5, 600}, last{47.5 + 0.090 / 60, 8.5 + 0.180 / 60, 606};
  EXPECT_EIGEN_NEAR(track.position[2], geodetic_to_enu(last, first), 1e-9);
  EXPECT_NEAR(track.position[2].y(), 0.090 / 60 * M_PI / 180 * 6.37e6, 2.0); // ~167 m north
  // South and west are negative: 33 deg 52.000' S, 151 deg 12.500' W and a fix 1' further.
  const auto south = load_track_igc(write("s.igc", "B0100003352000S15112500WA0000000010\n"
                                                   "B0100013353000S15113500WA0000000010\n"),
                                    IgcAltitude::gps, std::nullopt);
  EXPECT_EIGEN_NEAR(south.position[1],
                    geodetic_to_enu({-(33 + 53.0 / 60), -(151 + 13.5 / 60), 10},
                                    {-(33 + 52.0 / 60), -(151 + 12.5 / 60), 10}),
                    1e-9);
  EXPECT_LT(south.position[1].x(), 0); // west
  EXPECT_LT(south.position[1].y(), 0); // south
  const auto pressure = load_track_igc(write("a.igc", kIgc), IgcAltitude::pressure, std::nullopt);
  EXPECT_NEAR(pressure.position[2].z() - track.position[2].z(), 503 - 606 - (500 - 600), 1e-6);
}

TEST(FlightLogs, IgcBadRecordsNameTheirLineAndColumn) {
  EXPECT_EQ(igc_error("B235958473000\n"),
            ":1:1: B record of 13 characters; it needs 35 (B, HHMMSS, DDMMmmmN, DDDMMmmmE, A or V, "
            "pressure and GPS altitude)");
  EXPECT_EQ(igc_error("B2359584730000X00830000EA0050000600\n"),
            ":1:15: hemisphere 'X' is not N or S");
  EXPECT_EQ(igc_error("B2359584730000N00830000EA00500006x0\n"),
            ":1:31: GPS altitude '006x0' is not 5 digits");
  EXPECT_EQ(igc_error("B2359584730000N00830000EQ0050000600\n"),
            ":1:25: fix validity 'Q' is not A (3-D) or V (2-D or none)");
  EXPECT_EQ(igc_error("B2359584799000N00830000EA0050000600\n"),
            ":1:8: position 4799000N 00830000E is not a latitude and longitude");
  EXPECT_EQ(igc_error("B1200004730000N00830000EA0050000600\nB1200004730000N00830000EA0050000600\n"),
            ":2: time 12:00:00 repeats the previous fix's (12:00:00): times must increase");
  EXPECT_EQ(igc_error("B2461584730000N00830000EA0050000600\n"),
            ":1:2: time 246158 is not a time of day");
  EXPECT_EQ(igc_error("HFDTE260322\n"), ": needs at least 2 valid B records (fixes), has 0");
}

TEST(FlightLogs, GpxPointsInOrderWithCommentsSkipped) {
  const std::string gpx = "<?xml version=\"1.0\"?>\n<gpx version=\"1.1\">\n"
                          "<wpt lat=\"1\" lon=\"1\"><ele>5</ele></wpt>\n"
                          "<!-- <trkpt lat=\"9\" lon=\"9\"> not a point -->\n<trk><trkseg>\n" +
                          gpx_point(47.5, 8.5, 600, "2022-03-26T11:26:33Z") +
                          gpx_point(47.5005, 8.5, 610, "2022-03-26T11:26:34.5Z") +
                          gpx_point(47.5005, 8.501, 620, "2022-03-26T13:26:36+02:00") +
                          "</trkseg></trk></gpx>\n";
  const auto track = load_track_gpx(write("a.gpx", gpx), std::nullopt);
  ASSERT_EQ(track.t.size(), 3u);
  EXPECT_DOUBLE_EQ(track.t[1], 1.5);
  EXPECT_DOUBLE_EQ(track.t[2], 3.0);
  EXPECT_EIGEN_NEAR(track.position[2], geodetic_to_enu({47.5005, 8.501, 620}, {47.5, 8.5, 600}),
                    1e-9);
}

TEST(FlightLogs, GpxBadPointsNameTheirLine) {
  const std::string head = "<gpx>\n<trk><trkseg>\n";
  EXPECT_EQ(gpx_error(head + "<trkpt lat=\"47\" lon=\"8\"><ele>5</ele></trkpt>\n"),
            ":3: the track point has no <time>");
  EXPECT_EQ(gpx_error(head + gpx_point(47, 8, 5, "2022-03-26T11:26:33Z") +
                      "<trkpt lat=\"95\" lon=\"8\"><ele>5</ele><time>2022-03-26T11:26:34Z</time>"
                      "</trkpt>\n"),
            ":7: lat 95 or lon 8 out of range");
  EXPECT_EQ(gpx_error(head + "<trkpt lon=\"8\"><ele>5</ele><time>x</time></trkpt>\n"),
            ":3: the track point has no lat");
  EXPECT_EQ(gpx_error(head + "<trkpt lat=\"47\" lon=\"8\"><ele>high</ele><time>x</time></trkpt>\n"),
            ":3: <ele> 'high' is not a finite number");
  EXPECT_EQ(gpx_error(head + "<trkpt lat=\"47\" lon=\"8\"><ele>1</ele><time>noon</time></trkpt>")
                .rfind(":3: <time>: 'noon' is not an ISO 8601 time", 0),
            0u);
  EXPECT_EQ(gpx_error(head + "<trkpt lat=\"47\" lon=\"8\">"), ":3: a <trkpt> without </trkpt>");
  EXPECT_EQ(gpx_error(head), ": needs at least 2 track points (<trkpt>), has 0");
}

TEST(FlightLogs, ScenariosFlyIgcAndGpxSources) {
  write("s.igc", kIgc);
  write("s.gpx", "<gpx><trk><trkseg>" + gpx_point(47.5, 8.5, 600, "2022-03-26T11:26:33Z") +
                     gpx_point(47.5001, 8.5, 601, "2022-03-26T11:26:34Z") +
                     gpx_point(47.5002, 8.5, 602, "2022-03-26T11:26:35Z") +
                     "</trkseg></trk></gpx>");
  const std::vector<std::pair<std::string, std::size_t>> sources = {
      {"{type: igc, file: s.igc, altitude: pressure}", 4}, {"{type: gpx, file: s.gpx}", 3}};
  for (const auto &[source, samples] : sources) {
    SCOPED_TRACE(source);
    const auto path = write("s.yaml", "name: log\nsource: " + source +
                                          "\nsampling: {interval: 1}\npredictors:\n  - {type: "
                                          "persistence}\nmetrics: {warmup: 0}\n");
    const Scenario sc = load_scenario(path);
    const auto result = run_scenario(sc, {});
    EXPECT_EQ(result.series.t.size(), samples); // igc: 0..3 s, the invalid fix's sample missing
    // The saved scenario names the same source.
    const Scenario again = parse_scenario(save_scenario(sc), path.string(), path.parent_path());
    EXPECT_EQ(run_scenario(again, {}).series.measured, result.series.measured);
  }
  const auto bad = write("b.yaml", "name: log\nsource: {type: igc, file: s.igc, altitude: "
                                   "baro}\npredictors:\n  - {type: persistence}\n");
  try {
    load_scenario(bad);
    FAIL() << "altitude baro accepted";
  } catch (const ScenarioError &e) {
    EXPECT_NE(std::string(e.what()).find("b.yaml:2:"), std::string::npos) << e.what();
  }
}
