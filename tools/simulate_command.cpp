// chaostrack simulate: truth and measurement CSV for a model, a control
// schedule and a noise setting.
#include "cli_common.hpp"

#include "chaostrack/sim/csv_output.hpp"
#include "chaostrack/sim/errors.hpp"
#include "chaostrack/sim/paper_cases.hpp"
#include "chaostrack/sim/schedule_spec.hpp"
#include "chaostrack/sim/sensor.hpp"
#include "chaostrack/sim/simulator.hpp"

#include <boost/program_options.hpp>
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>

namespace po = boost::program_options;
namespace fs = std::filesystem;
using namespace chaostrack::sim;

namespace chaostrack::cli {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

struct Options {
  std::string model, out = "results", name, initial, schedule, integrator = "auto";
  double interval = 0.0, duration = 0.0, rtol = 1e-8, atol = 1e-8, rk4_step = 0.0;
  double sigma_lorenz = 10.0, r_lorenz = 28.0, b_lorenz = 8.0 / 3.0, gravity = 9.80665;
  std::string noise_sigma, bias;
  double outlier_rate = 0.0, outlier_scale = 0.0, outlier_dof = 0.0, dropout_prob = 0.0,
         quantization = 0.0, sensor_interval = 0.0;
  int dropout_burst = 1;
  std::uint64_t seed = 1;
};

po::options_description describe(Options &o) {
  po::options_description d("chaostrack simulate [options]\n\n"
                            "With no --model, simulates the paper's UAV (experiment 3) and "
                            "Lorenz (experiment 2) cases.\nOptions");
  d.add_options()("help,h", "show this help")("model", po::value(&o.model), "uav3dof or lorenz")(
      "out", po::value(&o.out)->default_value(o.out),
      "output directory")("name", po::value(&o.name), "file prefix (default: the model name)")(
      "initial", po::value(&o.initial),
      "initial state: uav3dof x,y,z,v,theta_deg,psi_deg (default 0,0,1000,30,0,0); "
      "lorenz x,y,z (default 1,0,0)")(
      "schedule", po::value(&o.schedule),
      "uav3dof maneuvers, e.g. 'level:10; turn:20,bank=30; climb:8,gamma=10; "
      "speed:10,v=40; raw:5,F=0.1,T=1.2,phi=20; random:60,seed=7' (default random:59.8,seed=2022)")(
      "interval", po::value(&o.interval), "truth sample interval, s (uav3dof 0.2, lorenz 0.02)")(
      "duration", po::value(&o.duration), "lorenz duration, s (default 13.98: 700 samples)")(
      "lorenz-sigma", po::value(&o.sigma_lorenz)->default_value(o.sigma_lorenz),
      "Lorenz sigma")("lorenz-r", po::value(&o.r_lorenz)->default_value(o.r_lorenz), "Lorenz r")(
      "lorenz-b", po::value(&o.b_lorenz)->default_value(o.b_lorenz),
      "Lorenz b")("gravity", po::value(&o.gravity)->default_value(o.gravity), "UAV gravity, m/s^2")(
      "integrator", po::value(&o.integrator)->default_value(o.integrator),
      "auto (uav3dof: arkode-dormand-prince, lorenz: cvode-adams), cvode-adams, cvode-bdf, "
      "arkode-dormand-prince, arkode-fehlberg, arkode-bogacki-shampine or rk4")(
      "rtol", po::value(&o.rtol)->default_value(o.rtol), "relative tolerance (CVODE, ARKODE)")(
      "atol", po::value(&o.atol)->default_value(o.atol), "absolute tolerance (CVODE, ARKODE)")(
      "rk4-step", po::value(&o.rk4_step), "RK4 step, s (default: the sample interval)")(
      "sensor-interval", po::value(&o.sensor_interval),
      "sensor interval, s (a multiple of --interval; default equal)")(
      "noise-sigma", po::value(&o.noise_sigma), "Gaussian sigma, m: s or sx,sy,sz")(
      "outlier-rate", po::value(&o.outlier_rate), "contamination probability per sample")(
      "outlier-scale", po::value(&o.outlier_scale), "outlier sigma (or Student-t scale), m")(
      "outlier-dof", po::value(&o.outlier_dof),
      "Student-t degrees of freedom: use Student-t outliers instead of contamination")(
      "dropout-prob", po::value(&o.dropout_prob), "probability a dropout burst starts")(
      "dropout-burst", po::value(&o.dropout_burst)->default_value(o.dropout_burst),
      "dropout burst length, samples")("bias", po::value(&o.bias),
                                       "constant bias, m: b or bx,by,bz")(
      "quantization", po::value(&o.quantization), "position quantization step, m")(
      "seed", po::value(&o.seed)->default_value(o.seed),
      "noise seed; each noise model uses its own stream derived from it (SplitMix64)");
  return d;
}

// `model`'s default for "auto": ERKStep for the UAV, whose control changes
// restart the integration at most samples (sim/README.md), CVODE for Lorenz.
IntegratorOptions integrator_options(const Options &o, double interval, const std::string &model) {
  const std::string method = o.integrator != "auto" ? o.integrator
                             : model == "uav3dof"   ? "arkode-dormand-prince"
                                                    : "cvode-adams";
  try {
    return sim::integrator_options(method, o.rtol, o.atol,
                                   o.rk4_step > 0.0 ? o.rk4_step : interval);
  } catch (const std::invalid_argument &e) {
    throw std::invalid_argument(std::string("--integrator: ") + e.what());
  }
}

SensorModel sensor_model(const Options &o, double interval) {
  SensorModel s;
  s.interval = o.sensor_interval > 0.0 ? o.sensor_interval : interval;
  // Separate, reproducible streams per noise model.
  if (!o.noise_sigma.empty()) {
    const auto v = parse_numbers("noise-sigma", o.noise_sigma, 3);
    s.gaussian =
        GaussianNoise{Eigen::Vector3d(v[0], v[1], v[2]), derive_seed(o.seed, kGaussianStream)};
  }
  if (o.outlier_dof > 0.0)
    s.outliers = OutlierNoise{OutlierNoise::Kind::student_t, 0.0, o.outlier_scale, o.outlier_dof,
                              derive_seed(o.seed, kOutlierStream)};
  else if (o.outlier_rate > 0.0)
    s.outliers = OutlierNoise{OutlierNoise::Kind::contamination, o.outlier_rate, o.outlier_scale,
                              3.0, derive_seed(o.seed, kOutlierStream)};
  if (o.dropout_prob > 0.0)
    s.dropout = DropoutModel{o.dropout_prob, o.dropout_burst, derive_seed(o.seed, kDropoutStream)};
  if (!o.bias.empty()) {
    const auto b = parse_numbers("bias", o.bias, 3);
    s.bias = Eigen::Vector3d(b[0], b[1], b[2]);
  }
  s.quantization = o.quantization;
  s.validate();
  return s;
}

void write_pair(const fs::path &dir, const std::string &name, const Trajectory &truth,
                const SensorModel &sensor) {
  const auto measurements = sense(sensor, truth);
  write_truth_csv(dir / (name + "_truth.csv"), truth);
  write_measurements_csv(dir / (name + "_measurements.csv"), measurements);
  std::size_t valid = 0;
  for (const auto &m : measurements)
    valid += m.valid;
  std::cout << fmt::format("{}: {} truth samples, {} measurements ({} valid) -> {}\n", name,
                           truth.size(), measurements.size(), valid,
                           (dir / (name + "_{truth,measurements}.csv")).string());
}

Trajectory simulate_uav_from(const Options &o, double interval) {
  const Uav3Dof model(o.gravity);
  auto c = paper_uav_case();
  if (!o.initial.empty()) {
    const auto v = parse_numbers("initial", o.initial, 6);
    c.initial_state << v[0], v[1], v[2], v[3], v[4] * kDegToRad, v[5] * kDegToRad;
  }
  if (!o.schedule.empty())
    c.schedule = parse_schedule(o.schedule);
  // With goals the length is known once flown: at most a day, ending where
  // the last maneuver ends.
  const double longest = c.schedule.has_goals() ? kMaxFlightDuration : c.schedule.duration();
  const double samples = std::floor(longest / interval + 1e-9) + 1;
  if (!(samples <= 1e8))
    throw std::invalid_argument(fmt::format(
        "{} s sampled every {} s makes {} samples, more than 1e8", longest, interval, samples));
  return simulate_uav(model, c.initial_state, c.schedule,
                      SampleGrid{0.0, interval, static_cast<int>(samples)},
                      integrator_options(o, interval, "uav3dof"), c.schedule.has_goals());
}

Trajectory simulate_lorenz_from(const Options &o, double interval) {
  auto c = paper_lorenz_case();
  const Lorenz model(o.sigma_lorenz, o.r_lorenz, o.b_lorenz);
  if (!o.initial.empty()) {
    const auto v = parse_numbers("initial", o.initial, 3);
    c.initial_state = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  const double duration = o.duration > 0.0 ? o.duration : 699 * 0.02;
  if (!std::isfinite(duration))
    throw std::invalid_argument("--duration must be finite");
  const int count = static_cast<int>(std::floor(duration / interval + 1e-9)) + 1;
  return simulate_lorenz(model, c.initial_state, SampleGrid{0.0, interval, count},
                         integrator_options(o, interval, "lorenz"));
}

void run(const Options &o, const po::variables_map &vm) {
  if (vm.count("duration") && !(o.duration > 0.0))
    throw std::invalid_argument(fmt::format("--duration must be positive, got {}", o.duration));
  if (vm.count("interval") && !(o.interval > 0.0))
    throw std::invalid_argument(fmt::format("--interval must be positive, got {}", o.interval));
  const fs::path dir(o.out);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("cannot create output directory '{}': {}", o.out, ec.message()));
  if (o.model.empty()) {
    // The built-in default: the paper's two cases, noise-free measurements
    // unless noise options are given.
    const auto uav = paper_uav_case();
    const auto lorenz = paper_lorenz_case();
    const Trajectory uav_truth =
        simulate_uav(Uav3Dof(o.gravity), uav.initial_state, uav.schedule, uav.grid,
                     integrator_options(o, uav.grid.interval, "uav3dof"));
    const Trajectory lorenz_truth =
        simulate_lorenz(lorenz.model, lorenz.initial_state, lorenz.grid, lorenz.integrator);
    write_pair(dir, "paper_uav", uav_truth, sensor_model(o, uav.grid.interval));
    write_pair(dir, "paper_lorenz", lorenz_truth, sensor_model(o, lorenz.grid.interval));
    return;
  }
  if (o.model == "uav3dof") {
    const double interval = o.interval > 0.0 ? o.interval : 0.2;
    const Trajectory truth = simulate_uav_from(o, interval);
    write_pair(dir, o.name.empty() ? o.model : o.name, truth, sensor_model(o, interval));
    for (const auto &pass : truth.waypoints)
      std::cout << describe(pass) << '\n';
    for (const auto &w : truth.warnings)
      std::cerr << "chaostrack simulate: warning: " << w << '\n';
    if (truth.unfinished_goal)
      std::cerr << "chaostrack simulate: warning: " << *truth.unfinished_goal << '\n';
  } else if (o.model == "lorenz") {
    if (!o.schedule.empty())
      throw std::invalid_argument("--schedule applies to uav3dof only");
    const double interval = o.interval > 0.0 ? o.interval : 0.02;
    write_pair(dir, o.name.empty() ? o.model : o.name, simulate_lorenz_from(o, interval),
               sensor_model(o, interval));
  } else {
    throw std::invalid_argument(
        fmt::format("--model: unknown '{}' (expected uav3dof or lorenz)", o.model));
  }
}

} // namespace

int simulate_command(const std::vector<std::string> &args) {
  Options o;
  const auto description = describe(o);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(args).options(description).run(), vm);
    po::notify(vm);
  } catch (const po::error &e) {
    std::cerr << "chaostrack simulate: " << option_error(e, description) << " (see --help)\n";
    return kExitBadInput;
  }
  if (vm.count("help")) {
    std::cout << description << '\n';
    return kExitOk;
  }
  return report_errors("simulate", [&] {
    run(o, vm);
    return kExitOk;
  });
}

} // namespace chaostrack::cli
