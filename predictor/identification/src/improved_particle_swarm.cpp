#include "chaostrack/predictor/identification/improved_particle_swarm.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {

void IpsoOptions::validate() const {
  search.validate("IPSO");
  if (neighbourhood < 1 || neighbourhood > search.population)
    throw std::invalid_argument(
        fmt::format("IPSO: neighbourhood S must be in [1, population {}], got {}",
                    search.population, neighbourhood));
  for (double v : {inertia, lambda1, lambda2, lambda3})
    if (!(v >= 0) || !std::isfinite(v))
      throw std::invalid_argument(
          fmt::format("IPSO: w and lambda must be finite and >= 0, got {}", v));
  if (!(velocity_clamp > 0) || !std::isfinite(velocity_clamp))
    throw std::invalid_argument(
        fmt::format("IPSO: velocity clamp must be > 0, got {}", velocity_clamp));
}

ImprovedParticleSwarm::ImprovedParticleSwarm(IpsoOptions options)
    : o_(options), rng_(options.search.seed) {
  o_.validate();
}

void ImprovedParticleSwarm::identify_into(const IdentificationProblem &problem,
                                          IdentificationResult &out) {
  const SearchOptions &s = o_.search;
  const int N = s.population, D = static_cast<int>(problem.features.cols());
  long evaluations = start_search(s, problem, rng_, fitness_, x_, f_);
  v_.setZero(N, D);
  pbest_ = x_;
  pbest_f_ = f_;
  Eigen::Index g = 0;
  double best = pbest_f_.minCoeff(&g);
  StallRule stall(s, best);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double vmax = o_.velocity_clamp * (s.upper - s.lower);
  const int half = o_.neighbourhood / 2;
  for (int t = 1; t <= s.iterations; ++t) {
    const Eigen::RowVectorXd gbest = pbest_.row(g);
    for (int i = 0; i < N; ++i) {
      int l = i; // the best personal best in the ring i - S/2 .. i + (S - 1)/2
      for (int k = -half; k < o_.neighbourhood - half; ++k) {
        const int j = ((i + k) % N + N) % N;
        if (pbest_f_[j] < pbest_f_[l])
          l = j;
      }
      for (int d = 0; d < D; ++d) {
        double vel = o_.inertia * v_(i, d) + o_.lambda1 * unit(rng_) * (pbest_(i, d) - x_(i, d)) +
                     o_.lambda2 * unit(rng_) * (gbest[d] - x_(i, d)) +
                     o_.lambda3 * unit(rng_) * (pbest_(l, d) - x_(i, d));
        vel = std::clamp(vel, -vmax, vmax);
        double pos = x_(i, d) + vel;
        if (pos < s.lower || pos > s.upper) {
          pos = std::clamp(pos, s.lower, s.upper);
          vel = 0.0;
        }
        v_(i, d) = vel;
        x_(i, d) = pos;
      }
    }
    fitness_.evaluate(x_, f_);
    evaluations += N;
    for (int i = 0; i < N; ++i)
      if (f_[i] < pbest_f_[i]) {
        pbest_f_[i] = f_[i];
        pbest_.row(i) = x_.row(i);
      }
    best = pbest_f_.minCoeff(&g);
    if (stall.stalled(best))
      break;
  }
  finish(problem, pbest_.row(g), evaluations, out);
}

} // namespace chaostrack::predictor
