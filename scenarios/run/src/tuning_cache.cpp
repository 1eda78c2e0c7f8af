// A scenario entry's `tune:` carried out before its run, and its cache.
#include "chaostrack/scenarios/run/tuning.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>

namespace chaostrack::scenarios {
namespace {

// FNV-1a, 64 bits: a cache file's name from its key (the key itself is kept
// in the file and compared, so a collision only costs a tuning).
std::uint64_t fnv1a(const std::string &text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text)
    h = (h ^ c) * 1099511628211ULL;
  return h;
}

// Only where asked: the key holds what defines the result but not
// chaostrack's own code, so a cache kept across versions could hold stale
// values.
std::filesystem::path tune_cache_directory() {
  if (const char *d = std::getenv("CHAOSTRACK_TUNE_CACHE"); d && *d)
    return d;
  return {};
}

std::mutex cache_mutex;
std::map<std::string, std::pair<std::string, std::string>> &memory_cache() {
  static std::map<std::string, std::pair<std::string, std::string>> held; // key -> spec, record
  return held;
}

} // namespace

predictor::PredictorSpec tune_for_run(const Scenario &scenario,
                                      const predictor::PredictorSpec &spec,
                                      std::uint64_t scored_seed, std::string &record,
                                      std::optional<int> max_samples) {
  const auto &request = *spec.tune;
  if (std::holds_alternative<CsvSource>(scenario.source))
    throw std::invalid_argument(fmt::format(
        "predictor {}: tune: on a recorded track the run would score the data it was tuned on; "
        "tune with chaostrack tune --split and give the values it finds",
        spec.display_name()));
  if (std::find(request.train_seeds.begin(), request.train_seeds.end(), scored_seed) !=
      request.train_seeds.end())
    throw std::invalid_argument(fmt::format(
        "predictor {}: tune: the training seeds include {}, the seed this run is scored on; "
        "choose seeds disjoint from it",
        spec.display_name(), scored_seed));
  TuneSettings t;
  t.predictor = spec;
  t.predictor.tune.reset();
  t.params = request.params;
  t.objective = request.objective;
  t.train_seeds = request.train_seeds;
  // The run itself is the test: one seed that is not a training seed.
  t.test_seeds = {scored_seed};
  t.algorithm = request.algorithm;
  t.budget = request.budget;
  t.bounds = request.bounds;
  t.max_samples = max_samples;
  // What defines the result: everything but the predictors, expectations,
  // outputs and the seed scored on (the search never sees it).
  Scenario defining = scenario;
  defining.predictors = {spec};
  defining.expect.clear();
  defining.outputs = {};
  defining.seed = 0;
  const std::string key = fmt::format("chaostrack.tune/1 samples {}\n", max_samples.value_or(0)) +
                          save_scenario(defining);
  {
    const std::lock_guard<std::mutex> lock(cache_mutex);
    if (const auto it = memory_cache().find(key); it != memory_cache().end()) {
      record = it->second.second;
      return parse_predictor_spec(it->second.first, "the tune cache");
    }
  }
  const auto dir = tune_cache_directory();
  const auto file =
      dir.empty() ? std::filesystem::path() : dir / fmt::format("{:016x}.json", fnv1a(key));
  if (!file.empty() && std::filesystem::exists(file)) {
    try {
      std::ifstream in(file);
      const auto j = nlohmann::json::parse(in);
      if (j.at("key").get<std::string>() == key) {
        auto tuned = parse_predictor_spec(j.at("predictor").get<std::string>(), file.string());
        record = j.at("record").dump();
        const std::lock_guard<std::mutex> lock(cache_mutex);
        memory_cache()[key] = {j.at("predictor").get<std::string>(), record};
        return tuned;
      }
    } catch (const std::exception &) {
      // an unreadable cache file: tuned again, and written over
    }
  }
  t.validate();
  t.test = false; // the run itself scores the tuned setting on its seed
  const TuneReport report = tune(scenario, t);
  nlohmann::json r;
  r["params"] = request.params;
  r["objective"] = request.objective;
  r["train_seeds"] = request.train_seeds;
  r["algorithm"] = request.algorithm;
  r["evaluations"] = report.evaluations.size();
  r["stop"] = report.stop_reason;
  r["train_objective"] = report.evaluations[report.best].objective;
  for (const auto &p : report.parameters)
    r["values"][p.key] = {{"given", p.start}, {"tuned", p.tuned}};
  record = r.dump();
  const std::string yaml = predictor_yaml(report.tuned);
  {
    const std::lock_guard<std::mutex> lock(cache_mutex);
    memory_cache()[key] = {yaml, record};
  }
  if (!file.empty()) { // written whole or not at all
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    const auto partial = file.string() + fmt::format(".partial-{}", fnv1a(record));
    {
      std::ofstream out(partial);
      out << nlohmann::json{{"key", key}, {"predictor", yaml}, {"record", r}}.dump(1) << '\n';
    }
    std::filesystem::rename(partial, file, ec);
    if (ec)
      std::filesystem::remove(partial, ec);
  }
  return report.tuned;
}

} // namespace chaostrack::scenarios
