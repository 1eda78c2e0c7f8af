#include "chaostrack/predictor/identification/initial_population.hpp"

#include "chaostrack/predictor/parameters.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace chaostrack::predictor {

SearchBox::SearchBox(Eigen::VectorXd lo, Eigen::VectorXd hi)
    : lower(std::move(lo)), upper(std::move(hi)) {
  if (lower.size() != upper.size() || lower.size() < 1)
    throw std::invalid_argument(
        fmt::format("search box bounds have {} and {} entries", lower.size(), upper.size()));
  for (Eigen::Index d = 0; d < lower.size(); ++d)
    if (!std::isfinite(lower[d]) || !std::isfinite(upper[d]) || !(lower[d] < upper[d]))
      throw std::invalid_argument(
          fmt::format("search box dimension {}: bounds [{}, {}] must be finite with lower < upper",
                      d, lower[d], upper[d]));
}

SearchBox SearchBox::uniform(int dimension, double lo, double hi) {
  if (dimension < 1)
    throw std::invalid_argument(fmt::format("search dimension must be >= 1, got {}", dimension));
  return SearchBox(Eigen::VectorXd::Constant(dimension, lo),
                   Eigen::VectorXd::Constant(dimension, hi));
}

double tent_map(double t, double nu) { return t < nu ? t / nu : (1.0 - t) / (1.0 - nu); }

Eigen::MatrixXd tent_orbit(int count, int dimension, double nu, Rng &rng) {
  if (!(nu > 0 && nu < 1))
    throw std::invalid_argument(fmt::format("tent map nu must be in (0, 1), got {}", nu));
  std::uniform_real_distribution<double> unit(1e-6, 1 - 1e-6);
  Eigen::MatrixXd T(count, dimension);
  if (count < 1)
    return T;
  for (int d = 0; d < dimension; ++d)
    T(0, d) = unit(rng);
  constexpr double eps = 1e-12;
  // With nu = 0.5 the map only shifts bits out; a tiny perturbation of every
  // iterate keeps the orbit chaotic instead of sliding through dyadic values.
  std::uniform_real_distribution<double> jitter(-0x1p-30, 0x1p-30);
  const bool dyadic = nu == 0.5;
  for (int k = 1; k < count; ++k)
    for (int d = 0; d < dimension; ++d) {
      double t = tent_map(T(k - 1, d), nu);
      if (dyadic)
        t += jitter(rng);
      if (!(t > eps && t < 1 - eps) || t == T(k - 1, d))
        t = unit(rng); // the orbit collapsed or froze: restart this coordinate
      T(k, d) = t;
    }
  return T;
}

Eigen::MatrixXd random_population(int n, const SearchBox &box, Rng &rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::MatrixXd P(n, box.dimension());
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < box.dimension(); ++d)
      P(i, d) = box.lower[d] + (box.upper[d] - box.lower[d]) * unit(rng);
  return P;
}

namespace {
Eigen::MatrixXd to_box(const Eigen::MatrixXd &T, const SearchBox &box) { // Eq. 29
  return (T.array().rowwise() * box.range().transpose().array()).rowwise() +
         box.lower.transpose().array();
}
} // namespace

Eigen::MatrixXd chaotic_population(int n, const SearchBox &box, double nu, Rng &rng) {
  return to_box(tent_orbit(n, box.dimension(), nu, rng), box);
}

Eigen::MatrixXd sequence_population(int n, const SearchBox &box) {
  if (n < 1)
    throw std::invalid_argument(fmt::format("population must be >= 1, got {}", n));
  Eigen::MatrixXd P(n, box.dimension());
  long stride = 1;
  for (int d = 0; d < box.dimension(); ++d) {
    if (d > 0)
      do
        ++stride;
      while (std::gcd(stride, static_cast<long>(n)) != 1 && stride < 10L * n + 10);
    const long s = n == 1 ? 0 : stride % n;
    for (int i = 0; i < n; ++i) {
      const long segment = (i * s + d) % n;
      P(i, d) = box.lower[d] + (segment + 0.5) * (box.upper[d] - box.lower[d]) / n;
    }
  }
  return P;
}

Eigen::MatrixXd opposition(const Eigen::MatrixXd &population, const SearchBox &box) {
  return (-population).rowwise() + (box.upper + box.lower).transpose();
}

Eigen::MatrixXd sparsity_compensation(const Eigen::MatrixXd &candidates, const SearchBox &box,
                                      int Q, int M, int N, Rng &rng) {
  if (Q < 2 || M < 1 || M >= Q)
    throw std::invalid_argument(
        fmt::format("sparsity compensation needs Q >= 2 and 1 <= M < Q, got Q = {}, M = {}", Q, M));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int D = box.dimension();
  Eigen::MatrixXd SX(M, D);
  std::vector<int> count(Q);
  std::vector<double> sparsity(Q);
  std::vector<int> order(Q);
  for (int d = 0; d < D; ++d) {
    const double width = (box.upper[d] - box.lower[d]) / Q; // Eq. 31
    std::fill(count.begin(), count.end(), 0);
    for (Eigen::Index i = 0; i < candidates.rows(); ++i) {
      const int j =
          std::clamp(static_cast<int>((candidates(i, d) - box.lower[d]) / width), 0, Q - 1);
      ++count[j];
    }
    for (int j = 0; j < Q; ++j)
      sparsity[j] = 1.0 - unit(rng) * count[j] / static_cast<double>(N); // Eq. 33
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return sparsity[a] > sparsity[b]; });
    for (int i = 0; i < M; ++i) // Eq. 34, the midpoint of the interval
      SX(i, d) = box.lower[d] + (order[i] + 0.5) * width;
  }
  return SX;
}

void PaperInitOptions::validate(int population) const {
  if (intervals < 2)
    throw ParameterError("Q", fmt::format("paper init: Q must be >= 2, got {}", intervals));
  if (compensation < 1 || compensation >= intervals)
    throw ParameterError("M", fmt::format("paper init: M must satisfy 1 <= M < Q = {}, got {}",
                                          intervals, compensation));
  if (compensation < population % 2)
    throw ParameterError("M", "paper init: M must make up an odd population");
  if (!(tent_nu > 0 && tent_nu < 1))
    throw ParameterError("nu", fmt::format("paper init: nu must be in (0, 1), got {}", tent_nu));
}

Eigen::MatrixXd paper_population(int n, const SearchBox &box, const PaperInitOptions &o,
                                 const SwarmFitness &fitness, Rng &rng, Eigen::VectorXd &values,
                                 long &evaluations) {
  o.validate(n);
  const int half = n / 2, D = box.dimension();
  const Eigen::MatrixXd C1 = chaotic_population(half, box, o.tent_nu, rng); // Eqs. 26-29
  const Eigen::MatrixXd C2 = opposition(C1, box);                           // Eq. 30
  Eigen::MatrixXd C12(2 * half, D);
  C12 << C1, C2;
  const Eigen::MatrixXd C3 = sparsity_compensation(C12, box, o.intervals, o.compensation, n, rng);
  Eigen::MatrixXd C(C12.rows() + C3.rows(), D); // Eq. 36
  C << C12, C3;
  Eigen::VectorXd f(C.rows());
  fitness(C, f);
  evaluations += C.rows();
  std::vector<int> idx(C.rows());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return f[a] < f[b]; });
  Eigen::MatrixXd P(n, D);
  values.resize(n);
  for (int i = 0; i < n; ++i) {
    P.row(i) = C.row(idx[i]);
    values[i] = f[idx[i]];
  }
  return P;
}

} // namespace chaostrack::predictor
