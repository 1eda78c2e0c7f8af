// Two sweep folders compared point by point, with the seed-level test.
#include "chaostrack/report/sweep_compare.hpp"

#include "chaostrack/metrics/seed_tests.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

namespace chaostrack::report {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<fs::path> results_files(const fs::path &folder) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    return out;
  for (const auto &entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name.rfind("results", 0) == 0 &&
        entry.path().extension() == ".jsonl")
      out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string number(double v) { return fmt::format("{:g}", v); }

// Where a case stands: its scenario and setting, and its sigma.
std::string where(const json &j) {
  std::string s = j.at("scenario").get<std::string>();
  for (const auto &[key, label] :
       {std::pair{"outlier_rate", " outliers="}, std::pair{"dropout", " dropout="},
        std::pair{"detection_probability", " Pd="}, std::pair{"delay", " delay="}})
    if (const auto it = j.find(key); it != j.end() && it->is_number())
      s += label + number(it->get<double>()) + (std::string(key) == "delay" ? " s" : "");
  return s + " sigma=" + number(j.at("sigma").get<double>());
}

// (where, predictor, horizon) -> seed -> the case's 3-D RMSE there.
using Points = std::map<std::tuple<std::string, std::string, int>, std::map<std::uint64_t, double>>;

Points read_points(const fs::path &folder) {
  const auto files = results_files(folder);
  if (files.empty())
    throw std::invalid_argument(
        fmt::format("{} is not a sweep's folder: it has no results*.jsonl", folder.string()));
  Points points;
  for (const auto &file : files) {
    std::ifstream in(file);
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
      if (line.empty())
        continue;
      try {
        const json j = json::parse(line);
        if (j.contains("schema")) {
          if (j.at("schema") != "chaostrack.sweep/1")
            throw std::invalid_argument(
                fmt::format("schema {} is not chaostrack.sweep/1", j.at("schema").dump()));
          continue;
        }
        if (j.at("status") != "ok")
          continue;
        const std::string at = where(j), predictor = j.at("predictor").get<std::string>();
        const auto seed = j.at("seed").get<std::uint64_t>();
        for (const auto &h : j.at("horizons"))
          if (h.at("scored").get<std::size_t>() > 0 && h.at("rmse_3d").is_number())
            points[{at, predictor, h.at("horizon").get<int>()}][seed] =
                h.at("rmse_3d").get<double>();
      } catch (const std::invalid_argument &) {
        throw;
      } catch (const std::exception &e) {
        throw std::invalid_argument(
            fmt::format("{}:{}: not a sweep's result line: {}", file.string(), number, e.what()));
      }
    }
  }
  return points;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string metric_name(int horizon) {
  return horizon == 1 ? "rmse_3d" : fmt::format("rmse_3d@h{}", horizon);
}

} // namespace

bool is_sweep_folder(const fs::path &folder) { return !results_files(folder).empty(); }

CompareReport compare_sweeps(const fs::path &now_dir, const fs::path &base_dir,
                             const CompareOptions &o) {
  o.validate();
  std::set<std::string> wanted(o.metrics.begin(), o.metrics.end());
  for (const auto &m : wanted)
    if (m.rfind("rmse_3d", 0) != 0 || (m != "rmse_3d" && m.rfind("rmse_3d@h", 0) != 0))
      throw std::invalid_argument(fmt::format(
          "a sweep compares rmse_3d at its horizons (rmse_3d, rmse_3d@hN), not '{}'", m));
  const Points now = read_points(now_dir), base = read_points(base_dir);
  CompareReport report;
  report.allow_missing = o.allow_missing;
  std::set<std::tuple<std::string, std::string, int>> keys;
  for (const auto &[k, v] : base)
    keys.insert(k);
  for (const auto &[k, v] : now)
    keys.insert(k);
  for (const auto &key : keys) {
    const auto &[at, predictor, horizon] = key;
    if (!wanted.empty() && !wanted.count(metric_name(horizon)))
      continue;
    CompareRow row;
    row.scenario = at;
    row.predictor = predictor;
    row.metric = metric_name(horizon);
    const auto b = base.find(key), n = now.find(key);
    const auto values = [](const std::map<std::uint64_t, double> &m) {
      std::vector<double> v;
      for (const auto &[seed, x] : m)
        v.push_back(x);
      return v;
    };
    if (b != base.end())
      row.base = median(values(b->second));
    if (n != now.end())
      row.now = median(values(n->second));
    if (!row.base || !row.now) {
      row.status = row.base ? ChangeStatus::only_base : ChangeStatus::only_new;
      report.rows.push_back(row);
      continue;
    }
    row.change = *row.base != 0 ? (*row.now - *row.base) / std::abs(*row.base) : 0.0;
    // The same seeds on both sides, paired.
    std::vector<double> mine, theirs;
    for (const auto &[seed, x] : n->second)
      if (const auto it = b->second.find(seed); it != b->second.end() && x > 0 && it->second > 0) {
        mine.push_back(x);
        theirs.push_back(it->second);
      }
    const auto test = metrics::seed_test(mine, theirs);
    const bool beyond_up = *row.now > *row.base + o.tolerance * std::abs(*row.base) + o.absolute;
    const bool beyond_down = *row.now < *row.base - o.tolerance * std::abs(*row.base) - o.absolute;
    if (!test || test->seeds < 5 || test->identical) {
      row.note = !test || test->seeds < 5
                     ? fmt::format("too few common seeds to tell ({} < 5)", mine.size())
                     : "every seed gave the same ratio (the seeds do not vary what tells these "
                       "apart): no test";
      row.status = beyond_up || beyond_down ? ChangeStatus::unmeasured : ChangeStatus::same;
    } else {
      row.note = fmt::format("{} seeds, ratio {:.4g}, t p = {:.3g}", test->seeds, test->rmse_ratio,
                             test->t_p_value);
      const bool supported = test->t_p_value < 0.05;
      if (beyond_up && supported && test->mean_log_ratio > 0)
        row.status = ChangeStatus::regressed;
      else if (beyond_down && supported && test->mean_log_ratio < 0)
        row.status = ChangeStatus::improved;
    }
    report.rows.push_back(row);
  }
  return report;
}

} // namespace chaostrack::report
