// Step time of every predictor of experiment 3 on the paper's UAV run, after
// the warm-up of the first window: OTP-SSCT (targets on this 2-core
// machine: faithful <= 1 ms, WLS <= 10 us per 3-axis step), OTP-SSCT with
// experiment 2's identifiers, the learners on its window, the IMM and the
// Kalman filters. BM_StepAndForecast adds the forecast at one later horizon
// after each step: its cost over BM_Step is the cost of that horizon.
// BM_StepLate delivers every measurement `late` samples after it was taken
// (a sensor latency): each step is a missing sample after one late insert, so its
// cost over BM_Step is that of re-filtering (the filters) or inserting (the
// window predictors).
#include "chaostrack/predictor/analogues/analog.hpp"
#include "chaostrack/predictor/calibration/adaptive_conformal.hpp"
#include "chaostrack/predictor/calibration/calibrated_predictor.hpp"
#include "chaostrack/predictor/factory.hpp"
#include "chaostrack/sim/paper_cases.hpp"
#include "chaostrack/sim/simulator.hpp"

#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <random>

using namespace chaostrack;

namespace {

const sim::Trajectory &paper_uav() {
  static const sim::Trajectory truth = [] {
    const auto c = sim::paper_uav_case();
    return sim::simulate_uav(sim::Uav3Dof(), c.initial_state, c.schedule, c.grid);
  }();
  return truth;
}

// A step, then (horizon > 1) the forecast `horizon` samples ahead.
void run_steps(benchmark::State &state, const std::string &type, const std::string &identifier,
               int horizon, bool paper_embedding = true, int late = 0) {
  const auto &truth = paper_uav();
  predictor::Parameters p;
  if (paper_embedding && predictor::predictor_parameters(type).count("max_tau")) { // the paper's
    p.set("tau", std::vector<double>{5, 6, 6});
    p.set("m", 2.0);
    p.set("window", 20.0);
  }
  if (!identifier.empty())
    p.set("identifier", identifier);
  auto make = [&] {
    auto made = predictor::make_predictor({type, "", p}, 3);
    if (late > 0) {
      predictor::RunInfo info;
      info.interval = truth.t[1] - truth.t[0];
      info.axes = {"x", "y", "z"};
      info.late_samples = late;
      made->prepare(info);
    }
    return made;
  };
  auto predictor = make();
  std::size_t k = 0;
  predictor::Forecast forecast;
  std::vector<double> times(1);
  const auto feed = [&] {
    const Eigen::Vector3d z = truth.position(k);
    if (late > 0 && k >= static_cast<std::size_t>(late)) {
      const std::size_t j = k - static_cast<std::size_t>(late);
      benchmark::DoNotOptimize(predictor->insert(truth.t[j], truth.position(j)));
    }
    const auto *next = predictor->step(truth.t[k], z, late == 0, truth.t[k + 1]);
    benchmark::DoNotOptimize(next);
    if (horizon > 1 && next) {
      times[0] = truth.t[k] + horizon * (truth.t[k + 1] - truth.t[k]);
      benchmark::DoNotOptimize(predictor->forecast(times, forecast));
    }
    ++k;
  };
  for (auto _ : state) {
    if (k + 1 >= truth.size()) { // start over, outside the timing
      state.PauseTiming();
      predictor = make();
      k = 0;
      for (int i = 0; i < 25; ++i)
        feed();
      state.ResumeTiming();
    }
    if (k < 25) { // the first window and first identification are the warm-up
      state.PauseTiming();
      while (k < 25)
        feed();
      state.ResumeTiming();
    }
    feed();
  }
  state.SetLabel(horizon > 1 ? fmt::format("3-axis step and the forecast {} samples ahead", horizon)
                 : late > 0  ? fmt::format("3-axis step after an insert {} samples late", late)
                             : std::string("3-axis step after warm-up"));
}

void BM_Step(benchmark::State &state, const std::string &type, const std::string &identifier) {
  run_steps(state, type, identifier, 1);
}

// Every parameter at the type's defaults (the window predictors' own embedding and window).
void BM_StepAtDefaults(benchmark::State &state, const std::string &type) {
  run_steps(state, type, "", 1, false);
}

void BM_StepLate(benchmark::State &state, const std::string &type) {
  run_steps(state, type, "", 1, true, static_cast<int>(state.range(0)));
}

void BM_StepAndForecast(benchmark::State &state, const std::string &type) {
  run_steps(state, type, "", static_cast<int>(state.range(0)));
}
BENCHMARK_CAPTURE(BM_Step, otp_ssct_pso, std::string("otp-ssct"), std::string())
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Step, otp_ssct_wls, std::string("otp-ssct-wls"), std::string())
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Step, otp_ssct_ipso, std::string("otp-ssct"), std::string("ipso"))
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Step, otp_ssct_ga, std::string("otp-ssct"), std::string("ga"))
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Step, otp_ssct_bas, std::string("otp-ssct"), std::string("bas"))
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Step, klms, std::string("klms"), std::string())->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Step, krls, std::string("krls"), std::string())->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Step, svr, std::string("svr"), std::string())->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Step, lstm, std::string("lstm"), std::string())->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Step, imm, std::string("imm"), std::string())->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Step, otp_ssct_robust, std::string("otp-ssct-robust"), std::string())
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Step, ngrc, std::string("ngrc"), std::string())->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Step, singer, std::string("singer"), std::string())
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Step, current_statistical, std::string("current-statistical"), std::string())
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_StepAtDefaults, otp_ssct_robust, std::string("otp-ssct-robust"))
    ->Unit(benchmark::kMicrosecond);
// Its six default members (analog, imm, otp-ssct-robust, cv-kalman, ca-kalman,
// singer, at their defaults) and BOA's weights.
BENCHMARK_CAPTURE(BM_Step, mixture, std::string("mixture"), std::string())
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Step, cv_kalman, std::string("cv-kalman"), std::string())
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Step, ca_kalman, std::string("ca-kalman"), std::string())
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_StepLate, cv_kalman, std::string("cv-kalman"))
    ->Arg(1)
    ->Arg(3)
    ->Arg(10)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_StepLate, imm, std::string("imm"))
    ->Arg(1)
    ->Arg(3)
    ->Arg(10)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_StepLate, otp_ssct_robust, std::string("otp-ssct-robust"))
    ->Arg(3)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_StepAndForecast, otp_ssct_pso, std::string("otp-ssct"))
    ->Arg(5)
    ->Arg(25)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_StepAndForecast, otp_ssct_wls, std::string("otp-ssct-wls"))
    ->Arg(5)
    ->Arg(25)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_StepAndForecast, imm, std::string("imm"))
    ->Arg(5)
    ->Arg(25)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_StepAndForecast, cv_kalman, std::string("cv-kalman"))
    ->Arg(5)
    ->Arg(25)
    ->Unit(benchmark::kMicrosecond);

} // namespace

// Adaptive conformal calibration: one outcome and the next radius per
// horizon per step, over a window of 200 scores.
void BM_AdaptiveConformal(benchmark::State &state) {
  chaostrack::predictor::AdaptiveConformal a(0.95, 0.005, 200);
  std::mt19937_64 rng(3);
  std::exponential_distribution<double> score(1.0);
  for (auto _ : state) {
    a.update(score(rng));
    benchmark::DoNotOptimize(a.radius());
  }
}
BENCHMARK(BM_AdaptiveConformal);

// A run's calibration of one predictor (3-D, horizons 1, 5 and 25, window
// 200): per step every outcome resolved, every region issued (shape, its
// factor, the window's scores again, the quantile). Under it persistence of
// the measurement; arg 0 is persistence alone (what the calibration adds is
// the difference), 1 with ACI, 2 with AgACI. Reported per horizon.
void BM_CalibratedPredictor(benchmark::State &state) {
  using namespace chaostrack::predictor;
  CalibrationSpec spec;
  spec.method = state.range(0) == 2 ? "agaci" : "aci";
  std::unique_ptr<Predictor> p = make_predictor({"persistence"}, 3);
  if (state.range(0) > 0)
    p = std::make_unique<CalibratedPredictor>(std::move(p), spec);
  RunInfo info;
  info.interval = 1;
  info.horizons = {1, 5, 25};
  p->prepare(info);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n01;
  Eigen::VectorXd z(3);
  Forecast f;
  double t = 0;
  const std::vector<double> times = {5, 25};
  std::vector<double> ahead(2);
  const auto advance = [&] {
    z = Eigen::Vector3d(n01(rng), n01(rng), n01(rng)) + Eigen::Vector3d::Constant(t);
    p->step(t, z, true, t + 1);
    ahead[0] = t + times[0];
    ahead[1] = t + times[1];
    p->forecast(ahead, f);
    t += 1;
  };
  for (int k = 0; k < 400; ++k) // past the window: every region stated
    advance();
  for (auto _ : state) {
    advance();
    benchmark::DoNotOptimize(f.covariance.data());
  }
  state.counters["per_horizon"] =
      benchmark::Counter(3.0 * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_CalibratedPredictor)->Arg(0)->Arg(1)->Arg(2)->ArgName("none_aci_agaci");

// A step of `analog` (defaults, horizons 1, 5, 10) with a full library of
// range(0) windows, on a wandering 3-D track (turns of random rate, seeded):
// the k-d tree's search, the hand search of the windows not yet in it, and
// the tree's rebuilds amortised.
void BM_AnalogLibrary(benchmark::State &state) {
  using namespace chaostrack::predictor;
  AnalogOptions o;
  o.library = static_cast<int>(state.range(0));
  AnalogPredictor p(o, 3);
  RunInfo info;
  info.interval = 1;
  info.horizons = {1, 5, 10};
  p.prepare(info);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  Eigen::Vector3d x(0, 0, 500);
  double heading = 0, rate = 0, t = 0;
  Forecast f;
  const auto advance = [&] {
    if (static_cast<long>(t) % 20 == 0)
      rate = 0.15 * n01(rng); // a new turn rate every 20 s
    heading += rate;
    x += Eigen::Vector3d(8 * std::cos(heading), 8 * std::sin(heading), 0.5 * n01(rng));
    const Eigen::Vector3d z = x + Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    p.step(t, z, true, t + 1);
    p.forecast({t + 5, t + 10}, f);
    t += 1;
  };
  while (p.library_size() < o.library) // filled (mirrored windows count)
    advance();
  for (auto _ : state) {
    advance();
    benchmark::DoNotOptimize(f.mean.data());
  }
  state.counters["library"] = p.library_size();
}
BENCHMARK(BM_AnalogLibrary)->Arg(2000)->Arg(10000)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
