// Experiment 1 (Table 1) end to end, shortened, and its file's bad input.
#include "chaostrack/scenarios/experiments/identification_experiment.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"

#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace chaostrack::scenarios;
namespace fs = std::filesystem;

namespace {

const fs::path kFile =
    chaostrack::test::shipped_scenarios() / "experiments" / "paper-identification.yaml";

TEST(IdentificationExperiment, ShippedFileLoadsWithThePapersSettings) {
  const auto e = load_identification_experiment(kFile);
  EXPECT_EQ(e.kernels.size(), 19u);
  EXPECT_EQ(e.runs, 50);
  EXPECT_EQ(e.pso.population, 100);
  EXPECT_EQ(e.pso.iterations, 500);
  EXPECT_EQ(e.pso.inertia, 0.8);
  EXPECT_EQ(e.pso.paper.intervals, 29);
  EXPECT_EQ(e.methods, (std::vector<std::string>{"paper", "sequence", "chaotic", "random"}));
}

TEST(IdentificationExperiment, RunsEveryMethodAndWlsRecoversTheKernels) {
  auto e = load_identification_experiment(kFile);
  e.runs = 2;
  e.pso.iterations = 30;
  const auto r = run_identification_experiment(e);
  ASSERT_EQ(r.methods.size(), 5u);
  EXPECT_EQ(r.methods.back().method, "wls");
  EXPECT_LE(r.methods.back().max_error, 1e-9);
  for (const auto &m : r.methods) {
    EXPECT_EQ(m.error.size(), 19);
    EXPECT_NEAR(m.mean_error, m.error.mean(), 1e-15);
    EXPECT_TRUE(m.mean_kernels.allFinite());
  }
  EXPECT_EQ(r.kernel_names.front(), "h1(0)");
}

std::string error_of(const std::string &yaml) {
  const auto path = fs::temp_directory_path() / "ident.yaml";
  std::ofstream(path) << yaml;
  try {
    load_identification_experiment(path);
  } catch (const ScenarioError &e) {
    return std::string(e.what()).substr(path.string().size());
  }
  return "(no error)";
}

TEST(IdentificationExperiment, BadFilesNameTheProblem) {
  EXPECT_EQ(error_of("experiment: identification\nkernels: [1, 2]\n"),
            ":2:10: 2 kernels given, the model with m = 3, p = 3 has 19");
  EXPECT_EQ(error_of("experiment: identification\npso: {population: 1}\n"),
            ":2:19: population = 1 is out of range [2, 100000]");
  EXPECT_EQ(
      error_of("experiment: identification\nmethods: [paper, lucky]\n"),
      ":2:18: unknown initial population 'lucky' (expected random, chaotic, sequence or paper)");
  EXPECT_EQ(error_of("experiment: identification\npso: {lower: 3}\n"),
            ":2:6: PSO: search bounds inverted: lower 3 >= upper 2");
  EXPECT_EQ(error_of("experiment: identification\nrunz: 3\n").substr(0, 27),
            ":2:1: unknown key 'runz' in");
  EXPECT_EQ(error_of("name: x\n"),
            ":1:1: this file is not an identification experiment (experiment: identification)");
}

} // namespace

// The printed Table 1, written out by hand for a report of two kernels and
// one method: each row its own kernel's name, true value, H* and E.
TEST(IdentificationExperiment, ThePrintedTableHasEachKernelOnItsRow) {
  IdentificationReport r;
  r.kernel_names = {"h1(0)", "h2(0,1)"};
  r.truth = Eigen::Vector2d(1.5, -0.25);
  MethodSummary m;
  m.method = "ga";
  m.mean_kernels = Eigen::Vector2d(1.4, -0.2);
  m.error = Eigen::Vector2d(0.1, 0.05);
  r.methods.push_back(m);
  std::ostringstream out;
  print_identification_report(out, r);
  std::istringstream lines(out.str());
  std::string header, first, second;
  std::getline(lines, header);
  std::getline(lines, first);
  std::getline(lines, second);
  EXPECT_EQ(header, "kernel           true |     ga H*         E");
  EXPECT_EQ(first, "h1(0)             1.5 |    1.4000  1.00e-01");
  EXPECT_EQ(second, "h2(0,1)         -0.25 |   -0.2000  5.00e-02");
}
