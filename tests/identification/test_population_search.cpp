// Experiment 2's other identifiers: IPSO, the real-coded GA and BAS, on the
// shared population-search settings.
#include "chaostrack/predictor/identification/beetle_antennae_search.hpp"
#include "chaostrack/predictor/identification/genetic_algorithm.hpp"
#include "chaostrack/predictor/identification/improved_particle_swarm.hpp"
#include "chaostrack/predictor/identification/volterra.hpp"

#include "eigen_test_helpers.hpp"
#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>

using namespace chaostrack::predictor;

namespace {

using Small = chaostrack::test::SmallVolterraModel;
Small small_model() { return chaostrack::test::small_volterra_model(7); }

SearchOptions budget(int iterations, std::uint64_t seed = 3) {
  SearchOptions s;
  s.population = 40;
  s.iterations = iterations;
  s.seed = seed;
  return s;
}

std::unique_ptr<Identifier> make(const std::string &which, SearchOptions s) {
  if (which == "ipso") {
    IpsoOptions o;
    o.search = s;
    o.inertia = 0.7298; // a convergent setting, so the test can demand accuracy
    o.lambda1 = o.lambda2 = o.lambda3 = 1.0;
    return std::make_unique<ImprovedParticleSwarm>(o);
  }
  if (which == "ga") {
    GaOptions o;
    o.search = s;
    o.mutation = 0.05;
    return std::make_unique<GeneticAlgorithm>(o);
  }
  BasOptions o;
  o.search = s;
  o.delta = 0.5;
  return std::make_unique<BeetleAntennaeSearch>(o);
}

class EverySearch : public ::testing::TestWithParam<std::string> {};

TEST_P(EverySearch, RecoversASmallModel) {
  const Small m = small_model();
  const auto r = make(GetParam(), budget(GetParam() == "ga" ? 1500 : 600))->identify({m.X, m.y});
  // Tolerances per algorithm: what each reaches on this budget, with margin.
  const double tol = GetParam() == "ga" ? 1e-4 : 1e-7;
  EXPECT_EIGEN_NEAR(r.kernels, m.h, tol);
  EXPECT_NEAR(r.fitness, fitness({m.X, m.y}, r.kernels), 1e-15);
  EXPECT_GT(r.evaluations, 0);
}

TEST_P(EverySearch, NeverWorseThanItsWarmStart) {
  const Small m = small_model();
  Eigen::VectorXd warm = m.h + Eigen::VectorXd::Constant(5, 0.1);
  const double start = fitness({m.X, m.y}, warm);
  const auto r = make(GetParam(), budget(20))->identify({m.X, m.y, nullptr, &warm});
  EXPECT_LE(r.fitness, start);
}

TEST_P(EverySearch, StopsEarlyOnceStalled) {
  const Small m = small_model();
  SearchOptions s = budget(500);
  s.stall_iterations = 5;
  s.stall_tolerance = 1e-6;
  s.warm_start_spread = 0.0; // every individual at the optimum: nothing to improve
  const Eigen::VectorXd warm = m.h;
  const auto r = make(GetParam(), s)->identify({m.X, m.y, nullptr, &warm});
  EXPECT_LT(r.evaluations, 20L * 3 * s.population);
  EXPECT_EIGEN_NEAR(r.kernels, m.h, 1e-12);
}

TEST_P(EverySearch, SameSeedSameBitsOtherSeedOtherResult) {
  const Small m = small_model();
  const auto a = make(GetParam(), budget(30, 11))->identify({m.X, m.y});
  const auto b = make(GetParam(), budget(30, 11))->identify({m.X, m.y});
  const auto c = make(GetParam(), budget(30, 12))->identify({m.X, m.y});
  EXPECT_EQ(a.kernels, b.kernels);
  EXPECT_NE(a.kernels, c.kernels);
}

INSTANTIATE_TEST_SUITE_P(Experiment2, EverySearch, ::testing::Values("ipso", "ga", "bas"));

using chaostrack::test::message_of;

TEST(PopulationSearch, BadParametersThrowNamingTheValue) {
  IpsoOptions i;
  i.neighbourhood = 0;
  EXPECT_EQ(message_of([&] { ImprovedParticleSwarm{i}; }),
            "IPSO: neighbourhood S must be in [1, population 100], got 0");
  i = {};
  i.search.lower = 1;
  i.search.upper = -1;
  EXPECT_EQ(message_of([&] { ImprovedParticleSwarm{i}; }),
            "IPSO: search bounds must be finite with lower < upper, got [1, -1]");
  GaOptions g;
  g.crossover = 1.5;
  EXPECT_EQ(message_of([&] { GeneticAlgorithm{g}; }),
            "GA: p_c 1.5 and p_m 0.01 must be probabilities in [0, 1]");
  g = {};
  g.search.population = 1;
  EXPECT_EQ(message_of([&] { GeneticAlgorithm{g}; }), "GA: population must be >= 2, got 1");
  BasOptions b;
  b.eta = 1.5;
  EXPECT_EQ(message_of([&] { BeetleAntennaeSearch{b}; }), "BAS: eta must be in (0, 1], got 1.5");
  b = {};
  b.delta = -2;
  EXPECT_EQ(message_of([&] { BeetleAntennaeSearch{b}; }), "BAS: delta must be > 0, got -2");
}

// BAS's step rule by hand on f(h) = (h - 1)^2 in one dimension, one beetle:
// whatever the direction b = +-1, the beetle steps delta towards 1.
TEST(BeetleAntennaeSearch, StepsTowardsTheLowerAntenna) {
  const Eigen::MatrixXd X = Eigen::MatrixXd::Ones(1, 1);
  const Eigen::VectorXd y = Eigen::VectorXd::Ones(1);
  BasOptions o;
  o.search.population = 2;
  o.search.iterations = 1;
  o.search.lower = -10;
  o.search.upper = 10;
  o.delta = 0.5;
  const Eigen::VectorXd warm = Eigen::VectorXd::Constant(1, 3.0);
  o.search.warm_start_spread = 0.0;
  const auto r = BeetleAntennaeSearch(o).identify({X, y, nullptr, &warm});
  // Antennae at 3 +- 0.25 (f = 5.0625 and 3.0625); step to 2.5 (f = 2.25).
  EXPECT_DOUBLE_EQ(r.kernels[0], 2.5);
  EXPECT_DOUBLE_EQ(r.fitness, 2.25);
}

} // namespace
