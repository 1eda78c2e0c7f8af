// The sweep's results file (JSONL, schema chaostrack.sweep/1): a header line
// naming the sweep, its fingerprint and shard, then one line per case.
#include "chaostrack/scenarios/sweeps/sweep.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

namespace chaostrack::scenarios {
namespace {

constexpr const char *kSchema = "chaostrack.sweep/1";

// NaN (not scored) as null, every other value in full: a summary of a resumed
// sweep, read back from this file, is then the summary of a fresh one.
nlohmann::json series_json(const std::vector<double> &series) {
  auto out = nlohmann::json::array();
  for (double v : series)
    out.push_back(std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v));
  return out;
}

nlohmann::json header(const Sweep &s, int shard_index, int shard_count) {
  return {{"schema", kSchema},
          {"sweep", s.name},
          {"fingerprint", s.fingerprint},
          {"cases", s.cases.size()},
          {"shard", {shard_index, shard_count}}};
}

nlohmann::json to_json(const Sweep &s, const CaseResult &r) {
  const SweepCase &c = s.cases.at(r.id);
  nlohmann::json j = {{"case", r.id},
                      {"scenario", s.scenarios.at(c.scenario).name},
                      {"predictor", s.predictors.at(c.predictor).spec.display_name()},
                      {"sigma", c.sigma},
                      {"outlier_rate", c.outlier_rate ? nlohmann::json(*c.outlier_rate) : nullptr},
                      {"dropout", c.dropout ? nlohmann::json(*c.dropout) : nullptr},
                      {"seed", c.seed},
                      {"status", r.ok ? "ok" : "failed"}};
  if (c.detection_probability) // only where swept: older files read as they were
    j["detection_probability"] = *c.detection_probability;
  if (c.delay)
    j["delay"] = *c.delay;
  if (c.clutter_rate)
    j["clutter_rate"] = *c.clutter_rate;
  if (!c.association.empty())
    j["association"] = c.association;
  if (r.ok && r.tracking) {
    const auto &t = *r.tracking;
    j["tracking"] = {{"gospa", t.gospa},
                     {"gospa_missed", t.gospa_missed},
                     {"gospa_false", t.gospa_false},
                     {"ospa", t.ospa},
                     {"track_breaks", t.track_breaks},
                     {"id_switches", t.id_switches},
                     {"false_tracks", t.false_tracks}};
  }
  if (r.ok) {
    // Metrics of no scored sample are null, never a perfect 0.
    const auto scored = [](std::size_t n, double v) {
      return n ? nlohmann::json(v) : nlohmann::json(nullptr);
    };
    j["rmse_3d"] = scored(r.scored, r.rmse_3d);
    j["max_3d"] = scored(r.scored, r.max_3d);
    j["fraction_above"] = scored(r.scored, r.fraction_above);
    j["rmse"] = nlohmann::json::array();
    for (double v : r.rmse)
      j["rmse"].push_back(scored(r.scored, v));
    j["scored"] = r.scored;
    j["measurement_error"] = r.measurement_error;
    j["horizons"] = nlohmann::json::array();
    for (const auto &h : r.horizons)
      j["horizons"].push_back(
          {{"horizon", h.horizon},
           {"rmse_3d", scored(h.scored, h.rmse_3d)},
           {"max_3d", scored(h.scored, h.max_3d)},
           {"scored", h.scored},
           {"nees", h.nees ? nlohmann::json(*h.nees) : nullptr},
           {"coverage_95", h.coverage_95 ? nlohmann::json(*h.coverage_95) : nullptr},
           {"sharpness_95", h.sharpness_95 ? nlohmann::json(*h.sharpness_95) : nullptr},
           {"whole_space_share",
            h.whole_space_share ? nlohmann::json(*h.whole_space_share) : nullptr},
           {"nees_series", series_json(h.nees_series)}});
    j["axes"] = r.axes;
    j["step_us"] = r.step_us;
  } else {
    j["error"] = r.error;
  }
  j["seconds"] = r.seconds;
  return j;
}

// One result line; throws std::runtime_error saying what is wrong.
CaseResult from_json(const Sweep &s, const nlohmann::json &j) {
  CaseResult r;
  r.id = j.at("case").get<int>();
  if (r.id < 0 || r.id >= static_cast<int>(s.cases.size()))
    throw std::runtime_error(fmt::format("case {} is not in this sweep", r.id));
  const SweepCase &c = s.cases[r.id];
  if (j.at("seed").get<std::uint64_t>() != c.seed || j.at("sigma").get<double>() != c.sigma)
    throw std::runtime_error(fmt::format("case {} does not match this sweep's case", r.id));
  const std::string status = j.at("status").get<std::string>();
  if (status != "ok" && status != "failed")
    throw std::runtime_error(fmt::format("status '{}' is neither ok nor failed", status));
  r.ok = status == "ok";
  const auto number = [&](const char *key) {
    return j.at(key).is_null() ? std::nan("") : j.at(key).get<double>();
  };
  if (r.ok) {
    r.rmse_3d = number("rmse_3d");
    r.max_3d = number("max_3d");
    r.fraction_above = number("fraction_above");
    if (const auto it = j.find("measurement_error"); it != j.end()) // absent in older files
      r.measurement_error = it->get<double>();
    for (const auto &v : j.at("rmse"))
      r.rmse.push_back(v.is_null() ? std::nan("") : v.get<double>());
    r.scored = j.at("scored").get<std::size_t>();
    for (const auto &h : j.at("horizons")) {
      HorizonResult hr;
      hr.horizon = h.at("horizon").get<int>();
      const auto value = [&](const char *key) {
        return h.at(key).is_null() ? std::nan("") : h.at(key).get<double>();
      };
      hr.rmse_3d = value("rmse_3d");
      hr.max_3d = value("max_3d");
      hr.scored = h.at("scored").get<std::size_t>();
      if (!h.at("nees").is_null())
        hr.nees = h.at("nees").get<double>();
      if (!h.at("coverage_95").is_null())
        hr.coverage_95 = h.at("coverage_95").get<double>();
      for (const auto &[key, field] :
           {std::pair{"sharpness_95", &HorizonResult::sharpness_95},
            std::pair{"whole_space_share", &HorizonResult::whole_space_share}})
        if (const auto it = h.find(key); it != h.end() && !it->is_null())
          hr.*field = it->get<double>();
      if (const auto it = h.find("nees_series"); it != h.end()) // absent before it was written
        for (const auto &v : *it)
          hr.nees_series.push_back(v.is_null() ? std::nan("") : v.get<double>());
      r.horizons.push_back(hr);
    }
    r.step_us = number("step_us");
    r.axes = j.value("axes", 3);
    if (const auto it = j.find("tracking"); it != j.end()) {
      TrackingCaseResult t;
      t.gospa = it->at("gospa").get<double>();
      t.gospa_missed = it->at("gospa_missed").get<double>();
      t.gospa_false = it->at("gospa_false").get<double>();
      t.ospa = it->at("ospa").get<double>();
      t.track_breaks = it->at("track_breaks").get<double>();
      t.id_switches = it->at("id_switches").get<double>();
      t.false_tracks = it->at("false_tracks").get<double>();
      r.tracking = t;
    }
  } else {
    r.error = j.at("error").get<std::string>();
  }
  r.seconds = number("seconds");
  return r;
}

struct Parsed {
  std::vector<CaseResult> results;
  std::size_t complete_bytes = 0; // up to the end of the last complete line
  bool torn = false;              // a last line without its newline
  nlohmann::json header;
};

// Reads a results file; throws ScenarioError for a foreign or corrupt one.
Parsed parse(const std::filesystem::path &path, const Sweep &s, const std::string &text) {
  const std::string where = path.string();
  Parsed p;
  std::size_t pos = 0, line = 0;
  std::set<int> seen;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    ++line;
    if (end == std::string::npos) { // a killed writer's last line
      p.torn = true;
      break;
    }
    const std::string row = text.substr(pos, end - pos);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(row);
    } catch (const nlohmann::json::exception &) {
      throw ScenarioError(fmt::format("{}:{}: not a results line (corrupt file?); refusing to "
                                      "touch it",
                                      where, line));
    }
    if (line == 1) {
      if (!j.is_object() || j.value("schema", "") != kSchema)
        throw ScenarioError(fmt::format("{}:1: not a chaostrack sweep results file (schema {}); "
                                        "refusing to touch it",
                                        where, kSchema));
      if (j.value("fingerprint", "") != s.fingerprint || j.value("sweep", "") != s.name)
        throw ScenarioError(fmt::format(
            "{}:1: written by another sweep ('{}', fingerprint {}; this is '{}', {}); refusing "
            "to touch it: move it away or choose another --out",
            where, j.value("sweep", "?"), j.value("fingerprint", "?"), s.name, s.fingerprint));
      p.header = j;
    } else {
      try {
        CaseResult r = from_json(s, j);
        if (!seen.insert(r.id).second)
          throw std::runtime_error(fmt::format("case {} appears twice", r.id));
        p.results.push_back(std::move(r));
      } catch (const std::exception &e) {
        throw ScenarioError(
            fmt::format("{}:{}: {}; refusing to touch the file", where, line, e.what()));
      }
    }
    pos = end + 1;
    p.complete_bytes = pos;
  }
  return p;
}

std::string read_all(const std::filesystem::path &path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ScenarioError(fmt::format("{}: cannot read the results file", path.string()));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_all(int fd, const std::string &data, const std::filesystem::path &path) {
  std::size_t written = 0;
  while (written < data.size()) {
    const ssize_t n = ::write(fd, data.data() + written, data.size() - written);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
      throw std::runtime_error(
          fmt::format("{}: cannot write results: {}", path.string(), std::strerror(errno)));
    written += static_cast<std::size_t>(n);
  }
}

} // namespace

struct SweepResults::Impl {
  std::filesystem::path path;
  const Sweep *sweep = nullptr;
  int fd = -1;
  std::mutex mutex;
  std::set<int> done;
};

SweepResults::SweepResults(const std::filesystem::path &path, const Sweep &sweep, int shard_index,
                           int shard_count)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->sweep = &sweep;
  std::error_code ec;
  if (path.has_parent_path())
    std::filesystem::create_directories(path.parent_path(), ec);
  if (ec)
    throw std::runtime_error(fmt::format("cannot create output directory '{}': {}",
                                         path.parent_path().string(), ec.message()));
  const bool exists = std::filesystem::exists(path);
  std::size_t keep = 0;
  bool fresh = true;
  if (exists && std::filesystem::file_size(path) > 0) {
    const std::string text = read_all(path);
    const Parsed p = parse(path, sweep, text);
    if (p.header.is_null()) { // no complete line: only a torn header of ours may be replaced
      const std::string ours = header(sweep, shard_index, shard_count).dump();
      if (ours.compare(0, text.size(), text) != 0)
        throw ScenarioError(fmt::format("{}: not a chaostrack sweep results file; refusing to "
                                        "touch it",
                                        path.string()));
      keep = 0;
    } else {
      const auto shard = p.header.value("shard", nlohmann::json::array({0, 1}));
      if (shard != nlohmann::json::array({shard_index, shard_count}))
        throw ScenarioError(fmt::format("{}:1: holds shard {} of this sweep, not {}/{}; refusing "
                                        "to touch it",
                                        path.string(), shard.dump(), shard_index, shard_count));
      results_ = p.results;
      keep = p.complete_bytes;
      fresh = false;
    }
  }
  impl_->fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (impl_->fd < 0)
    throw std::runtime_error(
        fmt::format("{}: cannot open for writing: {}", path.string(), std::strerror(errno)));
  if (::ftruncate(impl_->fd, static_cast<off_t>(keep)) != 0) // cut a torn last line
    throw std::runtime_error(
        fmt::format("{}: cannot truncate: {}", path.string(), std::strerror(errno)));
  if (fresh)
    write_all(impl_->fd, header(sweep, shard_index, shard_count).dump() + "\n", path);
  for (const auto &r : results_)
    impl_->done.insert(r.id);
}

SweepResults::~SweepResults() {
  if (impl_ && impl_->fd >= 0)
    ::close(impl_->fd);
}

bool SweepResults::done(int id) const { return impl_->done.count(id) != 0; }

void SweepResults::append(const CaseResult &r) {
  const std::string line = to_json(*impl_->sweep, r).dump() + "\n";
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (!impl_->done.insert(r.id).second)
    return;                                // never twice
  write_all(impl_->fd, line, impl_->path); // one write per line: a kill tears at most the last
  results_.push_back(r);
}

std::vector<CaseResult> read_sweep_results(const std::filesystem::path &path, const Sweep &sweep) {
  return parse(path, sweep, read_all(path)).results;
}

std::vector<CaseResult> merge_sweep_results(const Sweep &sweep,
                                            const std::vector<std::filesystem::path> &files,
                                            const std::filesystem::path &out) {
  std::map<int, CaseResult> all;
  std::map<int, std::string> from;
  std::optional<int> count;
  if (std::filesystem::exists(out) && std::filesystem::file_size(out) > 0) // refuses a foreign one
    for (auto &r : parse(out, sweep, read_all(out)).results)
      all[r.id] = std::move(r); // an earlier merge: the shards' lines replace its own
  for (const auto &f : files) {
    const Parsed p = parse(f, sweep, read_all(f));
    if (p.header.is_null())
      continue;
    const int n = p.header.value("shard", nlohmann::json::array({0, 1}))[1].get<int>();
    if (count && *count != n)
      throw ScenarioError(
          fmt::format("{}: a split into {} shards, the others into {}", f.string(), n, *count));
    count = n;
    for (const auto &r : p.results) {
      if (from.count(r.id))
        throw ScenarioError(fmt::format("{}: case {} is also in {}", f.string(), r.id, from[r.id]));
      all[r.id] = r;
      from[r.id] = f.string();
    }
  }
  // Written whole under a temporary name, then renamed: never half a file.
  const std::filesystem::path partial = out.string() + ".partial";
  {
    std::ofstream o(partial, std::ios::binary | std::ios::trunc);
    if (!o)
      throw std::runtime_error(fmt::format("{}: cannot write", partial.string()));
    o << header(sweep, 0, 1).dump() << '\n';
    for (const auto &[id, r] : all)
      o << to_json(sweep, r).dump() << '\n';
    o.flush();
    if (!o)
      throw std::runtime_error(fmt::format("{}: write failed", partial.string()));
  }
  std::filesystem::rename(partial, out);
  std::vector<CaseResult> merged;
  for (auto &[id, r] : all)
    merged.push_back(std::move(r));
  return merged;
}

} // namespace chaostrack::scenarios
