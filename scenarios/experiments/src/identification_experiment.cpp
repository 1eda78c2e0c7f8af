#include "chaostrack/scenarios/experiments/identification_experiment.hpp"

#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/file/yaml_reader.hpp"
#include "chaostrack/sim/csv_output.hpp"
#include "chaostrack/sim/sensor.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <chrono>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

namespace chaostrack::scenarios {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

} // namespace

IdentificationExperiment load_identification_experiment(const std::filesystem::path &path) {
  const std::string file = path.string();
  const detail::YamlReader r(file);
  const YAML::Node root = detail::load_yaml_map(r, path, "experiment");
  r.expect_map(root, "the experiment",
               {"experiment", "name", "description", "kernels", "memory", "order", "delay",
                "constant", "samples", "input", "output_noise", "runs", "seed", "pso", "methods"});
  IdentificationExperiment e;
  if (r.text(root, "experiment", "") != "identification")
    r.fail(root, "this file is not an identification experiment (experiment: identification)");
  e.name = r.text(root, "name", e.name);
  e.memory = r.whole(root, "memory", e.memory, 1, 64);
  e.order = r.whole(root, "order", e.order, 1, 6);
  e.delay = r.whole(root, "delay", e.delay, 1, 1000);
  e.constant = r.boolean(root, "constant", e.constant);
  e.samples = r.whole(root, "samples", e.samples, 2, 10000000);
  e.runs = r.whole(root, "runs", e.runs, 1, 100000);
  if (const auto seed = r.optional_seed(root, "seed"))
    e.seed = *seed;
  e.output_noise = r.bounded(root, "output_noise", e.output_noise, 0, kInf);
  if (const auto input = root["input"]) {
    r.expect_map(input, "input", {"low", "high"});
    e.input_low = r.number(input, "low", e.input_low);
    e.input_high = r.number(input, "high", e.input_high);
    if (!(e.input_low < e.input_high))
      r.fail(input, fmt::format("input low {} must be below high {}", e.input_low, e.input_high));
  }
  const predictor::VolterraStructure structure(e.memory, e.delay, e.order, e.constant);
  if (const auto k = root["kernels"]) {
    r.expect_sequence(k, "kernels");
    e.kernels.clear();
    for (const auto &v : k)
      e.kernels.push_back(r.number(v, "kernel"));
  }
  if (static_cast<int>(e.kernels.size()) != structure.kernel_count())
    r.fail(root["kernels"] ? root["kernels"] : root,
           fmt::format("{} kernels given, the model with m = {}, p = {} has {}", e.kernels.size(),
                       e.memory, e.order, structure.kernel_count()));
  if (e.samples <= structure.span() + structure.kernel_count())
    r.fail(root["samples"] ? root["samples"] : root,
           fmt::format("samples = {} gives fewer rows than the {} kernels", e.samples,
                       structure.kernel_count()));
  if (const auto p = root["pso"]) {
    r.expect_map(p, "pso",
                 {"population", "iterations", "inertia", "c1", "c2", "lower", "upper",
                  "velocity_clamp", "Q", "M", "nu"});
    auto &o = e.pso;
    o.population = r.whole(p, "population", o.population, 2, 100000);
    o.iterations = r.whole(p, "iterations", o.iterations, 0, 10000000);
    o.inertia = r.bounded(p, "inertia", o.inertia, 0, kInf);
    o.c1 = r.bounded(p, "c1", o.c1, 0, kInf);
    o.c2 = r.bounded(p, "c2", o.c2, 0, kInf);
    o.lower = r.number(p, "lower", o.lower);
    o.upper = r.number(p, "upper", o.upper);
    o.velocity_clamp = r.bounded(p, "velocity_clamp", o.velocity_clamp, 0, kInf, true);
    o.paper.intervals = r.whole(p, "Q", o.paper.intervals, 2, 100000);
    o.paper.compensation = r.whole(p, "M", o.paper.compensation, 1, 100000);
    o.paper.tent_nu = r.bounded(p, "nu", o.paper.tent_nu, 0, 1, true, true);
    try {
      o.validate();
    } catch (const std::invalid_argument &ex) {
      r.fail(p, ex.what());
    }
  }
  if (const auto m = root["methods"]) {
    r.expect_sequence(m, "methods");
    e.methods.clear();
    for (const auto &v : m)
      e.methods.push_back(r.text(v, "method"));
    for (std::size_t i = 0; i < e.methods.size(); ++i)
      try {
        predictor::parse_initial_population(e.methods[i]);
      } catch (const std::invalid_argument &ex) {
        r.fail(m[i], ex.what());
      }
  }
  return e;
}

IdentificationReport run_identification_experiment(const IdentificationExperiment &e) {
  const predictor::VolterraStructure structure(e.memory, e.delay, e.order, e.constant);
  const int D = structure.kernel_count();
  IdentificationReport report;
  report.kernel_names = structure.kernel_names();
  report.truth = Eigen::Map<const Eigen::VectorXd>(e.kernels.data(), D);

  // The test set: x ~ U[low, high] white noise, y(n) the filter's output.
  predictor::Rng data_rng(sim::derive_seed(e.seed, 0));
  std::uniform_real_distribution<double> input(e.input_low, e.input_high);
  std::normal_distribution<double> noise(0.0, 1.0);
  Eigen::VectorXd x(e.samples);
  for (auto &v : x)
    v = input(data_rng);
  const Eigen::MatrixXd X = structure.feature_matrix(x, structure.span(), e.samples - 1);
  Eigen::VectorXd y = X * report.truth;
  if (e.output_noise > 0)
    for (auto &v : y)
      v += e.output_noise * noise(data_rng);
  const predictor::IdentificationProblem problem{X, y};

  for (const auto &name : e.methods) {
    MethodSummary s;
    s.method = name;
    s.mean_kernels = Eigen::VectorXd::Zero(D);
    const auto start = std::chrono::steady_clock::now();
    for (int run = 0; run < e.runs; ++run) {
      auto options = e.pso;
      options.init = predictor::parse_initial_population(name);
      options.seed = sim::derive_seed(e.seed, static_cast<std::uint64_t>(run) + 1);
      predictor::ParticleSwarm pso(options);
      const auto result = pso.identify(problem);
      s.mean_kernels += result.kernels / e.runs;
      s.mean_run_error += (result.kernels - report.truth).cwiseAbs().mean() / e.runs;
      s.mean_fitness += result.fitness / e.runs;
    }
    s.milliseconds_per_run =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count() /
        e.runs;
    report.methods.push_back(s);
  }
  MethodSummary wls;
  wls.method = "wls";
  const auto start = std::chrono::steady_clock::now();
  const auto exact = predictor::WeightedLeastSquares().identify(problem);
  wls.milliseconds_per_run =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  wls.mean_kernels = exact.kernels;
  wls.mean_run_error = (exact.kernels - report.truth).cwiseAbs().mean();
  wls.mean_fitness = exact.fitness;
  report.methods.push_back(wls);
  for (auto &s : report.methods) {
    s.error = (s.mean_kernels - report.truth).cwiseAbs();
    s.mean_error = s.error.mean();
    s.min_error = s.error.minCoeff();
    s.max_error = s.error.maxCoeff();
  }
  return report;
}

void print_identification_report(std::ostream &out, const IdentificationReport &r) {
  std::string header = fmt::format("{:<12} {:>8}", "kernel", "true");
  for (const auto &m : r.methods)
    header += fmt::format(" | {:>9} {:>9}", m.method + " H*", "E");
  fmt::print(out, "{}\n", header);
  for (std::size_t k = 0; k < r.kernel_names.size(); ++k) {
    std::string row = fmt::format("{:<12} {:>8.4g}", r.kernel_names[k], r.truth[k]);
    for (const auto &m : r.methods)
      row += fmt::format(" | {:>9.4f} {:>9.2e}", m.mean_kernels[k], m.error[k]);
    fmt::print(out, "{}\n", row);
  }
  fmt::print(out, "\n{:<10} {:>11} {:>11} {:>11} {:>15} {:>12} {:>9}\n", "method", "mean |E|",
             "min |E|", "max |E|", "mean run |err|", "mean fitness", "ms/run");
  for (const auto &m : r.methods)
    fmt::print(out, "{:<10} {:>11.3e} {:>11.3e} {:>11.3e} {:>15.3e} {:>12.3e} {:>9.2f}\n", m.method,
               m.mean_error, m.min_error, m.max_error, m.mean_run_error, m.mean_fitness,
               m.milliseconds_per_run);
}

void write_identification_report(const IdentificationReport &r, const std::filesystem::path &dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("cannot create output directory '{}': {}", dir.string(), ec.message()));
  sim::AtomicOutputFile table(dir / "table1.csv");
  table.stream() << "kernel,true";
  for (const auto &m : r.methods)
    fmt::print(table.stream(), ",{0}_H,{0}_E", m.method);
  table.stream() << '\n';
  for (std::size_t k = 0; k < r.kernel_names.size(); ++k) {
    fmt::print(table.stream(), "\"{}\",{}", r.kernel_names[k], r.truth[k]);
    for (const auto &m : r.methods)
      fmt::print(table.stream(), ",{},{}", m.mean_kernels[k], m.error[k]);
    table.stream() << '\n';
  }
  table.commit();
  sim::AtomicOutputFile summary(dir / "summary.csv");
  summary.stream()
      << "method,mean_error,min_error,max_error,mean_run_error,mean_fitness,ms_per_run\n";
  for (const auto &m : r.methods)
    fmt::print(summary.stream(), "{},{},{},{},{},{},{}\n", m.method, m.mean_error, m.min_error,
               m.max_error, m.mean_run_error, m.mean_fitness, m.milliseconds_per_run);
  summary.commit();
}

} // namespace chaostrack::scenarios
