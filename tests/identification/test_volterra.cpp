// The Volterra feature map (Eqs. 3, 4, 14, 37).
#include "chaostrack/predictor/identification/volterra.hpp"

#include "eigen_test_helpers.hpp"

#include <gtest/gtest.h>

using namespace chaostrack::predictor;

namespace {

long binomial(int n, int k) {
  long r = 1;
  for (int i = 1; i <= k; ++i)
    r = r * (n - k + i) / i;
  return r;
}

TEST(Volterra, KernelCountIsTheSumOfBinomials) {
  for (int m = 1; m <= 5; ++m)
    for (int p = 1; p <= 4; ++p) {
      long d = 0;
      for (int k = 1; k <= p; ++k)
        d += binomial(k + m - 1, k);
      EXPECT_EQ(VolterraStructure(m, 1, p).kernel_count(), d) << "m " << m << " p " << p;
      EXPECT_EQ(VolterraStructure(m, 2, p, true).kernel_count(), d + 1);
    }
}

TEST(Volterra, TheClosedFormCountIsTheEnumeratedOne) {
  for (int m = 1; m <= 12; ++m)
    for (int p = 1; p <= 5; ++p)
      for (bool constant : {false, true})
        EXPECT_EQ(VolterraStructure::count_kernels(m, p, constant),
                  VolterraStructure(m, 1, p, constant).kernel_count())
            << "m " << m << " p " << p;
  // Beyond the limit the count is not enumerated: C(70, 6) - 1 kernels.
  EXPECT_EQ(VolterraStructure::count_kernels(64, 6, false), 131115984.0);
  try {
    VolterraStructure(64, 1, 6);
    FAIL();
  } catch (const std::invalid_argument &e) {
    EXPECT_STREQ(e.what(),
                 "Volterra order 6 with memory 64 has 131115984 kernels, more than 10000");
  }
}

TEST(Volterra, KernelNamesFollowTable1) {
  const std::vector<std::string> table1 = {
      "h1(0)",     "h1(1)",     "h1(2)",     "h2(0,0)",   "h2(0,1)",   "h2(0,2)",   "h2(1,1)",
      "h2(1,2)",   "h2(2,2)",   "h3(0,0,0)", "h3(0,0,1)", "h3(0,0,2)", "h3(0,1,1)", "h3(0,1,2)",
      "h3(0,2,2)", "h3(1,1,1)", "h3(1,1,2)", "h3(1,2,2)", "h3(2,2,2)"};
  EXPECT_EQ(VolterraStructure(3, 1, 3).kernel_names(), table1);
  EXPECT_EQ(VolterraStructure(2, 1, 1, true).kernel_names(),
            (std::vector<std::string>{"h0", "h1(0)", "h1(1)"}));
}

TEST(Volterra, FeaturesAreTheMonomialsOfTheDelayedSamples) {
  // m = 2, tau = 2, p = 2 at n = 4: a = x(4), b = x(2): [1, a, b, a^2, a b, b^2].
  Eigen::VectorXd x(6);
  x << 0.5, -1.0, 3.0, 7.0, 2.0, 9.0;
  const VolterraStructure s(2, 2, 2, true);
  EXPECT_EQ(s.span(), 2);
  Eigen::RowVectorXd expected(6);
  expected << 1, 2, 3, 4, 6, 9;
  const Eigen::MatrixXd X = s.feature_matrix(x, 4, 5);
  EXPECT_EIGEN_NEAR(X.row(0), expected, 0.0);
  Eigen::RowVectorXd next(6); // n = 5: a = 9, b = 7
  next << 1, 9, 7, 81, 63, 49;
  EXPECT_EIGEN_NEAR(X.row(1), next, 0.0);
  // Cubic: h3(0,1,1) = a b^2.
  const VolterraStructure cubic(2, 1, 3);
  Eigen::MatrixXd C = cubic.feature_matrix(x, 4, 4); // a = 2, b = 7
  EXPECT_EQ(C(0, 2 + 3 + 2), 2.0 * 7 * 7);
}

TEST(Volterra, BadStructureThrowsNamingTheValue) {
  for (auto [m, tau, p] : {std::tuple{0, 1, 1}, std::tuple{1, 0, 1}, std::tuple{1, 1, 0}}) {
    try {
      VolterraStructure(m, tau, p);
      FAIL();
    } catch (const std::invalid_argument &e) {
      EXPECT_NE(std::string(e.what()).find("got 0"), std::string::npos) << e.what();
    }
  }
  const VolterraStructure s(3, 2, 2);
  Eigen::VectorXd x = Eigen::VectorXd::Ones(10);
  EXPECT_THROW(s.feature_matrix(x, 3, 9), std::invalid_argument); // needs n >= 4
  EXPECT_THROW(s.feature_matrix(x, 4, 10), std::invalid_argument);
}

} // namespace
