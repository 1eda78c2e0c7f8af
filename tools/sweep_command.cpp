// chaostrack sweep: noise sweeps (chaostrack/scenarios/sweeps/sweep.hpp).
// Threads on one machine, --shard i/N for a batch scheduler, and, when built
// with OpenMPI and started by mpirun, one shard per rank merged by rank 0.
#include "cli_common.hpp"

#include "chaostrack/render/sweep_plots.hpp"
#include "chaostrack/scenarios/sweeps/sweep.hpp"

#include <boost/program_options.hpp>
#include <fmt/format.h>
#ifdef CHAOSTRACK_HAVE_MPI
#include <mpi.h>
#endif
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <thread>
#include <tuple>

namespace po = boost::program_options;
namespace fs = std::filesystem;
using namespace chaostrack::scenarios;

namespace chaostrack::cli {
namespace {

std::string duration(double seconds) {
  if (!std::isfinite(seconds))
    return "?";
  const long s = std::lround(seconds);
  return s >= 3600 ? fmt::format("{}h{:02}m", s / 3600, s / 60 % 60)
         : s >= 60 ? fmt::format("{}m{:02}s", s / 60, s % 60)
                   : fmt::format("{}s", s);
}

// A bar with rate and ETA on a terminal; a plain line every 5 % or 10 s otherwise.
class ProgressReport {
public:
  explicit ProgressReport(std::string name) : name_(std::move(name)), tty_(::isatty(2) == 1) {}
  void operator()(const SweepProgress &p) {
    if (first_) {
      first_ = false;
      start_done_ = p.done;
    }
    const int now = p.done - start_done_;
    const double rate = p.elapsed_seconds > 0 ? now / p.elapsed_seconds : 0;
    const double eta = p.done == p.total ? 0.0 : p.eta_seconds.value_or(NAN);
    const double fraction = p.total ? static_cast<double>(p.done) / p.total : 1;
    const std::string failed = p.failed ? fmt::format(", {} failed", p.failed) : "";
    if (tty_) {
      const auto t = std::chrono::steady_clock::now();
      if (p.done != p.total && t - last_ < std::chrono::milliseconds(100))
        return;
      last_ = t;
      const int width = 30, full = static_cast<int>(fraction * width);
      std::cerr << fmt::format("\r[{}{}] {}/{} {:5.1f}% {:.2f} cases/s ETA {}{}   ",
                               std::string(full, '#'), std::string(width - full, '.'), p.done,
                               p.total, 100 * fraction, rate, duration(eta), failed)
                << (p.done == p.total ? "\n" : "") << std::flush;
    } else if (p.done == p.total || fraction >= next_fraction_ ||
               p.elapsed_seconds >= next_seconds_) {
      next_fraction_ = fraction + 0.05;
      next_seconds_ = p.elapsed_seconds + 10;
      std::cerr << fmt::format("sweep {}: {}/{} cases ({:.0f}%), {:.2f} cases/s, ETA {}{}\n", name_,
                               p.done, p.total, 100 * fraction, rate, duration(eta), failed);
    }
  }

private:
  std::string name_;
  bool tty_;
  bool first_ = true;
  int start_done_ = 0;
  double next_fraction_ = 0, next_seconds_ = 0;
  std::chrono::steady_clock::time_point last_{};
};

struct Settings {
  std::string file, out, shard, junit, summary_md;
  int threads = 0, limit = 0;
  bool merge = false, plots = true;
};

// Summary, plots and the printed table from all results so far; the
// expectations once every case is done.
int finish(const Sweep &sweep, const std::vector<CaseResult> &results, const fs::path &dir,
           const Settings &settings) {
  const bool plots = settings.plots;
  const auto summary = summarise_sweep(sweep, results);
  write_sweep_summary(summary, dir);
  if (plots)
    render::write_sweep_plots(summary, dir);
  std::cout << sweep_summary_markdown(summary)
            << fmt::format("\n-> {0}/results.jsonl, {0}/summary.md, {0}/summary.csv{1}\n",
                           dir.string(), plots ? ", plots *.png" : "");
  if (summary.completed < summary.cases)
    std::cout << fmt::format("{} of {} cases done: run the same command again to continue\n",
                             summary.completed, summary.cases);
  CiOutputs ci;
  ci.title = sweep.name;
  ci.description = sweep.description;
  ci.folder = dir;
  ci.tables = {"summary.csv"};
  ci.table_markdown = sweep_summary_markdown(summary);
  if (summary.completed == summary.cases)
    ci.outcomes = evaluate_expectations(sweep, summary);
  else if (!sweep.expect.empty())
    std::cout << "expectations are checked once every case is done\n";
  for (const auto &c : summary.curves) {
    int runs = 0, failed = 0;
    for (const auto &p : c.points)
      runs += p.runs, failed += p.failed;
    ci.runs.emplace_back(c.scenario + " " + c.predictor,
                         failed ? fmt::format("{} of {} cases failed", failed, runs) : "");
  }
  ci.junit = settings.junit;
  ci.summary_md = settings.summary_md;
  const int expectations = write_ci_outputs(ci);
  if (summary.failed > 0) {
    std::cerr << fmt::format("chaostrack sweep: {} case(s) failed (their messages are in "
                             "{}/results.jsonl)\n",
                             summary.failed, dir.string());
    return kExitFailure;
  }
  return expectations;
}

int merge(const Sweep &sweep, const fs::path &dir, const Settings &settings) {
  const auto files = shard_results_files(dir);
  if (files.empty())
    throw std::invalid_argument(
        fmt::format("no shard results (results.shard-I-of-N.jsonl) in {}", dir.string()));
  const auto results = merge_sweep_results(sweep, files, dir / "results.jsonl");
  std::cout << fmt::format("merged {} shard file(s): {} of {} cases\n", files.size(),
                           results.size(), sweep.cases.size());
  return finish(sweep, results, dir, settings);
}

int run_local(const Settings &s, const Sweep &sweep, const fs::path &dir, int shard_index,
              int shard_count, bool show_progress) {
  const bool sharded = shard_count > 1;
  SweepResults results(sharded ? shard_results_file(dir, shard_index, shard_count)
                               : dir / "results.jsonl",
                       sweep, shard_index, shard_count);
  SweepRunOptions o;
  o.threads = s.threads;
  o.shard_index = shard_index;
  o.shard_count = shard_count;
  o.limit = s.limit;
  ProgressReport report(sweep.name);
  if (show_progress)
    o.progress = [&](const SweepProgress &p) { report(p); };
  run_sweep(sweep, results, o);
  if (sharded) {
    int failed = 0;
    for (const auto &r : results.results())
      failed += r.ok ? 0 : 1;
    std::cout << fmt::format("shard {}/{}: {} of {} cases done, {} failed -> {}\n", shard_index,
                             shard_count, results.results().size(),
                             shard_cases(sweep, shard_index, shard_count).size(), failed,
                             shard_results_file(dir, shard_index, shard_count).string());
    return failed ? kExitFailure : kExitOk;
  }
  return finish(sweep, results.results(), dir, s);
}

#ifdef CHAOSTRACK_HAVE_MPI
int mpi_size_from_environment() {
  for (const char *v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char *s = std::getenv(v))
      return std::atoi(s);
  return 0;
}

// One shard per rank; every rank's status is shared, and rank 0 merges.
int run_mpi(const Settings &s) {
  MPI_Init(nullptr, nullptr);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  Settings local = s;
  if (local.threads == 0) { // share the machine between the ranks on it
    const char *per_node = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE");
    const int ranks_here = per_node ? std::max(1, std::atoi(per_node)) : 1;
    local.threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / ranks_here);
  }
  std::optional<Sweep> sweep;
  fs::path dir;
  int status = report_errors(fmt::format("sweep (rank {} of {})", rank, size), [&] {
    if (!s.shard.empty())
      throw std::invalid_argument("--shard and mpirun do not mix: under MPI each rank is a shard");
    sweep = load_sweep(s.file);
    dir = s.out.empty() ? fs::path("results") / sweep->name : fs::path(s.out);
    return run_local(local, *sweep, dir, rank, size, rank == 0);
  });
  int worst = 0;
  MPI_Allreduce(&status, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (rank == 0 && worst != kExitBadInput && sweep)
    worst = std::max(worst, report_errors("sweep", [&] { return merge(*sweep, dir, s); }));
  MPI_Bcast(&worst, 1, MPI_INT, 0, MPI_COMM_WORLD);
  MPI_Finalize();
  return worst;
}
#endif

} // namespace

int sweep_command(const std::vector<std::string> &args) {
  Settings s;
  std::vector<std::string> plugins, python_files;
  po::options_description d(
      "chaostrack sweep SWEEP.yaml [options]\n"
      "chaostrack sweep merge SWEEP.yaml [--out DIR]\n\n"
      "Runs every case of a noise sweep (format: scenarios/README.md) into DIR/results.jsonl,\n"
      "resuming what an earlier run (even one killed) left, then writes summary.md,\n"
      "summary.csv, plots and index.html, and checks the sweep's expectations. With --shard i/N "
      "only the cases with id mod N = i run, into\n"
      "DIR/results.shard-i-of-N.jsonl; 'sweep merge' joins the shards and writes the summary.\n"
#ifdef CHAOSTRACK_HAVE_MPI
      "Under mpirun each rank runs one shard and rank 0 merges.\n"
#endif
      + std::string(kExitCodesHelp) + "\nOptions");
  d.add_options()("help,h", "show this help")("out", po::value(&s.out),
                                              "output directory (default results/<sweep name>)")(
      "threads", po::value(&s.threads), "cases at a time (default: one per core)")(
      "shard", po::value(&s.shard), "run slice i of N (0 <= i < N), e.g. 3/8")(
      "limit", po::value(&s.limit), "stop after this many new cases (a rerun continues)")(
      "no-plots", "no PNG plots")("plugin", po::value(&plugins)->composing(), kPluginHelp)(
      "python", po::value(&python_files)->composing(),
      kPythonHelp)("junit", po::value(&s.junit), kJunitHelp)("summary-md", po::value(&s.summary_md),
                                                             kSummaryHelp);
  std::vector<std::string> positional_args;
  po::options_description hidden;
  hidden.add_options()("args", po::value(&positional_args));
  po::options_description all;
  all.add(d).add(hidden);
  po::positional_options_description positional;
  positional.add("args", -1);
  po::variables_map vm;
  int shard_index = 0, shard_count = 1;
  try {
    po::store(po::command_line_parser(args).options(all).positional(positional).run(), vm);
    po::notify(vm);
    if (vm.count("help")) {
      std::cout << d << '\n';
      return kExitOk;
    }
    if (!positional_args.empty() && positional_args[0] == "merge") {
      s.merge = true;
      positional_args.erase(positional_args.begin());
    }
    if (positional_args.size() != 1)
      throw po::error("needs exactly one SWEEP.yaml");
    s.file = positional_args[0];
    if (vm.count("threads") && s.threads < 1)
      throw po::error(fmt::format("--threads must be >= 1, got {}", s.threads));
    if (vm.count("limit") && s.limit < 1)
      throw po::error(fmt::format("--limit must be >= 1, got {}", s.limit));
    if (!s.shard.empty()) {
      const auto shard = parse_shard(s.shard);
      if (!shard)
        throw po::error(fmt::format("--shard must be i/N, got '{}'", s.shard));
      std::tie(shard_index, shard_count) = *shard;
      if (shard_count < 1 || shard_index >= shard_count)
        throw po::error(fmt::format("--shard {}: need 0 <= i < N", s.shard));
    }
    s.plots = !vm.count("no-plots");
  } catch (const po::error &e) {
    std::cerr << "chaostrack sweep: " << option_error(e, d) << " (see --help)\n";
    return kExitBadInput;
  }
  // Every rank loads them (under mpirun each rank is this process).
  std::shared_ptr<void> python;
  if (const int status = report_errors("sweep", [&] {
        load_plugins(plugins);
        python = load_python_files(python_files);
        return kExitOk;
      }))
    return status;
#ifdef CHAOSTRACK_HAVE_MPI
  if (!s.merge && mpi_size_from_environment() > 1)
    return run_mpi(s);
#endif
  return report_errors("sweep", [&] {
    const Sweep sweep = load_sweep(s.file);
    const fs::path dir = s.out.empty() ? fs::path("results") / sweep.name : fs::path(s.out);
    if (s.merge)
      return merge(sweep, dir, s);
    return run_local(s, sweep, dir, shard_index, shard_count, true);
  });
}

} // namespace chaostrack::cli
