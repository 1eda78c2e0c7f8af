#pragma once
// The metrics room: scores any predictor's one-step predictions against a
// reference; it knows nothing of predictors (target chaostrack::metrics).
// Tests across seeds. The replications of a sweep or an experiment are its
// independent runs (seeds), not the samples of one run, whose errors are
// correlated in time: each seed gives one RMSE per predictor, and A is
// compared with B on the pairs (rmse_A,s, rmse_B,s) by
// - the paired t test of the log ratios log(rmse_A,s / rmse_B,s), n - 1
//   degrees of freedom (Student; Boost.Math's one-sample t test);
// - the Wilcoxon (1945) signed-rank test of the same log ratios: exact for
//   up to 50 pairs without ties, else the normal approximation with the tie
//   and continuity corrections (Hollander and Wolfe 1999, section 3.1);
// - a percentile bootstrap interval (Efron and Tibshirani 1993, ch. 13) of
//   the pooled RMSE ratio sqrt(sum rmse_A^2 / sum rmse_B^2), seeds resampled;
// and a table of them is corrected for its many tests by Holm (1979).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace chaostrack::metrics {

// Below this many seeds a verdict says "too few seeds to tell".
constexpr std::size_t kMinSeeds = 5;

// Runs whose ratios spread by less than this, relative to the ratio (the
// standard deviation of the log ratios), are copies up to rounding: 50
// copies of one ratio spread by about 1e-15 from the mean's rounding alone,
// while runs that differ by 1e-9 relative spread by about that.
constexpr double kConstantTolerance = 1e-12;

struct SeedTest {
  std::size_t seeds = 0;
  double rmse_ratio = 1;                   // the pooled ratio: > 1 where A's errors are larger
  double mean_log_ratio = 0;               // mean of log(rmse_A / rmse_B) over the seeds
  double ratio_lower = 1, ratio_upper = 1; // 95 % percentile bootstrap interval of rmse_ratio
  double t_statistic = 0, t_p_value = 1;   // paired t on the log ratios, two-sided
  double wilcoxon_statistic = 0;           // W+, the sum of the ranks of positive log ratios
  double wilcoxon_p_value = 1;             // two-sided
  bool wilcoxon_exact = true;
  double holm_p_value = 1; // t_p_value, Holm-adjusted over its table (holm_adjust)
  // Every seed gave the same ratio up to kConstantTolerance (two
  // deterministic predictors on runs that vary only the predictors' seeds):
  // no test. t and Wilcoxon p are 1, the interval is the ratio itself.
  bool identical = false;
};

// A against B, seed by seed (a[i] and b[i] of the same seed). nullopt for
// fewer than 2 pairs. Throws std::invalid_argument for sizes that differ or a
// value that is not finite and positive. The bootstrap draws `resamples`
// sets from a generator seeded with `bootstrap_seed`: same seed, same bits.
std::optional<SeedTest> seed_test(const std::vector<double> &rmse_a,
                                  const std::vector<double> &rmse_b,
                                  std::uint64_t bootstrap_seed = 1, int resamples = 2000);

// Holm's step-down adjustment: p_(i) -> max_{j <= i} min(1, (m - j + 1) p_(j)).
std::vector<double> holm_adjust(const std::vector<double> &p_values);

// The exact two-sided p of the signed-rank statistic W+ for n pairs without
// ties or zeros: 2 min(P(W+ <= w), P(W+ >= w)), at most 1. Needs 1 <= n <= 50.
double wilcoxon_exact_p(double w_plus, std::size_t n);

// In words, from the Holm-adjusted t p at `level`: "better" (A's errors
// smaller), "worse", "indistinguishable at 5 %"; with fewer than kMinSeeds
// seeds "too few seeds to tell (3 < 5)"; with identical ratios "every run
// gave the same ratio (...): no test".
std::string seed_verdict(const SeedTest &test, double level = 0.05);

// The exact two-sided sign test of paired values a[i] against b[i] (Conover,
// "Practical Nonparametric Statistics", 3rd ed., 1999, Sec. 3.4): of the
// pairs that differ, `lower` have a[i] < b[i]; under no difference each is
// lower with probability 1/2, p = 2 min(P(X <= lower), P(X >= lower)), X ~
// binomial(n, 1/2), at most 1. It needs no sign or scale of the values, so
// it tests any objective, a log score among them. Throws
// std::invalid_argument for sizes that differ or a value that is not finite.
struct SignTest {
  std::size_t pairs = 0, lower = 0, higher = 0; // ties: pairs - lower - higher
  double p_value = 1;
};
SignTest sign_test(const std::vector<double> &a, const std::vector<double> &b);
// In words, for an objective that is lower when better: "better: lower in k
// of n seeds (sign test p = ...)", "worse: ...", "cannot tell at 5 %: ..."; "too
// few seeds to tell (3 < 5)" with fewer than kMinSeeds pairs.
std::string sign_verdict(const SignTest &test, double level = 0.05);

} // namespace chaostrack::metrics
