#include "chaostrack/predictor/tracking/jpda.hpp"

#include "chaostrack/predictor/tracking/association.hpp"

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <numeric>
#include <stdexcept>

namespace chaostrack::predictor::tracking {
namespace {

// Gaussian density of nu under S, for one track's predicted measurement.
struct Gated {
  std::vector<std::size_t> detections; // indices into the scan
  std::vector<double> density;         // N_tj for each
};

std::size_t find(std::vector<std::size_t> &parent, std::size_t i) {
  while (parent[i] != i)
    i = parent[i] = parent[parent[i]];
  return i;
}

} // namespace

JpdaResult jpda_update(const std::vector<KalmanTrack> &tracks,
                       const std::vector<Eigen::VectorXd> &detections, const PdaParameters &g,
                       double threshold, std::size_t max_events) {
  std::vector<PredictedMeasurement> predicted;
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    const auto &k = tracks[t];
    if (k.measurement.cols() != k.state.size() || k.covariance.rows() != k.state.size() ||
        k.noise.rows() != k.measurement.rows())
      throw std::invalid_argument(fmt::format("JPDA: track {}'s x, P, H and R do not fit", t + 1));
    predicted.push_back({k.measurement * k.state,
                         k.measurement * k.covariance * k.measurement.transpose() + k.noise});
    if (Eigen::LLT<Eigen::MatrixXd>(predicted.back().innovation_covariance).info() !=
        Eigen::Success)
      throw std::invalid_argument(
          fmt::format("JPDA: track {}'s innovation covariance is not positive definite", t + 1));
  }
  const JpdaWeights w = jpda_weights(predicted, detections, g, threshold, max_events);
  JpdaResult out;
  out.clusters = w.clusters;
  out.approximated = w.approximated;
  out.largest_events = w.largest_events;
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    std::vector<Eigen::VectorXd> mine;
    for (long j : w.detections[t])
      mine.push_back(detections[static_cast<std::size_t>(j)]);
    const auto &k = tracks[t];
    out.tracks.push_back(pda_combine(k.state, k.covariance, k.measurement, k.noise, mine, w.beta[t],
                                     w.beta_none[t]));
  }
  return out;
}

JpdaWeights jpda_weights(const std::vector<PredictedMeasurement> &predicted,
                         const std::vector<Eigen::VectorXd> &detections, const PdaParameters &g,
                         double threshold, std::size_t max_events) {
  g.validate();
  if (!(threshold > 0) || !std::isfinite(threshold))
    throw std::invalid_argument(
        fmt::format("JPDA: the gate threshold must be > 0, got {}", threshold));
  if (max_events < 1)
    throw std::invalid_argument("JPDA: max_events must be >= 1");
  const std::size_t T = predicted.size(), M = detections.size();
  // Each track's normalising constant; a track whose S is no covariance gates nothing.
  std::vector<double> log_norm(T, 0.0);
  for (std::size_t t = 0; t < T; ++t) {
    const Eigen::LLT<Eigen::MatrixXd> llt(predicted[t].innovation_covariance);
    if (llt.info() != Eigen::Success)
      continue;
    const double log_det = 2 * llt.matrixLLT().diagonal().array().log().sum();
    log_norm[t] =
        -0.5 * (static_cast<double>(predicted[t].mean.size()) * std::log(2 * M_PI) + log_det);
  }
  const auto gates = gate_detections(predicted, detections, threshold);
  std::vector<Gated> gate(T);
  for (std::size_t t = 0; t < T; ++t)
    for (const auto &[j, d2] : gates[t]) {
      gate[t].detections.push_back(static_cast<std::size_t>(j));
      gate[t].density.push_back(std::exp(log_norm[t] - 0.5 * d2));
    }
  // Clusters: tracks joined by a shared detection (union-find over tracks).
  std::vector<std::size_t> parent(T), owner(M, T);
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t t = 0; t < T; ++t)
    for (std::size_t j : gate[t].detections) {
      if (owner[j] == T)
        owner[j] = t;
      else
        parent[find(parent, t)] = find(parent, owner[j]);
    }
  std::vector<std::vector<std::size_t>> members(T);
  for (std::size_t t = 0; t < T; ++t)
    members[find(parent, t)].push_back(t);

  const double pd = g.detection_probability, miss = 1 - pd * g.gate_probability;
  // beta[t][k]: for gate[t].detections[k]; beta_none[t].
  std::vector<std::vector<double>> beta(T);
  std::vector<double> beta_none(T, 1.0);
  JpdaWeights out;
  for (const auto &cluster : members) {
    if (cluster.empty())
      continue;
    std::vector<std::size_t> local; // the cluster's detections
    for (std::size_t t : cluster)
      for (std::size_t j : gate[t].detections)
        if (std::find(local.begin(), local.end(), j) == local.end())
          local.push_back(j);
    for (std::size_t t : cluster)
      beta[t].assign(gate[t].detections.size(), 0.0);
    if (local.empty())
      continue; // no detection: each track keeps beta_none = 1
    ++out.clusters;
    // Count the joint events first, stopping past max_events.
    std::vector<char> used(M, 0);
    std::size_t events = 0;
    std::function<void(std::size_t)> count = [&](std::size_t i) {
      if (events > max_events)
        return;
      if (i == cluster.size()) {
        ++events;
        return;
      }
      count(i + 1);
      for (std::size_t j : gate[cluster[i]].detections)
        if (!used[j]) {
          used[j] = 1;
          count(i + 1);
          used[j] = 0;
        }
    };
    count(0);
    if (events <= max_events) {
      out.largest_events = std::max(out.largest_events, events);
      // Enumerate: weights, summed into each pair's and each miss's mass.
      std::vector<long> choice(cluster.size(), -1); // k into gate[t], or -1
      double total = 0;
      std::vector<std::vector<double>> mass(cluster.size());
      std::vector<double> none(cluster.size(), 0.0);
      for (std::size_t i = 0; i < cluster.size(); ++i)
        mass[i].assign(gate[cluster[i]].detections.size(), 0.0);
      std::function<void(std::size_t, double, std::size_t)> walk = [&](std::size_t i, double w,
                                                                       std::size_t assigned) {
        if (i == cluster.size()) {
          const double weight =
              w * std::pow(g.clutter_density, static_cast<double>(local.size() - assigned));
          total += weight;
          for (std::size_t q = 0; q < cluster.size(); ++q)
            (choice[q] < 0 ? none[q] : mass[q][static_cast<std::size_t>(choice[q])]) += weight;
          return;
        }
        const Gated &gt = gate[cluster[i]];
        choice[i] = -1;
        walk(i + 1, w * miss, assigned);
        for (std::size_t k = 0; k < gt.detections.size(); ++k)
          if (!used[gt.detections[k]]) {
            used[gt.detections[k]] = 1;
            choice[i] = static_cast<long>(k);
            walk(i + 1, w * pd * gt.density[k], assigned + 1);
            used[gt.detections[k]] = 0;
          }
        choice[i] = -1;
      };
      walk(0, 1.0, 0);
      for (std::size_t i = 0; i < cluster.size(); ++i) {
        const std::size_t t = cluster[i];
        if (!(total > 0)) { // every event weightless (densities underflowed): nothing learnt
          beta_none[t] = 1;
          continue;
        }
        beta_none[t] = none[i] / total;
        for (std::size_t k = 0; k < mass[i].size(); ++k)
          beta[t][k] = mass[i][k] / total;
      }
    } else { // belief propagation (Williams and Lau 2014)
      ++out.approximated;
      // Weights relative to clutter, multiplied through by lambda: w_tj = Pd
      // N_tj, w_t0 = lambda (1 - Pd Pg), floored at 1e-12 of the largest
      // w_tj so that a track's miss is never weightless (no clutter).
      double largest = 0;
      for (std::size_t t : cluster)
        for (double d : gate[t].density)
          largest = std::max(largest, pd * d);
      const double w0 = std::max(g.clutter_density * miss, 1e-12 * largest);
      // nu[t][k]: the message from detection gate[t].detections[k] to t.
      std::vector<std::vector<double>> nu(T), mu(T);
      for (std::size_t t : cluster) {
        nu[t].assign(gate[t].detections.size(), 1.0);
        mu[t].assign(gate[t].detections.size(), 0.0);
      }
      std::vector<double> by_detection(M, 0.0);
      for (int iteration = 0; iteration < 1000; ++iteration) {
        for (std::size_t t : cluster) { // mu_tj = w_tj / (w_t0 + sum_{j' != j} w_tj' nu_j't)
          double all = w0;
          for (std::size_t k = 0; k < nu[t].size(); ++k)
            all += pd * gate[t].density[k] * nu[t][k];
          for (std::size_t k = 0; k < nu[t].size(); ++k) {
            const double w = pd * gate[t].density[k];
            mu[t][k] = w / (all - w * nu[t][k]);
          }
        }
        std::fill(by_detection.begin(), by_detection.end(), 0.0);
        for (std::size_t t : cluster)
          for (std::size_t k = 0; k < mu[t].size(); ++k)
            by_detection[gate[t].detections[k]] += mu[t][k];
        double change = 0; // nu_jt = 1 / (1 + sum_{t' != t} mu_t'j)
        for (std::size_t t : cluster)
          for (std::size_t k = 0; k < nu[t].size(); ++k) {
            const double v = 1 / (1 + by_detection[gate[t].detections[k]] - mu[t][k]);
            change = std::max(change, std::abs(v - nu[t][k]));
            nu[t][k] = v;
          }
        if (change < 1e-12)
          break;
      }
      for (std::size_t t : cluster) {
        double all = w0;
        for (std::size_t k = 0; k < nu[t].size(); ++k)
          all += pd * gate[t].density[k] * nu[t][k];
        for (std::size_t k = 0; k < nu[t].size(); ++k)
          beta[t][k] = pd * gate[t].density[k] * nu[t][k] / all;
        beta_none[t] = w0 / all;
      }
    }
  }
  for (std::size_t t = 0; t < T; ++t)
    out.detections.emplace_back(gate[t].detections.begin(), gate[t].detections.end());
  out.beta = std::move(beta);
  out.beta_none = std::move(beta_none);
  return out;
}

} // namespace chaostrack::predictor::tracking
