// GOSPA and OSPA on sets computed by hand, and against a brute-force
// assignment over every permutation on small random sets.
#include "chaostrack/metrics/gospa.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

using namespace chaostrack::metrics;

namespace {
Eigen::MatrixXd points(std::initializer_list<std::initializer_list<double>> rows) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()), 2);
  Eigen::Index i = 0;
  for (const auto &r : rows) {
    Eigen::Index j = 0;
    for (double v : r)
      m(i, j++) = v;
    ++i;
  }
  return m;
}
const Eigen::MatrixXd kNone(0, 2);
} // namespace

TEST(Gospa, AMissedTargetAndAFalseTrackEachCostCpOverAlpha) {
  const GospaParameters g{10, 2, 2};
  // One truth, no estimate: d^2 = c^2 / 2 = 50.
  const auto missed = gospa(points({{0, 0}}), kNone, g);
  EXPECT_DOUBLE_EQ(missed.distance, std::sqrt(50.0));
  EXPECT_DOUBLE_EQ(missed.missed, 50);
  EXPECT_EQ(missed.missed_count, 1u);
  EXPECT_EQ(missed.false_count, 0u);
  // No truth, one estimate: the same, as a false track.
  const auto false_track = gospa(kNone, points({{5, 5}}), g);
  EXPECT_DOUBLE_EQ(false_track.distance, std::sqrt(50.0));
  EXPECT_DOUBLE_EQ(false_track.false_, 50);
  // Two empty sets: 0.
  EXPECT_EQ(gospa(kNone, kNone, g).distance, 0);
}

TEST(Gospa, LocalisationIsTheAssignmentsAndAPairBeyondCIsAMissAndAFalseTrack) {
  const GospaParameters g{10, 2, 2};
  // Truths (0,0), (100,0); estimates (3,4) (5 m from the first) and (100,30)
  // (30 m from the second, beyond c): localisation 25, one miss, one false.
  const auto r = gospa(points({{0, 0}, {100, 0}}), points({{3, 4}, {100, 30}}), g);
  EXPECT_DOUBLE_EQ(r.localisation, 25);
  EXPECT_EQ(r.missed_count, 1u);
  EXPECT_EQ(r.false_count, 1u);
  EXPECT_DOUBLE_EQ(r.missed + r.false_, 100);
  EXPECT_DOUBLE_EQ(r.distance, std::sqrt(125.0));
  EXPECT_EQ(r.assigned, (std::vector<long>{0, -1}));
  // The assignment of least cost: truths (0,0), (4,0) against estimates
  // (6,0), (2,0): 2^2 + 2^2 = 8 each to its nearer one, against 6^2 + 2^2 =
  // 40 the other way round.
  const auto best = gospa(points({{0, 0}, {4, 0}}), points({{6, 0}, {2, 0}}), g);
  EXPECT_DOUBLE_EQ(best.localisation, 8);
  EXPECT_EQ(best.assigned, (std::vector<long>{1, 0}));
}

TEST(Gospa, MatchesABruteForceAssignmentOnSmallRandomSets) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> at(0, 60);
  std::uniform_int_distribution<int> size(0, 5);
  for (const double alpha : {1.0, 2.0})
    for (int trial = 0; trial < 200; ++trial) {
      const GospaParameters g{20, trial % 2 ? 1.0 : 2.0, alpha};
      Eigen::MatrixXd x(size(rng), 3), y(size(rng), 3);
      for (Eigen::Index i = 0; i < x.size(); ++i)
        x.data()[i] = at(rng);
      for (Eigen::Index i = 0; i < y.size(); ++i)
        y.data()[i] = at(rng);
      // Every injection of the smaller set into the larger one.
      const Eigen::MatrixXd &small = x.rows() <= y.rows() ? x : y,
                            &large = x.rows() <= y.rows() ? y : x;
      std::vector<int> perm(static_cast<std::size_t>(large.rows()));
      std::iota(perm.begin(), perm.end(), 0);
      double best = INFINITY;
      do {
        double s = 0;
        for (Eigen::Index i = 0; i < small.rows(); ++i)
          s += std::pow(std::min((small.row(i) - large.row(perm[i])).norm(), g.c), g.p);
        best = std::min(best, s);
      } while (std::next_permutation(perm.begin(), perm.end()));
      const double want = std::pow(best + std::pow(g.c, g.p) / alpha *
                                              static_cast<double>(large.rows() - small.rows()),
                                   1 / g.p);
      const auto got = gospa(x, y, g);
      EXPECT_NEAR(got.distance, want, 1e-9 * (1 + want)) << "trial " << trial;
      if (alpha == 2) {
        EXPECT_NEAR(got.localisation + got.missed + got.false_, std::pow(want, g.p),
                    1e-9 * (1 + std::pow(want, g.p)));
      }
    }
}

TEST(Gospa, OspaIsNormalisedByTheLargerSetAndBadParametersAreRefused) {
  // OSPA of {(0,0)} against {(3,4), (50,0)}, c 10, p 1: (5 + 10) / 2.
  EXPECT_DOUBLE_EQ(ospa(points({{0, 0}}), points({{3, 4}, {50, 0}}), 10, 1), 7.5);
  EXPECT_EQ(ospa(kNone, kNone, 10, 1), 0);
  EXPECT_DOUBLE_EQ(ospa(points({{0, 0}}), kNone, 10, 2), 10);
  EXPECT_THROW(gospa(kNone, kNone, {0, 2, 2}), std::invalid_argument);
  EXPECT_THROW(gospa(kNone, kNone, {10, 0.5, 2}), std::invalid_argument);
  EXPECT_THROW(gospa(kNone, kNone, {10, 2, 3}), std::invalid_argument);
  EXPECT_THROW(gospa(points({{0, 0}}), Eigen::MatrixXd::Zero(1, 3), {}), std::invalid_argument);
  EXPECT_THROW(gospa(points({{NAN, 0}}), kNone, {}), std::invalid_argument);
}
