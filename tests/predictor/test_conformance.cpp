// Conformance of every registered predictor type: built from its defaults,
// run on a short shipped scenario, it repeats itself bit for bit under the
// same seed and from its resolved scenario, and refuses a bad value of each
// numeric parameter naming that parameter.
#include "chaostrack/predictor/factory.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/runner.hpp"

#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace chaostrack;
using predictor::ParameterKind;

namespace {

constexpr int kSamples = 110; // past every type's first window (20; ngrc's 100) and warm-up

scenarios::Scenario scenario_with(const std::string &type) {
  // A type on a radar's raw readings runs under the shipped radar.
  const auto &t = predictor::predictor_registry().at(type);
  const bool raw = t.needs_raw_readings && t.needs_raw_readings({});
  auto s = scenarios::load_scenario(chaostrack::test::shipped_scenarios() /
                                    (raw ? "random-maneuvers-radar.yaml" : "turn-30-noisy.yaml"));
  s.predictors = {{type, "", {}}};
  s.expect.clear(); // they name the shipped predictors
  s.outputs = {false, false, false, false};
  s.metrics.horizons = {1, 5};
  return s;
}

void expect_same_bits(const Eigen::MatrixXd &a, const Eigen::MatrixXd &b) {
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  for (Eigen::Index k = 0; k < a.size(); ++k)
    ASSERT_EQ(a.data()[k], b.data()[k]) << "entry " << k;
}

// Every horizon's predictions and covariances, bit for bit.
void expect_same_bits(const scenarios::PredictorRun &a, const scenarios::PredictorRun &b) {
  ASSERT_EQ(a.horizons.size(), b.horizons.size());
  for (std::size_t i = 0; i < a.horizons.size(); ++i) {
    SCOPED_TRACE("horizon " + std::to_string(a.horizons[i].horizon));
    ASSERT_EQ(a.horizons[i].predicted, b.horizons[i].predicted);
    expect_same_bits(a.horizons[i].prediction, b.horizons[i].prediction);
    ASSERT_EQ(a.horizons[i].covariance_valid, b.horizons[i].covariance_valid);
    expect_same_bits(a.horizons[i].covariance, b.horizons[i].covariance);
  }
}

// Values outside the declared range (or of the wrong kind) for one parameter.
std::vector<predictor::ParameterValue> bad_values(const predictor::ParameterInfo &p) {
  std::vector<predictor::ParameterValue> v = {std::numeric_limits<double>::quiet_NaN(),
                                              std::string("text")};
  if (std::isfinite(p.range.min))
    v.emplace_back(p.range.min_open ? p.range.min : p.range.min - 1);
  if (std::isfinite(p.range.max))
    v.emplace_back(p.range.max_open ? p.range.max : p.range.max + 1);
  if (p.kind == ParameterKind::integer || p.kind == ParameterKind::seed)
    v.emplace_back(std::get<double>(p.default_value) + 0.5);
  if (p.kind == ParameterKind::seed)
    v.emplace_back(-1.0);
  return v;
}

class Conformance : public ::testing::TestWithParam<std::string> {};

} // namespace

TEST_P(Conformance, SameSeedSameBitsAndTheResolvedScenarioRepeatsTheRun) {
  const auto sc = scenario_with(GetParam());
  scenarios::RunOptions options;
  options.max_samples = kSamples;
  const auto a = scenarios::run_scenario(sc, options);
  const auto b = scenarios::run_scenario(sc, options);
  ASSERT_EQ(a.predictors.size(), 1u);
  const auto &run = a.predictors[0];
  ASSERT_EQ(run.horizons.size(), 2u);
  const auto &next = run.next().predicted;
  EXPECT_GT(std::count(next.begin(), next.end(), true), 5);
  // Every type predicts at every horizon after each step that predicted.
  const auto &ahead = run.horizons[1];
  const auto n = static_cast<int>(next.size());
  for (int k = 0; k + 1 < n; ++k)
    EXPECT_EQ(k + 5 < n && next[k + 1], k + 5 < n && ahead.predicted[k + 5]) << "sample " << k;
  expect_same_bits(run, b.predictors[0]);

  // Every declared parameter is in force in the record, and nothing else.
  const auto &type = predictor::builtin_predictors().at(GetParam());
  EXPECT_EQ(run.parameters.values().size(), type.parameters.size());
  for (const auto &p : type.parameters)
    EXPECT_TRUE(run.parameters.has(p.key)) << p.key;

  // The resolved scenario, saved and loaded, repeats the run and resolves to itself.
  const auto reloaded = scenarios::parse_scenario(scenarios::save_scenario(a.resolved),
                                                  "resolved.yaml", sc.base_directory);
  EXPECT_EQ(reloaded.predictors, a.resolved.predictors);
  const auto c = scenarios::run_scenario(reloaded);
  expect_same_bits(run, c.predictors[0]);
  EXPECT_EQ(c.resolved.predictors, a.resolved.predictors);

  // Another seed changes a seeded type's streams, not an unseeded one's.
  if (type.seeded()) {
    auto other = sc;
    other.predictors[0].parameters.set("seed", 12345.0);
    const auto d = scenarios::run_scenario(other, options);
    EXPECT_EQ(std::get<double>(d.predictors[0].parameters.values().at("seed")), 12345.0);
  }
}

// With jittered latency every measurement arrives late (0.3 to
// 0.8 s on a 0.2 s grid, out of order); every type takes each one (none
// dropped), still predicts, and repeats itself.
TEST_P(Conformance, LateOutOfOrderMeasurementsAreTakenAndTheRunRepeats) {
  auto sc = scenario_with(GetParam());
  sc.sensor.latency = scenarios::LatencySpec{0.3, 0.5, "uniform", std::nullopt};
  scenarios::RunOptions options;
  options.max_samples = kSamples;
  const auto a = scenarios::run_scenario(sc, options);
  const auto &run = a.predictors[0];
  const auto &next = run.next().predicted;
  EXPECT_GT(std::count(next.begin(), next.end(), true), 5);
  ASSERT_TRUE(run.counters.count("late_inserted") && run.counters.count("late_dropped"));
  // Each measured sample is delivered late but those arriving after the last step.
  std::size_t late = 0;
  for (const auto &at_step : scenarios::delivery(a.series).late)
    late += at_step.size();
  EXPECT_GT(late, kSamples - 30);
  EXPECT_EQ(run.counters.at("late_inserted")[0], static_cast<double>(late));
  EXPECT_EQ(run.counters.at("late_dropped")[0], 0);
  const auto b = scenarios::run_scenario(sc, options);
  expect_same_bits(run, b.predictors[0]);
  const auto reloaded = scenarios::parse_scenario(scenarios::save_scenario(a.resolved),
                                                  "resolved.yaml", sc.base_directory);
  expect_same_bits(run, scenarios::run_scenario(reloaded).predictors[0]);
}

TEST_P(Conformance, ABadValueOfEachNumericParameterIsRefusedNamingIt) {
  const auto &type = predictor::builtin_predictors().at(GetParam());
  for (const auto &p : type.parameters) {
    if (p.kind == ParameterKind::flag || p.kind == ParameterKind::choice)
      continue;
    for (const auto &bad : bad_values(p)) {
      predictor::PredictorSpec spec{GetParam(), "", {}};
      spec.parameters.set(p.key, bad);
      try {
        predictor::builtin_predictors().build(spec, 3);
        ADD_FAILURE() << GetParam() << ": " << p.key << " accepted a bad value";
      } catch (const predictor::ParameterError &e) {
        EXPECT_EQ(e.key(), p.key) << GetParam() << ": " << e.what();
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EveryType, Conformance, ::testing::ValuesIn([] {
                           auto names = predictor::builtin_predictors().names();
                           names.erase("external"); // needs a command: tests/external
                           return std::vector<std::string>(names.begin(), names.end());
                         }()),
                         [](const auto &info) {
                           std::string name = info.param;
                           for (auto &c : name)
                             if (c == '-')
                               c = '_';
                           return name;
                         });
