// The particle swarm identifier (Eqs. 19-20).
#include "chaostrack/predictor/identification/identification.hpp"
#include "chaostrack/predictor/identification/initial_population.hpp"
#include "chaostrack/predictor/identification/particle_swarm.hpp"
#include "chaostrack/predictor/identification/volterra.hpp"

#include "eigen_test_helpers.hpp"
#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace chaostrack::predictor;

namespace {

using Small = chaostrack::test::SmallVolterraModel;
Small small_model() { return chaostrack::test::small_volterra_model(2); }

PsoOptions convergent(InitialPopulation init) {
  PsoOptions o;
  o.init = init;
  o.population = 40;
  o.iterations = 400;
  o.inertia = 0.7298; // Clerc's constriction, so the test can demand convergence
  o.c1 = o.c2 = 1.49618;
  return o;
}

class EveryInit : public ::testing::TestWithParam<InitialPopulation> {};

TEST_P(EveryInit, BestSoFarNeverIncreasesAndASmallModelIsRecovered) {
  const Small m = small_model();
  ParticleSwarm pso(convergent(GetParam()));
  std::vector<double> best;
  pso.set_observer([&](int iteration, double f, const Eigen::MatrixXd &x) {
    EXPECT_EQ(iteration, static_cast<int>(best.size()));
    EXPECT_EQ(x.rows(), 40);
    best.push_back(f);
  });
  const auto r = pso.identify({m.X, m.y});
  ASSERT_EQ(best.size(), 401u);
  for (std::size_t i = 1; i < best.size(); ++i)
    EXPECT_LE(best[i], best[i - 1]) << "iteration " << i;
  EXPECT_EIGEN_NEAR(r.kernels, m.h, 1e-3);
  EXPECT_NEAR(r.fitness, best.back(), 1e-9);
  EXPECT_GE(r.evaluations, 40L * 401);
}

TEST_P(EveryInit, SameSeedSameResultOtherSeedOtherResult) {
  const Small m = small_model();
  auto o = convergent(GetParam());
  o.iterations = 50;
  const auto a = ParticleSwarm(o).identify({m.X, m.y});
  const auto b = ParticleSwarm(o).identify({m.X, m.y});
  EXPECT_TRUE((a.kernels.array() == b.kernels.array()).all());
  EXPECT_EQ(a.fitness, b.fitness);
  o.seed = 77;
  const auto c = ParticleSwarm(o).identify({m.X, m.y});
  EXPECT_FALSE((a.kernels.array() == c.kernels.array()).all());
}

INSTANTIATE_TEST_SUITE_P(Inits, EveryInit,
                         ::testing::Values(InitialPopulation::random, InitialPopulation::chaotic,
                                           InitialPopulation::sequence, InitialPopulation::paper),
                         [](const auto &info) { return to_string(info.param); });

// Eqs. 19-20 written out on a tiny problem (4 particles, 3 iterations, the
// deterministic sequence start): velocity w v + c1 r1 (pbest - x) + c2 r2
// (gbest - x) with r1 then r2 from the seeded generator, clamped to
// velocity_clamp (upper - lower); a step through a wall stops on it at rest.
TEST(ParticleSwarm, EveryIterationMatchesAStepByStepRecomputation) {
  const Small m = small_model();
  PsoOptions o;
  o.init = InitialPopulation::sequence;
  o.population = 4;
  o.iterations = 3;
  o.inertia = 0.6;
  o.c1 = 1.7;
  o.c2 = 1.3;
  o.lower = -1.0;
  o.upper = 1.0;
  o.velocity_clamp = 0.3;
  o.seed = 21;
  std::vector<Eigen::MatrixXd> seen;
  ParticleSwarm pso(o);
  pso.set_observer([&](int, double, const Eigen::MatrixXd &x) { seen.push_back(x); });
  const IdentificationProblem problem{m.X, m.y};
  pso.identify(problem);
  ASSERT_EQ(seen.size(), 4u);

  const QuadraticFitness q(problem);
  const int N = 4, D = static_cast<int>(m.X.cols());
  Eigen::MatrixXd x = sequence_population(N, SearchBox::uniform(D, -1, 1));
  Eigen::MatrixXd v = Eigen::MatrixXd::Zero(N, D), pbest = x;
  Eigen::VectorXd f(N), pf(N);
  q.evaluate(x, pf);
  Eigen::Index g = 0;
  pf.minCoeff(&g);
  Eigen::RowVectorXd gbest = x.row(g);
  double gf = pf[g];
  EXPECT_EIGEN_NEAR(seen[0], x, 0.0);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double vmax = 0.3 * 2.0;
  int walls = 0;
  for (int t = 1; t <= 3; ++t) {
    for (int i = 0; i < N; ++i)
      for (int d = 0; d < D; ++d) {
        const double r1 = unit(rng), r2 = unit(rng);
        double vel =
            0.6 * v(i, d) + 1.7 * r1 * (pbest(i, d) - x(i, d)) + 1.3 * r2 * (gbest[d] - x(i, d));
        vel = std::min(std::max(vel, -vmax), vmax);
        double pos = x(i, d) + vel;
        if (pos < -1 || pos > 1) {
          pos = pos < -1 ? -1.0 : 1.0;
          vel = 0;
          ++walls;
        }
        v(i, d) = vel;
        x(i, d) = pos;
      }
    q.evaluate(x, f);
    for (int i = 0; i < N; ++i)
      if (f[i] < pf[i]) {
        pf[i] = f[i];
        pbest.row(i) = x.row(i);
        if (f[i] < gf) {
          gf = f[i];
          gbest = x.row(i);
        }
      }
    SCOPED_TRACE("iteration " + std::to_string(t));
    EXPECT_EIGEN_NEAR(seen[static_cast<std::size_t>(t)], x, 1e-15);
  }
  RecordProperty("walls", walls);
}

TEST(ParticleSwarm, WarmStartAtTheOptimumStaysThere) {
  const Small m = small_model();
  auto o = convergent(InitialPopulation::paper);
  o.iterations = 20;
  ParticleSwarm pso(o);
  const auto r = pso.identify({m.X, m.y, nullptr, &m.h});
  EXPECT_EIGEN_NEAR(r.kernels, m.h, 0.0); // particle 0 is the optimum, fitness 0
  EXPECT_EQ(r.evaluations, 40L * 21);
}

TEST(ParticleSwarm, StaysInsideTheSearchBox) {
  const Small m = small_model();
  auto o = convergent(InitialPopulation::random);
  o.lower = -0.5;
  o.upper = 0.5;
  ParticleSwarm pso(o);
  pso.set_observer([&](int, double, const Eigen::MatrixXd &x) {
    EXPECT_LE(x.maxCoeff(), 0.5);
    EXPECT_GE(x.minCoeff(), -0.5);
  });
  const auto r = pso.identify({m.X, m.y});
  EXPECT_NEAR(r.kernels[0], 0.5, 1e-6); // the true 0.8 lies outside: pinned to the wall
}

TEST(ParticleSwarm, BadParametersThrowNamingTheValue) {
  const auto message = [](auto mutate) {
    PsoOptions o;
    mutate(o);
    try {
      ParticleSwarm pso(o);
    } catch (const std::invalid_argument &e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message([](PsoOptions &o) { o.population = 1; }),
            "parameter 'population' must be in [2, 10000], got 1");
  EXPECT_EQ(message([](PsoOptions &o) { o.lower = 3; }),
            "PSO: search bounds inverted: lower 3 >= upper 2");
  EXPECT_NE(message([](PsoOptions &o) { o.inertia = std::nan(""); }).find("finite"),
            std::string::npos);
  EXPECT_NE(message([](PsoOptions &o) { o.velocity_clamp = 0; }).find("velocity_clamp"),
            std::string::npos);
  EXPECT_NE(message([](PsoOptions &o) { o.paper.compensation = 40; }).find("M must satisfy"),
            std::string::npos);
  const Small m = small_model();
  Eigen::VectorXd y = m.y;
  y[0] = std::nan("");
  ParticleSwarm pso;
  EXPECT_THROW(pso.identify({m.X, y}), std::invalid_argument);
}

} // namespace
