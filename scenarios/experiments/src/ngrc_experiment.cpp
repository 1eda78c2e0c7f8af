#include "chaostrack/scenarios/experiments/ngrc_experiment.hpp"

#include "chaostrack/predictor/reservoir/ngrc.hpp"
#include "chaostrack/sim/csv_output.hpp"
#include "chaostrack/sim/simulator.hpp"

#include <Eigen/QR>
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <ostream>
#include <stdexcept>

namespace chaostrack::scenarios {
namespace {

// The variance of every entry of `states` (3 x n) pooled: numpy's np.var of
// the 3 x n array, about its grand mean.
double pooled_variance(const Eigen::Ref<const Eigen::MatrixXd> &states) {
  const double mean = states.mean();
  return (states.array() - mean).square().mean();
}

struct MeanAndError {
  double mean = 0, standard_error = 0;
};
MeanAndError mean_and_error(const std::vector<double> &v) {
  MeanAndError m;
  for (double x : v)
    m.mean += x;
  m.mean /= static_cast<double>(v.size());
  double ss = 0;
  for (double x : v)
    ss += (x - m.mean) * (x - m.mean);
  m.standard_error = std::sqrt(ss / static_cast<double>(v.size())) / std::sqrt(v.size());
  return m;
}

} // namespace

void NgrcExperiment::validate() const {
  const auto positive = [](const char *what, double v) {
    if (!(v > 0) || !std::isfinite(v))
      throw std::invalid_argument(fmt::format("ngrc experiment: {} {} must be > 0", what, v));
  };
  positive("dt", dt);
  positive("first_warmup", first_warmup);
  positive("train_time", train_time);
  positive("lyapunov_time", lyapunov_time);
  positive("relative_tolerance", relative_tolerance);
  positive("absolute_tolerance", absolute_tolerance);
  if (trials < 1 || trials > 1000)
    throw std::invalid_argument(
        fmt::format("ngrc experiment: trials {} must be in [1, 1000]", trials));
  if (delays < 1 || delays > 10)
    throw std::invalid_argument(
        fmt::format("ngrc experiment: delays {} must be in [1, 10]", delays));
  if (!(ridge >= 0) || !std::isfinite(ridge))
    throw std::invalid_argument(fmt::format("ngrc experiment: ridge {} must be >= 0", ridge));
  if (std::lround(first_warmup / dt) < delays)
    throw std::invalid_argument("ngrc experiment: the warm-up must hold the delayed states");
}

std::vector<NgrcExperiment> ngrc_trajectories() {
  NgrcExperiment accurate, as_published;
  as_published.trajectory = "as-published";
  as_published.integrator = "arkode-bogacki-shampine";
  as_published.relative_tolerance = 1e-3; // SciPy's defaults for RK23
  as_published.absolute_tolerance = 1e-6;
  return {accurate, as_published};
}

NgrcReport run_ngrc_experiment(const NgrcExperiment &e) {
  e.validate();
  const int warm0 = static_cast<int>(std::lround(e.first_warmup / e.dt));
  const int train = static_cast<int>(std::lround(e.train_time / e.dt));
  const int lyap = static_cast<int>(std::lround(e.lyapunov_time / e.dt));
  const int last_warm = warm0 + (e.trials - 1) * train;
  sim::SampleGrid grid;
  grid.interval = e.dt;
  grid.count = last_warm + train + lyap + 1;
  const sim::IntegratorOptions integrator =
      sim::integrator_options(e.integrator, e.relative_tolerance, e.absolute_tolerance, e.dt);
  const sim::Trajectory truth = sim::simulate_lorenz(sim::Lorenz(), e.initial, grid, integrator);
  const Eigen::MatrixXd x = truth.states.transpose(); // 3 x samples

  predictor::NgrcOptions features_of;
  features_of.delays = e.delays;
  features_of.window = std::max(train, 2 * e.delays + 8);
  const predictor::NgrcPredictor features(features_of, 3); // the feature map, their Eq. 5
  const int D = features.feature_count();

  NgrcReport report;
  report.experiment = e;
  std::vector<double> tests, trains, onlines;
  for (int trial = 0; trial < e.trials; ++trial) {
    const int warm = warm0 + trial * train,
              end = warm + train; // as their warmup_pts, warmtrain_pts
    NgrcTrial row;
    row.warmup = e.first_warmup + trial * e.train_time;
    const double variance = pooled_variance(x.leftCols(end + lyap + 1));
    // Training rows n = warm - 1 .. end - 2: features of n, target x(n + 1) - x(n).
    Eigen::MatrixXd X(train, D), Y(train, 3);
    for (int i = 0; i < train; ++i) {
      const int n = warm - 1 + i;
      features.features(x, n, X.row(i));
      Y.row(i) = (x.col(n + 1) - x.col(n)).transpose();
    }
    // Their Eq. 4, W = (X'X + lambda I)^-1 X'Y, as the least-squares solution
    // of [X; sqrt(lambda) I] W = [Y; 0] by Householder QR: the same estimator
    // without squaring X's condition number (raw quadratic features of states
    // of O(40) make X'X singular to double precision at this lambda).
    Eigen::MatrixXd Xa(train + D, D), Ya = Eigen::MatrixXd::Zero(train + D, 3);
    Xa.topRows(train) = X;
    Xa.bottomRows(D) = std::sqrt(e.ridge) * Eigen::MatrixXd::Identity(D, D);
    Ya.topRows(train) = Y;
    const Eigen::MatrixXd W = Xa.colPivHouseholderQr().solve(Ya); // D x 3
    const Eigen::MatrixXd fitted = X * W;
    double train_ss = 0;
    for (int i = 0; i < train; ++i)
      train_ss += (x.col(warm + i) - x.col(warm - 1 + i) - fitted.row(i).transpose()).squaredNorm();
    row.train_nrmse = std::sqrt(train_ss / (3.0 * train) / variance);
    // Free run from the last training state (the first of the 44 points).
    Eigen::MatrixXd run(3, end + lyap);
    run.leftCols(end) = x.leftCols(end);
    Eigen::RowVectorXd f(D);
    for (int n = end - 1; n + 1 < end - 1 + lyap; ++n) {
      features.features(run, n, f);
      run.col(n + 1) = run.col(n) + (f * W).transpose();
    }
    double test_ss = 0;
    for (int j = 0; j < lyap; ++j)
      test_ss += (x.col(end - 1 + j) - run.col(end - 1 + j)).squaredNorm();
    row.test_nrmse = std::sqrt(test_ss / (3.0 * lyap) / variance);

    // chaostrack's online predictor on the same samples: its window is the
    // last training points, its forecast the same 43 steps.
    predictor::NgrcOptions o;
    o.delays = e.delays;
    o.ridge = e.ridge;
    o.window = train;
    o.forecast = predictor::NgrcOptions::Forecast::iterated;
    predictor::NgrcPredictor online(o, 3);
    for (int n = warm - 1; n < end; ++n)
      online.step(truth.t[static_cast<std::size_t>(n)], x.col(n), true,
                  truth.t[static_cast<std::size_t>(n + 1)]);
    std::vector<double> times;
    for (int j = 1; j < lyap; ++j)
      times.push_back(truth.t[static_cast<std::size_t>(end - 1 + j)]);
    predictor::Forecast forecast;
    double online_ss = 0;
    if (online.forecast(times, forecast))
      for (int j = 1; j < lyap; ++j)
        online_ss += (x.col(end - 1 + j) - forecast.mean.col(j - 1)).squaredNorm();
    else
      online_ss = std::numeric_limits<double>::quiet_NaN();
    row.online_test_nrmse = std::sqrt(online_ss / (3.0 * lyap) / variance);
    report.diverged += std::isfinite(row.test_nrmse) ? 0 : 1;
    report.online_diverged += std::isfinite(row.online_test_nrmse) ? 0 : 1;
    tests.push_back(row.test_nrmse);
    trains.push_back(row.train_nrmse);
    onlines.push_back(row.online_test_nrmse);
    report.trials.push_back(row);
  }
  const auto t = mean_and_error(tests), o = mean_and_error(onlines);
  report.mean_test = t.mean;
  report.standard_error_test = t.standard_error;
  report.mean_train = mean_and_error(trains).mean;
  report.mean_online = o.mean;
  report.standard_error_online = o.standard_error;
  return report;
}

void print_ngrc_report(std::ostream &out, const NgrcReport &r) {
  const NgrcExperiment &e = r.experiment;
  out << fmt::format("NG-RC on Lorenz63 (Gauthier et al. 2021), {} trajectory ({} at {}, {}): "
                     "dt {}, {} trials of {} training points, k = {}, ridge {}, NRMSE over one "
                     "Lyapunov time ({} points)\n\n",
                     e.trajectory, e.integrator, e.relative_tolerance, e.absolute_tolerance, e.dt,
                     e.trials, std::lround(e.train_time / e.dt), e.delays, e.ridge,
                     std::lround(e.lyapunov_time / e.dt));
  const auto cell = [](double v) {
    return std::isfinite(v) ? fmt::format("{:.3g}", v) : std::string("diverged");
  };
  out << "| warm-up | train NRMSE | test NRMSE (batch, as published) | test NRMSE (ngrc predictor) "
         "|\n"
         "|---|---|---|---|\n";
  for (const auto &t : r.trials)
    out << fmt::format("| {} | {:.3g} | {} | {} |\n", t.warmup, t.train_nrmse, cell(t.test_nrmse),
                       cell(t.online_test_nrmse));
  const auto summary = [&](const char *what, double mean, double error, int diverged) {
    if (diverged > 0)
      return fmt::format("{}: diverged in {} of {} trials\n", what, diverged, r.trials.size());
    return fmt::format("{}: {:.3g} +- {:.2g} (standard error over {} trials), {:.2f} x the "
                       "published {:.2g} +- {:.1g}\n",
                       what, mean, error, r.trials.size(), mean / e.published_nrmse,
                       e.published_nrmse, e.published_standard_error);
  };
  out << '\n'
      << summary("test NRMSE, batch fit as published", r.mean_test, r.standard_error_test,
                 r.diverged)
      << summary("test NRMSE, chaostrack's ngrc predictor", r.mean_online, r.standard_error_online,
                 r.online_diverged);
}

void write_ngrc_report(const NgrcReport &r, const std::filesystem::path &directory) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("cannot create output directory '{}': {}", directory.string(), ec.message()));
  const auto write = [&](const char *name, const std::string &text) {
    sim::AtomicOutputFile file(directory / name);
    file.stream() << text;
    file.commit();
  };
  // A diverged free run's NRMSE is left empty (and counted), not written as nan.
  const auto value = [](double v) {
    return std::isfinite(v) ? fmt::format("{:.17g}", v) : std::string();
  };
  std::string trials = "warmup,train_nrmse,test_nrmse,online_test_nrmse\n";
  for (const auto &t : r.trials)
    trials += fmt::format("{},{},{},{}\n", t.warmup, value(t.train_nrmse), value(t.test_nrmse),
                          value(t.online_test_nrmse));
  write("trials.csv", trials);
  write("summary.csv",
        fmt::format("what,mean,standard_error,diverged\ntest_nrmse,{},{},{}\ntrain_nrmse,{},,\n"
                    "online_test_nrmse,{},{},{}\npublished_test_nrmse,{},{},\n",
                    value(r.mean_test), value(r.standard_error_test), r.diverged,
                    value(r.mean_train), value(r.mean_online), value(r.standard_error_online),
                    r.online_diverged, r.experiment.published_nrmse,
                    r.experiment.published_standard_error));
}

} // namespace chaostrack::scenarios
