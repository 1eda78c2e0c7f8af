// Association per scan: gating and GNN or JPDA of CV tracks in clutter, in
// 3-D: 3 targets with 10 false alarms (the scan Stone Soup's GNN takes 13-15
// ms and its JPDA 18-19 ms over), and 100 targets with 1000 (target: GNN at
// 10 ms or less). And the whole tracker (every track's cv-kalman, its
// management, the snapshots a run keeps) per scan over a scenario's scans:
// the scenario named by CHAOSTRACK_SCENARIO (tests/stonesoup_compare.py
// gives one whose detections are the very file Stone Soup tracked), else
// the shipped three-cv-targets-clutter; items per second are scans.
#include "chaostrack/predictor/tracking/association.hpp"
#include "chaostrack/predictor/tracking/jpda.hpp"
#include "chaostrack/scenarios/run/tracking_run.hpp"
#include "chaostrack/sim/clutter.hpp"
#include "test_paths.hpp"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <random>

using namespace chaostrack::predictor::tracking;

namespace {

struct Scan {
  std::vector<KalmanTrack> tracks;
  std::vector<PredictedMeasurement> predicted;
  std::vector<Eigen::VectorXd> detections;
};

// Targets spread over a 10 km box, each detected (Pd 0.9) with 5 m noise,
// and the clutter uniform in the box: seeded, the same scan every run.
Scan scan_of(int targets, double clutter) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 10000);
  std::normal_distribution<double> noise(0, 5);
  std::bernoulli_distribution detected(0.9);
  Scan s;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, 6);
  H(0, 0) = H(1, 2) = H(2, 4) = 1;
  for (int t = 0; t < targets; ++t) {
    KalmanTrack k;
    k.state = Eigen::VectorXd::Zero(6);
    k.state << u(rng), 30, u(rng), 0, u(rng) / 10, 0;
    k.covariance = Eigen::MatrixXd::Identity(6, 6) * 25;
    k.measurement = H;
    k.noise = Eigen::MatrixXd::Identity(3, 3) * 25;
    s.predicted.push_back({H * k.state, H * k.covariance * H.transpose() + k.noise});
    if (detected(rng))
      s.detections.push_back(H * k.state + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    s.tracks.push_back(k);
  }
  chaostrack::sim::ClutterModel model;
  model.rate = clutter;
  for (const auto &c : chaostrack::sim::box_clutter(model, Eigen::Vector3d::Zero(),
                                                    Eigen::Vector3d(10000, 10000, 1000), 0))
    s.detections.push_back(c);
  return s;
}

void BM_Gnn(benchmark::State &state) {
  const Scan s = scan_of(static_cast<int>(state.range(0)), static_cast<double>(state.range(1)));
  const double threshold = gate_threshold(0.99, 3);
  for (auto _ : state)
    benchmark::DoNotOptimize(global_nearest_neighbour(s.predicted, s.detections, threshold));
  state.counters["detections"] = static_cast<double>(s.detections.size());
}
BENCHMARK(BM_Gnn)->Args({3, 10})->Args({100, 1000})->Unit(benchmark::kMicrosecond);

void BM_Jpda(benchmark::State &state) {
  const Scan s = scan_of(static_cast<int>(state.range(0)), static_cast<double>(state.range(1)));
  const double threshold = gate_threshold(0.99, 3);
  const PdaParameters g{0.9, 0.99, 10.0 / (10000.0 * 10000 * 1000)};
  for (auto _ : state)
    benchmark::DoNotOptimize(jpda_update(s.tracks, s.detections, g, threshold));
}
BENCHMARK(BM_Jpda)->Args({3, 10})->Args({100, 1000})->Unit(benchmark::kMicrosecond);

void tracker_on_file(benchmark::State &state, const char *association) {
  const char *given = std::getenv("CHAOSTRACK_SCENARIO");
  auto sc = chaostrack::scenarios::load_scenario(
      given ? std::filesystem::path(given)
            : chaostrack::test::shipped_scenarios() / "tracking/three-cv-targets-clutter.yaml");
  sc.tracker->options.association = association;
  const auto scans = chaostrack::scenarios::tracking_scans(sc);
  for (auto _ : state)
    benchmark::DoNotOptimize(chaostrack::scenarios::track_scans(scans, 0));
  state.SetItemsProcessed(state.iterations() * static_cast<long>(scans.scans.size()));
  state.counters["scans"] = static_cast<double>(scans.scans.size());
}
BENCHMARK_CAPTURE(tracker_on_file, gnn, "gnn")
    ->Name("BM_TrackerOnDetectionFile/gnn")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(tracker_on_file, jpda, "jpda")
    ->Name("BM_TrackerOnDetectionFile/jpda")
    ->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
