// CSV output: content, and no partial file on failure.
#include "chaostrack/sim/csv_output.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace chaostrack::sim;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string &name) {
  const auto dir = fs::temp_directory_path() / ("chaostrack_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const fs::path &p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CsvOutput, WritesTruthWithRoundTripPrecision) {
  const auto dir = temp_dir("truth");
  Trajectory t;
  t.state_names = {"x", "y", "z"};
  t.t = {0.0, 0.1};
  t.states.resize(2, 3);
  t.states << 1.0, 0.1, 1.0 / 3.0, -2.5, 1e-20, 7.0;
  write_truth_csv(dir / "t.csv", t);
  EXPECT_EQ(slurp(dir / "t.csv"), "t,x,y,z\n0,1,0.1,0.3333333333333333\n0.1,-2.5,1e-20,7\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
}

TEST(CsvOutput, MissingMeasurementsHaveEmptyFields) {
  const auto dir = temp_dir("meas");
  std::vector<Measurement> m = {{0.0, {1, 2, 3}, true, 0.0, {}, {}},
                                {0.2, {0, 0, 0}, false, 0.2, {}, {}}};
  write_measurements_csv(dir / "m.csv", m);
  EXPECT_EQ(slurp(dir / "m.csv"), "t,x,y,z,valid\n0,1,2,3,1\n0.2,,,,0\n");
}

TEST(CsvOutput, NonFiniteDataLeavesNoFileBehind) {
  const auto dir = temp_dir("nan");
  std::vector<Measurement> m = {{0.0, {1, 2, 3}, true, 0.0, {}, {}},
                                {0.2, {std::nan(""), 0, 0}, true, 0.2, {}, {}}};
  EXPECT_THROW(write_measurements_csv(dir / "m.csv", m), std::runtime_error);
  Trajectory t;
  t.state_names = {"x", "y", "z"};
  t.t = {0.0};
  t.states = Eigen::RowVector3d(INFINITY, 0, 0);
  EXPECT_THROW(write_truth_csv(dir / "t.csv", t), std::runtime_error);
  EXPECT_TRUE(fs::is_empty(dir)) << "a partial file was left behind";
}

TEST(CsvOutput, MissingDirectoryIsAClearError) {
  std::vector<Measurement> m = {{0.0, {1, 2, 3}, true, 0.0, {}, {}}};
  try {
    write_measurements_csv("/nonexistent_dir_chaostrack/m.csv", m);
    FAIL();
  } catch (const std::runtime_error &e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
}

} // namespace
