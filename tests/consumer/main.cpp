// A downstream project using an installed chaostrack: it registers a
// predictor of its own (an alpha-beta filter), loads a shipped scenario, runs
// it with the library's run loop beside the built-in CV Kalman filter, and
// writes the usual outputs. Exit 0 if its filter predicted every axis, beat
// persistence and the files are there.
#include <chaostrack/predictor/factory.hpp>
#include <chaostrack/render/run_render.hpp>
#include <chaostrack/scenarios/run/run_outputs.hpp>
#include <chaostrack/scenarios/run/runner.hpp>

#include "alpha_beta.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>

int main(int argc, char **argv) {
  namespace ct = chaostrack;
  if (argc != 3) {
    std::cerr << "usage: consumer SHIPPED_SCENARIOS_DIR OUT_DIR\n";
    return 2;
  }
  ct::predictor::register_predictor_type(
      "alpha-beta", {"alpha", "beta"},
      ct::predictor::ScalarFactory([](const ct::predictor::Parameters &p, int) {
        return std::make_unique<consumer::AlphaBeta>(p.number("alpha", 0.5), p.number("beta", 0.2));
      }),
      "alpha-beta filter per axis (the consumer's own)");
  auto scenario =
      ct::scenarios::load_scenario(std::filesystem::path(argv[1]) / "turn-30-noisy.yaml");
  scenario.predictors = {
      {"persistence", "", {}},
      {"alpha-beta", "", ct::predictor::Parameters({{"alpha", 0.5}, {"beta", 0.15}})},
      {"cv-kalman", "", {}}};
  ct::scenarios::RunOptions options;
  options.max_samples = 150;
  const auto result = ct::scenarios::run_scenario(scenario, options);
  const std::filesystem::path out = argv[2];
  ct::scenarios::write_run_outputs(scenario, result, nlohmann::json::array(), out);
  ct::render::write_run_plots(result, out);
  ct::scenarios::print_table(std::cout, result);
  const auto &mine = result.predictors[1].next().against_truth;
  const auto &persistence = result.predictors[0].next().against_truth;
  const bool ok = mine.scored > 100 && mine.rmse_3d < persistence.rmse_3d &&
                  std::filesystem::exists(out / "metrics.json") &&
                  std::filesystem::exists(out / "errors.png");
  std::printf("alpha-beta 3-D RMSE %.4g m, persistence %.4g m: %s\n", mine.rmse_3d,
              persistence.rmse_3d, ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
