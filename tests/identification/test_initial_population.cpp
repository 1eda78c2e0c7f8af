// Initial populations (paper Section 4): tent map, opposition, sparsity
// compensation, the sequence-based and the paper's strategies.
#include "chaostrack/predictor/identification/initial_population.hpp"

#include "eigen_test_helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

using namespace chaostrack::predictor;

namespace {

TEST(TentMap, IsEquation26) {
  EXPECT_DOUBLE_EQ(tent_map(0.2, 0.4), 0.5);
  EXPECT_DOUBLE_EQ(tent_map(0.7, 0.4), 0.5);
  EXPECT_DOUBLE_EQ(tent_map(0.4, 0.4), 1.0);
}

TEST(TentMap, OrbitsStaySpreadOverTenThousandIterations) {
  // nu = 0.5 collapses to 0 in binary floating point without the guard.
  for (double nu : {0.5, 0.499, 0.3}) {
    Rng rng(3);
    const Eigen::MatrixXd T = tent_orbit(10000, 4, nu, rng);
    for (int d = 0; d < 4; ++d) {
      std::vector<int> bins(10, 0);
      for (int k = 0; k < T.rows(); ++k) {
        ASSERT_GT(T(k, d), 0.0);
        ASSERT_LT(T(k, d), 1.0);
        ++bins[std::min(9, static_cast<int>(T(k, d) * 10))];
      }
      // The tent map's invariant density is uniform: each tenth holds ~10 %.
      for (int b : bins)
        EXPECT_GT(b, 700) << "nu " << nu << " dim " << d;
      // and the last thousand iterates are not stuck.
      std::set<double> last(T.col(d).data() + 9000, T.col(d).data() + 10000);
      EXPECT_GT(last.size(), 990u);
    }
  }
  Rng rng(1);
  EXPECT_THROW(tent_orbit(10, 2, 1.0, rng), std::invalid_argument);
}

TEST(Opposition, PointsStayInsideTheBox) {
  Eigen::VectorXd lo(3), hi(3);
  lo << -2, 0, 5;
  hi << 1, 10, 5.5;
  const SearchBox box(lo, hi);
  Rng rng(9);
  const Eigen::MatrixXd P = random_population(200, box, rng);
  const Eigen::MatrixXd R = opposition(P, box);
  for (int i = 0; i < P.rows(); ++i)
    for (int d = 0; d < 3; ++d) {
      EXPECT_GE(R(i, d), lo[d]);
      EXPECT_LE(R(i, d), hi[d]);
      EXPECT_NEAR(R(i, d) + P(i, d), lo[d] + hi[d], 1e-12);
    }
}

TEST(SparsityCompensation, PicksTheMidpointsOfTheEmptiestIntervals) {
  // Q = 10 intervals of [0, 10]; candidates fill every interval but 2, 5, 7.
  const SearchBox box = SearchBox::uniform(2, 0.0, 10.0);
  Eigen::MatrixXd C(7, 2);
  int row = 0;
  for (int j : {0, 1, 3, 4, 6, 8, 9}) {
    C(row, 0) = j + 0.3;
    C(row, 1) = 9.9 - j; // dimension 1: intervals 9, 8, 6, 5, 3, 1, 0 hold one each
    ++row;
  }
  Rng rng(4);
  const Eigen::MatrixXd SX = sparsity_compensation(C, box, 10, 3, 8, rng);
  ASSERT_EQ(SX.rows(), 3);
  std::set<double> d0(SX.col(0).data(), SX.col(0).data() + 3);
  std::set<double> d1(SX.col(1).data(), SX.col(1).data() + 3);
  EXPECT_EQ(d0, (std::set<double>{2.5, 5.5, 7.5}));
  EXPECT_EQ(d1, (std::set<double>{2.5, 4.5, 7.5}));
  EXPECT_THROW(sparsity_compensation(C, box, 10, 10, 8, rng), std::invalid_argument); // M < Q
}

TEST(SequencePopulation, EveryDimensionVisitsEverySegmentOnce) {
  const SearchBox box = SearchBox::uniform(19, -2.0, 2.0);
  const Eigen::MatrixXd P = sequence_population(100, box);
  EXPECT_EIGEN_NEAR(P, sequence_population(100, box), 0.0); // deterministic
  for (int d = 0; d < 19; ++d) {
    std::vector<double> v(P.col(d).data(), P.col(d).data() + 100);
    std::sort(v.begin(), v.end());
    for (int s = 0; s < 100; ++s)
      EXPECT_NEAR(v[s], -2.0 + (s + 0.5) * 0.04, 1e-12);
  }
  // Dimensions are not copies of each other.
  EXPECT_GT((P.col(0) - P.col(1)).norm(), 1.0);
}

TEST(PaperPopulation, KeepsTheBestNOfAllCandidates) {
  const SearchBox box = SearchBox::uniform(3, -1.0, 1.0);
  const auto sphere = [](const Eigen::MatrixXd &P, Eigen::VectorXd &f) {
    f = P.rowwise().squaredNorm();
  };
  Rng rng(12);
  Eigen::VectorXd values;
  long evaluations = 0;
  PaperInitOptions o;
  o.intervals = 29;
  o.compensation = 10;
  const Eigen::MatrixXd P = paper_population(20, box, o, sphere, rng, values, evaluations);
  ASSERT_EQ(P.rows(), 20);
  EXPECT_EQ(evaluations, 20 + 10); // N/2 + N/2 + M candidates
  for (int i = 0; i < 20; ++i) {
    EXPECT_NEAR(values[i], P.row(i).squaredNorm(), 1e-15);
    if (i > 0) {
      EXPECT_LE(values[i - 1], values[i]);
    }
    EXPECT_LE(P.row(i).cwiseAbs().maxCoeff(), 1.0);
  }
  o.compensation = 29;
  EXPECT_THROW(paper_population(20, box, o, sphere, rng, values, evaluations),
               std::invalid_argument);
}

} // namespace
