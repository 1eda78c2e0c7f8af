// One step of each filter on a radar's raw readings (predict, update on
// range, azimuth, elevation and, where named, range rate, then the next
// prediction) in 3-D, on a straight flight 3 km from the radar sampled at
// 1 s: the UKF's target is at most 5 us per step. The same readings, model
// and filter settings as tests/stonesoup_ukf_compare.py, which times Stone
// Soup's UnscentedKalmanPredictor + UnscentedKalmanUpdater.
#include "chaostrack/predictor/filters/particle_filter.hpp"
#include "chaostrack/predictor/filters/radar_filter.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

using namespace chaostrack::predictor;

namespace {

constexpr int kSteps = 1000;

struct Sample {
  Eigen::Vector3d point;
  RawReading reading;
};

// A straight flight at 50 m/s from (3000, -1000, 500) seen from the origin:
// 5 m, 0.5 deg, 0.5 deg, 0.5 m/s.
const std::vector<Sample> &readings() {
  static const std::vector<Sample> samples = [] {
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n(0, 1);
    std::vector<Sample> out;
    const double deg = M_PI / 180;
    for (int k = 0; k < kSteps; ++k) {
      const Eigen::Vector3d p(3000, -1000 + 50.0 * k, 500), v(0, 50, 0);
      RawReading r;
      r.range_sigma = 5;
      r.azimuth_sigma = r.elevation_sigma = 0.5 * deg;
      r.range_rate_sigma = 0.5;
      r.range = p.norm() + 5 * n(rng);
      r.azimuth = std::atan2(p[1], p[0]) + 0.5 * deg * n(rng);
      r.elevation = std::atan2(p[2], std::hypot(p[0], p[1])) + 0.5 * deg * n(rng);
      r.range_rate = p.dot(v) / p.norm() + 0.5 * n(rng);
      out.push_back({converted_point(r).first, r});
    }
    return out;
  }();
  return samples;
}

template <class Make> void run(benchmark::State &state, Make make) {
  const auto &samples = readings();
  auto filter = make();
  int k = 0;
  for (auto _ : state) {
    if (k == kSteps) { // a new flight: the filter restarts, untimed
      state.PauseTiming();
      filter = make();
      k = 0;
      state.ResumeTiming();
    }
    filter->set_raw_reading(samples[k].reading);
    benchmark::DoNotOptimize(filter->step(k, samples[k].point, true, k + 1.0));
    ++k;
  }
}

void BM_RadarFilterStep(benchmark::State &state, MotionModel motion, RadarUpdate update,
                        bool range_rate) {
  RadarFilterParameters p;
  p.motion = motion;
  p.update = update;
  p.range_rate = range_rate;
  run(state, [&] { return std::make_unique<RadarFilter>(p); });
}

void BM_ParticleFilterStep(benchmark::State &state) {
  ParticleFilterParameters p;
  p.particles = static_cast<int>(state.range(0));
  run(state, [&] { return std::make_unique<ParticleFilter>(p); });
}

} // namespace

BENCHMARK_CAPTURE(BM_RadarFilterStep, cv_ekf, MotionModel::cv, RadarUpdate::ekf, false);
BENCHMARK_CAPTURE(BM_RadarFilterStep, cv_ekf_range_rate, MotionModel::cv, RadarUpdate::ekf, true);
BENCHMARK_CAPTURE(BM_RadarFilterStep, cv_ukf, MotionModel::cv, RadarUpdate::ukf, false);
BENCHMARK_CAPTURE(BM_RadarFilterStep, cv_ukf_range_rate, MotionModel::cv, RadarUpdate::ukf, true);
BENCHMARK_CAPTURE(BM_RadarFilterStep, ca_ukf, MotionModel::ca, RadarUpdate::ukf, false);
BENCHMARK_CAPTURE(BM_RadarFilterStep, ct_ekf, MotionModel::ct, RadarUpdate::ekf, false);
BENCHMARK_CAPTURE(BM_RadarFilterStep, ct_ukf, MotionModel::ct, RadarUpdate::ukf, false);
BENCHMARK(BM_ParticleFilterStep)->Arg(1000)->Arg(2000)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
