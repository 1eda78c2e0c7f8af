// Run-time plugins: the example plugin (examples/plugin/line_fit.cpp) loaded
// into this test program's registry, from the C++ API, a scenario and a sweep;
// each way a plugin can be wrong, with its message.
#include "chaostrack/predictor/plugin.hpp"
#include "chaostrack/scenarios/run/runner.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/sweeps/sweep.hpp"

#include "registry_fixture.hpp"
#include "test_helpers.hpp"

#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace chaostrack::predictor;
using namespace chaostrack::scenarios;
namespace fs = std::filesystem;
using chaostrack::test::message_of;

namespace {

// Each test loads the plugins it uses; the fixture forgets them again.
class Plugins : public chaostrack::test::RestoresGlobalRegistry {};

std::string line_fit() { return chaostrack::test::plugin_line_fit().string(); }

std::string plugin_path(const char *name) {
  return (chaostrack::test::test_plugins() / (std::string(name) + ".so")).string();
}

std::string fmt_message(const std::string &path, const std::string &why) {
  return "plugin " + path + ": " + why;
}

fs::path scratch(const std::string &name) {
  const auto dir = fs::temp_directory_path() / ("chaostrack_plugins_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

const std::string kLine = R"(source:
  type: uav3dof
  initial: {x: 0, y: 0, z: 1000, v: 30, theta: 0, psi: 0}
  maneuvers: [{maneuver: level, duration: 20}]
sampling: {interval: 0.2}
predictors:
  - {type: line-fit, samples: 4}
metrics: {warmup: 20, horizons: [1, 10]}
)";

TEST_F(Plugins, TheExamplePluginRegistersItsTypeWithItsDeclaredParameters) {
  const auto loaded = load_plugin(line_fit());
  EXPECT_EQ(loaded.path, fs::canonical(line_fit()).string());
  EXPECT_EQ(loaded.types, std::vector<std::string>{"line-fit"});
  const auto &type = predictor_registry().at("line-fit");
  ASSERT_EQ(type.parameters.size(), 1u);
  EXPECT_EQ(type.parameters[0].key, "samples");
  EXPECT_EQ(type.parameters[0].range.describe(), "[2, 1000]");
  // Loaded once: the second load is the first one, and registers nothing again.
  EXPECT_EQ(load_plugin(line_fit()).types, loaded.types);
  EXPECT_EQ(loaded_plugins().size(), 1u);
  Parameters p;
  p.set("sample", 3.0);
  EXPECT_EQ(
      message_of([&] {
        make_predictor({"line-fit", "", p}, 1);
      }),
      "predictor 'line-fit': unknown parameter 'sample' (did you mean 'samples'?); known: samples");
}

// The plugin's line through z = 2 t + 1 is that line: it predicts every time exactly.
TEST_F(Plugins, ThePluginsPredictorRunsFromTheProgramsRegistry) {
  load_plugin(line_fit());
  Parameters p;
  p.set("samples", 3.0);
  auto predictor = make_predictor({"line-fit", "", p}, 1);
  Eigen::VectorXd z(1);
  const Eigen::VectorXd *prediction = nullptr;
  for (int k = 0; k < 6; ++k) {
    z[0] = 2.0 * (0.5 * k) + 1.0;
    prediction = predictor->step(0.5 * k, z, true, 0.5 * (k + 1));
  }
  ASSERT_NE(prediction, nullptr);
  EXPECT_NEAR((*prediction)[0], 2.0 * 3.0 + 1.0, 1e-12);
  Forecast f;
  ASSERT_TRUE(predictor->forecast({4.0, 10.0}, f));
  EXPECT_NEAR(f.mean(0, 0), 9.0, 1e-12);
  EXPECT_NEAR(f.mean(0, 1), 21.0, 1e-12);
}

// `plugins:` in a scenario, relative to its file; straight level flight at
// 30 m/s is a line in each axis, so the line fit's errors are rounding only.
TEST_F(Plugins, AScenarioLoadsItsPluginsRelativeToItsFileAndRunsTheirTypes) {
  const auto dir = scratch("scenario");
  const auto relative = fs::relative(line_fit(), dir).string();
  std::ofstream(dir / "line.yaml") << "name: line\nplugins: [\"" << relative << "\"]\n" << kLine;
  const auto scenario = load_scenario(dir / "line.yaml");
  EXPECT_EQ(scenario.plugins, std::vector<std::string>{fs::canonical(line_fit()).string()});
  EXPECT_NE(save_scenario(scenario).find(scenario.plugins[0]), std::string::npos);
  const auto result = run_scenario(scenario);
  ASSERT_EQ(result.predictors.size(), 1u);
  for (const auto &h : result.predictors[0].horizons) {
    EXPECT_GT(h.against_truth.scored, 50);
    EXPECT_LT(h.against_truth.rmse_3d, 1e-6) << "horizon " << h.horizon;
  }
  fs::remove_all(dir);
}

TEST_F(Plugins, ASweepLoadsItsPluginsBeforeItsScenarios) {
  const auto dir = scratch("sweep");
  std::ofstream(dir / "line.yaml") << "name: line\n" << kLine;
  std::ofstream(dir / "sweep.yaml") << "experiment: sweep\nname: s\nplugins: [\"" << line_fit()
                                    << "\"]\nscenarios: [line.yaml]\n"
                                       "grid: {sigma: [0, 1]}\nseeds: [1]\n";
  const auto sweep = load_sweep(dir / "sweep.yaml");
  EXPECT_EQ(sweep.plugins, std::vector<std::string>{fs::canonical(line_fit()).string()});
  EXPECT_EQ(sweep.predictors.at(0).spec.type, "line-fit");
  fs::remove_all(dir);
}

TEST_F(Plugins, EachWayAPluginCanBeWrongIsRefusedNamingTheFileAndTheReason) {
  const auto refused = [](const std::string &path) {
    try {
      load_plugin(path);
    } catch (const PluginError &e) {
      return std::string(e.what());
    }
    return std::string("loaded");
  };
  const auto abi = plugin_path("abi_mismatch");
  EXPECT_EQ(refused(abi),
            fmt_message(abi, "built for plugin ABI version 2, this chaostrack loads version 1: "
                             "rebuild it against this chaostrack"));
  const auto other = plugin_path("not_a_plugin");
  EXPECT_EQ(refused(other),
            fmt_message(other, "not a chaostrack plugin: it exports no "
                               "chaostrack_plugin_abi_version (does its source end with "
                               "CHAOSTRACK_PLUGIN(...)?)"));
  const auto undefined = plugin_path("undefined_symbol");
  EXPECT_EQ(refused(undefined),
            fmt_message(undefined, "a symbol it needs is missing: "
                                   "chaostrack::predictor::a_function_no_chaostrack_has(int) "
                                   "(built against another chaostrack, or linked against a "
                                   "library this program lacks?)"));
  const auto taken = plugin_path("taken_name");
  EXPECT_EQ(refused(taken),
            fmt_message(taken, "its registration failed: predictor type 'persistence' is "
                               "registered twice"));
  const auto dir = scratch("wrong");
  const auto text = (dir / "text.so").string();
  std::ofstream(text) << "This is a text file that somebody named as if it were a library.\n";
  EXPECT_EQ(refused(text), fmt_message(text, "not a shared library (invalid ELF header)"));
  EXPECT_EQ(refused((dir / "none.so").string()),
            fmt_message((dir / "none.so").string(), "no such file"));
  EXPECT_EQ(refused(dir.string()), fmt_message(dir.string(), "not a file"));
  allow_plugins(false);
  EXPECT_EQ(refused(line_fit()), fmt_message(line_fit(), "plugins are switched off here"));
  allow_plugins(true);
  EXPECT_TRUE(loaded_plugins().empty()); // none of them counts as loaded
  fs::remove_all(dir);
}

TEST_F(Plugins, APluginThatCannotBeLoadedFailsAtItsEntryInTheScenario) {
  const auto dir = scratch("entry");
  std::ofstream(dir / "s.yaml") << "name: s\nplugins:\n  - missing.so\n" << kLine;
  EXPECT_EQ(message_of([&] { load_scenario(dir / "s.yaml"); }),
            (dir / "s.yaml").string() + ":3:5: plugin " + (dir / "missing.so").string() +
                ": no such file");
  fs::remove_all(dir);
}

} // namespace
