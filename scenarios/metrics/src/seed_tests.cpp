#include "chaostrack/metrics/seed_tests.hpp"

#include <boost/math/distributions/binomial.hpp>

#include <boost/math/distributions/normal.hpp>
#include <boost/math/statistics/t_test.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

namespace chaostrack::metrics {
namespace {

double pooled_ratio(const std::vector<double> &a, const std::vector<double> &b,
                    const std::vector<std::size_t> &pick) {
  double sa = 0, sb = 0;
  for (auto i : pick) {
    sa += a[i] * a[i];
    sb += b[i] * b[i];
  }
  return std::sqrt(sa / sb);
}

// Type 7 percentile of sorted values.
double percentile(const std::vector<double> &sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

// W+ and its two-sided p for the nonzero values of x.
void signed_rank(const std::vector<double> &x, SeedTest &t) {
  std::vector<double> d;
  for (double v : x)
    if (v != 0)
      d.push_back(v);
  const std::size_t n = d.size();
  if (n == 0) {
    t.wilcoxon_statistic = 0, t.wilcoxon_p_value = 1;
    return;
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t i, std::size_t j) { return std::abs(d[i]) < std::abs(d[j]); });
  std::vector<double> rank(n);
  bool ties = false;
  double tie_term = 0; // sum of t^3 - t over the groups of tied |d|
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j + 1 < n && std::abs(d[order[j + 1]]) == std::abs(d[order[i]]))
      ++j;
    const double mid = (static_cast<double>(i + j) + 2) / 2; // ranks i+1..j+1
    for (std::size_t k = i; k <= j; ++k)
      rank[order[k]] = mid;
    const double g = static_cast<double>(j - i + 1);
    ties = ties || g > 1;
    tie_term += g * g * g - g;
    i = j + 1;
  }
  double w = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (d[i] > 0)
      w += rank[i];
  t.wilcoxon_statistic = w;
  if (!ties && n <= 50) {
    t.wilcoxon_exact = true;
    t.wilcoxon_p_value = wilcoxon_exact_p(w, n);
    return;
  }
  t.wilcoxon_exact = false;
  const double nn = static_cast<double>(n);
  const double mean = nn * (nn + 1) / 4;
  const double var = nn * (nn + 1) * (2 * nn + 1) / 24 - tie_term / 48;
  if (!(var > 0)) {
    t.wilcoxon_p_value = 1;
    return;
  }
  const double z = std::max(0.0, std::abs(w - mean) - 0.5) / std::sqrt(var);
  t.wilcoxon_p_value = std::min(1.0, 2 * boost::math::cdf(boost::math::complement(
                                             boost::math::normal_distribution<double>(), z)));
}

} // namespace

double wilcoxon_exact_p(double w_plus, std::size_t n) {
  if (n < 1 || n > 50)
    throw std::invalid_argument(fmt::format("exact signed-rank p needs 1 <= n <= 50, got {}", n));
  // count[s]: subsets of the ranks 1..n summing to s (each sign pattern equally likely).
  const std::size_t top = n * (n + 1) / 2;
  std::vector<double> count(top + 1, 0.0);
  count[0] = 1;
  for (std::size_t r = 1; r <= n; ++r)
    for (std::size_t s = top; s >= r; --s)
      count[s] += count[s - r];
  const double total = std::ldexp(1.0, static_cast<int>(n));
  const auto w = static_cast<std::size_t>(std::llround(w_plus));
  double below = 0, above = 0;
  for (std::size_t s = 0; s <= top; ++s) {
    if (s <= w)
      below += count[s];
    if (s >= w)
      above += count[s];
  }
  return std::min(1.0, 2 * std::min(below, above) / total);
}

std::optional<SeedTest> seed_test(const std::vector<double> &a, const std::vector<double> &b,
                                  std::uint64_t bootstrap_seed, int resamples) {
  if (a.size() != b.size())
    throw std::invalid_argument(
        fmt::format("seed test: {} RMSEs of A against {} of B", a.size(), b.size()));
  if (resamples < 1)
    throw std::invalid_argument(fmt::format("seed test: resamples {} must be >= 1", resamples));
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!(std::isfinite(a[i]) && a[i] > 0 && std::isfinite(b[i]) && b[i] > 0))
      throw std::invalid_argument(fmt::format(
          "seed test: RMSEs must be finite and > 0, got {} and {} at seed {}", a[i], b[i], i + 1));
  const std::size_t n = a.size();
  if (n < 2)
    return std::nullopt;
  SeedTest t;
  t.seeds = n;
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i)
    x[i] = std::log(a[i] / b[i]);
  double mean = 0;
  for (double v : x)
    mean += v;
  mean /= static_cast<double>(n);
  double ss = 0;
  for (double v : x)
    ss += (v - mean) * (v - mean);
  const double variance = ss / static_cast<double>(n - 1);
  t.mean_log_ratio = mean;
  // The spread of the log ratios is the ratios' relative spread: below
  // kConstantTolerance it is rounding, not runs that differ.
  if (std::sqrt(variance) > kConstantTolerance) {
    const auto [stat, p] =
        boost::math::statistics::one_sample_t_test(mean, variance, static_cast<double>(n), 0.0);
    t.t_statistic = stat;
    t.t_p_value = p;
  } else { // every seed the same ratio: the seeds did not vary what differs
    t.identical = true;
  }
  t.holm_p_value = t.t_p_value;
  std::vector<std::size_t> all(n);
  std::iota(all.begin(), all.end(), 0);
  t.rmse_ratio = pooled_ratio(a, b, all);
  if (t.identical) { // no Wilcoxon p and no bootstrap of copies: the ratio, as it is
    t.wilcoxon_p_value = 1;
    t.ratio_lower = t.ratio_upper = t.rmse_ratio;
    return t;
  }
  signed_rank(x, t);
  std::mt19937_64 rng(bootstrap_seed);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  std::vector<double> ratios(static_cast<std::size_t>(resamples));
  std::vector<std::size_t> draw(n);
  for (auto &r : ratios) {
    for (auto &i : draw)
      i = pick(rng);
    r = pooled_ratio(a, b, draw);
  }
  std::sort(ratios.begin(), ratios.end());
  t.ratio_lower = percentile(ratios, 0.025);
  t.ratio_upper = percentile(ratios, 0.975);
  return t;
}

std::vector<double> holm_adjust(const std::vector<double> &p) {
  const std::size_t m = p.size();
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](auto i, auto j) { return p[i] < p[j]; });
  std::vector<double> out(m);
  double running = 0;
  for (std::size_t j = 0; j < m; ++j) {
    running = std::max(running, std::min(1.0, static_cast<double>(m - j) * p[order[j]]));
    out[order[j]] = running;
  }
  return out;
}

std::string seed_verdict(const SeedTest &t, double level) {
  if (t.seeds < kMinSeeds)
    return fmt::format("too few seeds to tell ({} < {})", t.seeds, kMinSeeds);
  if (t.identical)
    return "the same ratio in every run (the runs do not vary them): no test";
  if (t.holm_p_value < level)
    return t.mean_log_ratio < 0 ? "better" : "worse";
  return fmt::format("indistinguishable at {:g} %", 100 * level);
}

SignTest sign_test(const std::vector<double> &a, const std::vector<double> &b) {
  if (a.size() != b.size())
    throw std::invalid_argument(
        fmt::format("sign test: {} and {} values; pairs need as many", a.size(), b.size()));
  SignTest t;
  t.pairs = a.size();
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i]) || !std::isfinite(b[i]))
      throw std::invalid_argument(fmt::format("sign test: pair {} is not finite", i));
    t.lower += a[i] < b[i];
    t.higher += a[i] > b[i];
  }
  const std::size_t n = t.lower + t.higher;
  if (n == 0)
    return t;
  const boost::math::binomial half(static_cast<double>(n), 0.5);
  const double k = static_cast<double>(t.lower);
  const double below = boost::math::cdf(half, k);                               // P(X <= k)
  const double above = k > 0 ? boost::math::cdf(complement(half, k - 1)) : 1.0; // P(X >= k)
  t.p_value = std::min(1.0, 2 * std::min(below, above));
  return t;
}

std::string sign_verdict(const SignTest &t, double level) {
  if (t.pairs < kMinSeeds)
    return fmt::format("too few seeds to tell ({} < {})", t.pairs, kMinSeeds);
  const std::string counts =
      fmt::format("lower in {} of {} seeds, higher in {} (sign test p = {:.3g})", t.lower, t.pairs,
                  t.higher, t.p_value);
  if (t.p_value >= level)
    return fmt::format("cannot tell at {:g} %: {}", 100 * level, counts);
  return (t.lower > t.higher ? "better: " : "worse: ") + counts;
}

} // namespace chaostrack::metrics
