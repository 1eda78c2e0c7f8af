#pragma once
// The metrics room: scores any predictor's one-step predictions against a
// reference; it knows nothing of predictors (target chaostrack::metrics).
// The Diebold-Mariano test (Diebold and Mariano 1995) of equal accuracy of
// two predictors: the loss differential d_t = L(e_A,t) - L(e_B,t) (here
// squared 3-D errors) has mean 0 under the null; DM = mean(d) / sqrt(V / T)
// with V the Newey-West (1987) long-run variance, gamma_0 + 2 sum_{k<=L}
// (1 - k / (L + 1)) gamma_k (Bartlett weights, never negative), is
// asymptotically standard normal. Several independent segments (the runs of
// an experiment) pool their autocovariances, with lags taken within a
// segment only. In samples of the size of one run the normal over-rejects:
// the statistic is corrected by Harvey, Leybourne and Newbold (1997),
// DM* = DM sqrt((T + 1 - 2h + h (h - 1) / T) / T) for h-step forecasts, and
// p is two-sided from Student's t with T - 1 degrees of freedom.
#include "chaostrack/metrics/seed_tests.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace chaostrack::metrics {

struct DieboldMariano {
  double mean_differential = 0; // mean of d: > 0 where A's loss is the larger
  double statistic = 0;         // DM*, corrected (HLN); > 0 where A's loss is the larger
  double uncorrected = 0;       // DM
  double p_value = 1;
  std::size_t samples = 0; // T, over the distinct segments
  int lags = 0;            // Newey-West truncation L
  std::size_t copies = 0;  // segments left out as copies of an earlier one
};

// L = max(h - 1, floor(4 (T / 100)^(2/9))): an h-step forecast error is
// MA(h - 1) under the null (Diebold and Mariano), and Newey and West's rule
// of thumb for T samples otherwise.
int newey_west_lags(std::size_t samples, int horizon);

// A segment equal to an earlier one within kConstantTolerance (relative to
// the largest |d|) is a copy, not a replication: left out and counted, so
// that 50 copies of one run test as one. nullopt for fewer than 2
// differentials or a variance that rounding explains (a standard deviation
// below kConstantTolerance times the mean |d|: constant losses). Throws std::invalid_argument for
// negative lags, a horizon < 1 or a non-finite value.
std::optional<DieboldMariano> diebold_mariano(const std::vector<std::vector<double>> &segments,
                                              int lags, int horizon = 1);

// "p = 0.0031", or "p < 1e-16" below what a double's erfc tells apart from 0.
std::string p_value_text(double p);

} // namespace chaostrack::metrics
