// A user's predictor type through the public registry: indistinguishable from
// a built-in one in YAML, runs, sweeps and comparison experiments.
#include "chaostrack/predictor/factory.hpp"
#include "chaostrack/scenarios/experiments/comparison_experiment.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/runner.hpp"
#include "chaostrack/scenarios/sweeps/sweep.hpp"
#include "consumer/alpha_beta.hpp"
#include "registry_fixture.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace chaostrack;
namespace fs = std::filesystem;

namespace {

using consumer::AlphaBeta; // the consumer example's own predictor

// Each test registers what it uses; the fixture takes it out again.
class Registry : public test::RestoresGlobalRegistry {};

void register_alpha_beta() {
  predictor::register_predictor_type(
      "test-alpha-beta", {"alpha", "beta"},
      predictor::ScalarFactory([](const predictor::Parameters &p, int) {
        return std::make_unique<AlphaBeta>(p.number("alpha", 0.5), p.number("beta", 0.1));
      }),
      "alpha-beta filter per axis (a test's own)");
}

const std::string kScenario = R"(name: line
source: {type: kinematic, model: cv, process_noise: 0, position: [0, 0, 0], velocity: [3, 4, 0]}
sampling: {interval: 0.5, samples: 40}
predictors: [{type: test-alpha-beta, alpha: 0.8, beta: 0.4}, {type: cv-kalman}]
metrics: {warmup: 10, horizons: [1]}
)";

TEST_F(Registry, ARegisteredTypeLoadsRunsAndIsListed) {
  register_alpha_beta();
  EXPECT_TRUE(predictor::predictor_types().count("test-alpha-beta"));
  EXPECT_FALSE(predictor::builtin_predictors().find("test-alpha-beta")); // the built-ins stay
  const auto sc = scenarios::parse_scenario(kScenario, "line.yaml");
  const auto r = scenarios::run_scenario(sc);
  ASSERT_EQ(r.predictors[0].type, "test-alpha-beta");
  // On a noise-free straight line an alpha-beta filter converges to exact predictions.
  EXPECT_LT(r.predictors[0].next().against_truth.rmse_3d, 1e-3);
  EXPECT_EQ(r.predictors[0].parameters.number("alpha", 0), 0.8);
  // The resolved scenario names it and repeats the run.
  const auto again = scenarios::run_scenario(
      scenarios::parse_scenario(scenarios::save_scenario(r.resolved), "again.yaml"));
  EXPECT_TRUE(
      (again.predictors[0].next().prediction.array() == r.predictors[0].next().prediction.array())
          .all());
}

TEST_F(Registry, UnknownParametersGetTheClosestNameAndDuplicatesAreRefused) {
  register_alpha_beta();
  std::string message;
  try {
    scenarios::parse_scenario("name: t\nsource: {type: kinematic}\npredictors: [{type: "
                              "test-alpha-beta, alpah: 0.5}]\n",
                              "t.yaml");
  } catch (const scenarios::ScenarioError &e) {
    message = e.what();
  }
  EXPECT_NE(message.find("t.yaml:3:38"), std::string::npos) << message;
  EXPECT_NE(message.find("(did you mean 'alpha'?)"), std::string::npos) << message;
  try {
    predictor::register_predictor_type(
        "test-alpha-beta", {}, predictor::ScalarFactory([](const predictor::Parameters &, int) {
          return std::make_unique<AlphaBeta>(0.5, 0.1);
        }));
    ADD_FAILURE() << "registered twice";
  } catch (const std::invalid_argument &e) {
    EXPECT_STREQ(e.what(), "predictor type 'test-alpha-beta' is registered twice");
  }
  EXPECT_THROW(predictor::register_predictor_type(
                   "cv-kalman", {}, predictor::WholeFactory([](const predictor::Parameters &, int) {
                     return std::unique_ptr<predictor::Predictor>();
                   })),
               std::invalid_argument); // a built-in name is taken too
}

TEST_F(Registry, ASeededTypeGetsDerivedSeedsPerAxis) {
  register_alpha_beta(); // the scenario names it
  std::vector<double> seen;
  predictor::register_predictor_type(
      "test-seeded", {"seed"},
      predictor::ScalarFactory([&seen](const predictor::Parameters &p, int) {
        seen.push_back(p.number("seed", -1));
        return std::make_unique<AlphaBeta>(0.5, 0.1);
      }));
  auto sc = scenarios::parse_scenario(kScenario, "line.yaml");
  sc.predictors = {{"test-seeded", "", {}}};
  seen.clear();
  const auto r = scenarios::run_scenario(sc);
  const auto seed = static_cast<std::uint64_t>(r.predictors[0].parameters.number("seed", -1));
  EXPECT_EQ(seed, predictor::predictor_seed(sc.seed, "test-seeded"));
  ASSERT_EQ(seen.size(), 3u);
  for (std::uint64_t a = 0; a < 3; ++a)
    EXPECT_EQ(seen[a], static_cast<double>(predictor::derive_seed(seed, {a})));
}

TEST_F(Registry, ARegisteredTypeRunsInASweepAndAComparison) {
  register_alpha_beta();
  const fs::path dir = fs::temp_directory_path() / "chaostrack-registry-sweep";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "line.yaml") << kScenario;
  std::ofstream(dir / "sweep.yaml")
      << "experiment: sweep\nname: s\nscenarios: [line.yaml]\ngrid: {sigma: [0, 0.5]}\n"
         "seeds: [1, 2]\npredictors: [{type: test-alpha-beta, alpha: 0.8, beta: 0.4}]\n";
  const auto sweep = scenarios::load_sweep(dir / "sweep.yaml");
  ASSERT_EQ(sweep.cases.size(), 4u);
  const auto result = scenarios::run_case(sweep, sweep.cases[0]);
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_LT(result.rmse_3d, 1e-3);

  scenarios::ComparisonExperiment e;
  e.name = "c";
  e.scenario = scenarios::parse_scenario(kScenario, "line.yaml");
  e.runs = 2;
  const auto report = scenarios::run_comparison_experiment(e, 1);
  ASSERT_EQ(report.rows.size(), 2u);
  EXPECT_EQ(report.rows[0].type, "test-alpha-beta");
  EXPECT_NE(scenarios::comparison_markdown(report).find("| test-alpha-beta |"), std::string::npos);
  fs::remove_all(dir);
}

} // namespace
