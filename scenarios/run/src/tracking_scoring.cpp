// A tracker's scores: GOSPA per scan between the targets alive and the
// confirmed tracks, and from its assignment the track metrics per target
// and the holding tracks' predictions at the run's horizons.
#include "tracking_scans.hpp"

#include <Eigen/Cholesky>

#include <cmath>
#include <map>

namespace chaostrack::scenarios {

// The 95 % quantile of chi-square with 3 degrees of freedom: a 3-D region's radius^2.
constexpr double kChi2Three95 = 7.814727903251178;

void score_tracker(const TrackingResult &r, const std::vector<TrackForecasts> &forecasts,
                   const metrics::GospaParameters &gospa, TrackerRun &run) {
  const std::size_t K = r.scans.size(), T = r.truths.size(), H = r.horizons.size();
  run.targets.assign(T, {});
  for (std::size_t i = 0; i < T; ++i) {
    run.targets[i].id = r.truths[i].id;
    run.targets[i].rmse.assign(H, 0.0);
    run.targets[i].scored.assign(H, 0);
    run.targets[i].coverage_95.assign(H, 0.0);
    run.targets[i].nees.assign(H, 0.0);
    run.targets[i].with_region.assign(H, 0);
    run.targets[i].with_own.assign(H, 0);
  }
  run.rmse.assign(H, 0.0);
  run.scored.assign(H, 0);
  std::vector<long> last_holder(T, -1);
  std::vector<bool> held_before(T, false);
  std::vector<std::optional<double>> first_alive(T);
  struct Life {
    long confirmed = 0, assigned = 0;
  };
  std::map<long, Life> lives;
  for (std::size_t k = 0; k < K; ++k) {
    auto &tracks = run.tracks[k];
    std::vector<std::size_t> truth_of_row, track_of_row;
    for (std::size_t i = 0; i < T; ++i)
      if (r.truths[i].alive[k])
        truth_of_row.push_back(i);
    for (std::size_t j = 0; j < tracks.size(); ++j)
      if (tracks[j].confirmed)
        track_of_row.push_back(j);
    Eigen::MatrixXd X(static_cast<Eigen::Index>(truth_of_row.size()), 3),
        Y(static_cast<Eigen::Index>(track_of_row.size()), 3);
    for (std::size_t a = 0; a < truth_of_row.size(); ++a)
      X.row(static_cast<Eigen::Index>(a)) =
          r.truths[truth_of_row[a]].position.row(static_cast<Eigen::Index>(k));
    for (std::size_t b = 0; b < track_of_row.size(); ++b)
      Y.row(static_cast<Eigen::Index>(b)) = tracks[track_of_row[b]].estimate.transpose();
    const auto g = metrics::gospa(X, Y, gospa);
    run.ospa.push_back(metrics::ospa(X, Y, gospa.c, gospa.p));
    std::vector<long> holder(T, -1); // the track (index into tracks) holding target i
    for (std::size_t a = 0; a < truth_of_row.size(); ++a)
      if (g.assigned[a] >= 0) {
        const std::size_t j = track_of_row[static_cast<std::size_t>(g.assigned[a])];
        holder[truth_of_row[a]] = static_cast<long>(j);
        tracks[j].target = static_cast<long>(truth_of_row[a]);
      }
    for (std::size_t b = 0; b < track_of_row.size(); ++b) {
      auto &life = lives[tracks[track_of_row[b]].id];
      ++life.confirmed;
      life.assigned += tracks[track_of_row[b]].target >= 0 ? 1 : 0;
    }
    run.gospa.push_back(g);
    for (std::size_t i = 0; i < T; ++i) {
      if (!r.truths[i].alive[k])
        continue;
      auto &m = run.targets[i];
      ++m.scans_alive;
      if (!first_alive[i])
        first_alive[i] = r.scans[k].t;
      const bool held = holder[i] >= 0;
      if (k > 0 && r.truths[i].alive[k - 1] && held_before[i] && !held)
        ++m.breaks;
      held_before[i] = held;
      if (!held)
        continue;
      ++m.scans_held;
      if (!m.time_to_confirmed)
        m.time_to_confirmed = r.scans[k].t - *first_alive[i];
      const long id = tracks[static_cast<std::size_t>(holder[i])].id;
      if (last_holder[i] >= 0 && last_holder[i] != id)
        ++m.id_switches;
      last_holder[i] = id;
      // Its holding track's predictions, scored against this target later.
      const auto &f = forecasts[k];
      const auto j = static_cast<std::size_t>(holder[i]);
      for (std::size_t h = 0; h < H; ++h) {
        const std::size_t later = k + static_cast<std::size_t>(r.horizons[h]);
        if (later >= K || !r.truths[i].alive[later] || !f.valid[j][h])
          continue;
        const Eigen::Vector3d e =
            f.predictions[j].col(static_cast<Eigen::Index>(h)) -
            r.truths[i].position.row(static_cast<Eigen::Index>(later)).transpose();
        const double e2 = e.squaredNorm();
        if (const auto &P = f.covariances[j][h]; P.size() == 9) {
          const Eigen::LDLT<Eigen::MatrixXd> ldlt(P);
          if (ldlt.info() == Eigen::Success && ldlt.isPositive()) {
            const double d2 = e.dot(ldlt.solve(e));
            m.coverage_95[h] += d2 <= kChi2Three95 ? 1.0 : 0.0;
            ++m.with_region[h];
            if (f.own[j][h]) {
              m.nees[h] += d2;
              ++m.with_own[h];
            }
          }
        }
        m.rmse[h] += e2;
        ++m.scored[h];
        run.rmse[h] += e2;
        ++run.scored[h];
      }
    }
  }
  for (auto &m : run.targets)
    for (std::size_t h = 0; h < H; ++h) {
      m.rmse[h] = m.scored[h] ? std::sqrt(m.rmse[h] / double(m.scored[h])) : std::nan("");
      m.coverage_95[h] =
          m.with_region[h] ? m.coverage_95[h] / double(m.with_region[h]) : std::nan("");
      m.nees[h] = m.with_own[h] ? m.nees[h] / double(m.with_own[h]) : std::nan("");
    }
  for (std::size_t h = 0; h < H; ++h)
    run.rmse[h] = run.scored[h] ? std::sqrt(run.rmse[h] / double(run.scored[h])) : std::nan("");
  for (const auto &[id, life] : lives)
    if (2 * life.assigned < life.confirmed) {
      ++run.false_tracks;
      run.false_track_life += double(life.confirmed) * r.interval;
    }
  if (run.false_tracks)
    run.false_track_life /= double(run.false_tracks);
  for (const auto &g : run.gospa) {
    run.mean_gospa += g.distance;
    run.mean_localisation += g.localisation;
    run.mean_missed += g.missed;
    run.mean_false += g.false_;
    run.mean_missed_count += double(g.missed_count);
    run.mean_false_count += double(g.false_count);
  }
  for (double o : run.ospa)
    run.mean_ospa += o;
  if (K) {
    for (double *v : {&run.mean_gospa, &run.mean_localisation, &run.mean_missed, &run.mean_false,
                      &run.mean_missed_count, &run.mean_false_count, &run.mean_ospa})
      *v /= double(K);
  }
}

} // namespace chaostrack::scenarios
