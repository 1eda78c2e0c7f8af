// Reading a sweep file and expanding its cases.
#include "chaostrack/scenarios/sweeps/sweep.hpp"

#include "chaostrack/scenarios/file/yaml_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

namespace chaostrack::scenarios {
namespace {

constexpr double kMaxSweepCases = 1e7; // checked before any case is built

constexpr double kInf = std::numeric_limits<double>::infinity();

// FNV-1a, 64 bits: a stable fingerprint across runs, builds and machines
// (std::hash is none of these); no adversary, so no need for a crypto hash.
struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void add(const std::string &s) {
    for (unsigned char c : s)
      h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0xff) * 1099511628211ull; // separator
  }
};

// Every key and value, members' included, into the fingerprint.
void add_parameters(Fnv &f, const predictor::Parameters &parameters) {
  for (const auto &[key, value] : parameters.values()) {
    f.add(key);
    std::visit(
        [&](const auto &v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, std::vector<double>>) {
            for (double x : v)
              f.add(fmt::format("{}", x));
          } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
            for (const auto &x : v)
              f.add(x);
          } else if constexpr (std::is_same_v<T, predictor::ParameterList>) {
            for (const auto &member : v)
              add_parameters(f, member);
          } else {
            f.add(fmt::format("{}", v));
          }
        },
        value);
  }
}

std::vector<double> numbers(const detail::YamlReader &r, const YAML::Node &node,
                            const std::string &what, double lo, double hi, bool hi_open) {
  std::vector<double> v;
  const auto check = [&](const YAML::Node &item) {
    const double x = r.number(item, what);
    if (x < lo || x > hi || (hi_open && x == hi))
      r.fail(item,
             fmt::format("{} {} is out of range [{}, {}{}", what, x, lo, hi, hi_open ? ")" : "]"));
    v.push_back(x);
  };
  if (node.IsSequence()) {
    if (node.size() == 0)
      r.fail(node, fmt::format("{} is an empty list", what));
    for (const auto &item : node)
      check(item);
  } else {
    check(node);
  }
  return v;
}

std::vector<std::uint64_t> read_seeds(const detail::YamlReader &r, const YAML::Node &node) {
  std::vector<std::uint64_t> seeds;
  if (!node)
    return {1};
  if (node.IsMap()) {
    r.expect_map(node, "seeds", {"from", "count"});
    const auto from = r.optional_seed(node, "from").value_or(1);
    const int count = r.whole(node, "count", 1, 1, 1000000);
    for (int k = 0; k < count; ++k)
      seeds.push_back(from + static_cast<std::uint64_t>(k));
    return seeds;
  }
  if (!node.IsSequence() || node.size() == 0)
    r.fail(node, "seeds is a list of seeds or {from: S, count: N}");
  std::set<std::uint64_t> seen;
  for (const auto &item : node) {
    const long long v = r.integer(item, "seed");
    if (v < 0)
      r.fail(item, fmt::format("seed must be >= 0, got {}", v));
    if (!seen.insert(static_cast<std::uint64_t>(v)).second)
      r.fail(item, fmt::format("seed {} is listed twice", v));
    seeds.push_back(static_cast<std::uint64_t>(v));
  }
  return seeds;
}

struct Setting {
  double sigma = 0;
  std::optional<double> outlier_rate, dropout, detection_probability, delay;
  std::optional<double> clutter_rate; // a tracker's scenarios only
  std::string association;
};

// A predictor entry; parameters written `sigma` follow the case's sigma (the
// entry is checked with sigma = 1).
// The node is changed in place (a clone would lose the marks errors point at).
SweepPredictor read_sweep_predictor(const detail::YamlReader &r, YAML::Node item, int axes,
                                    const std::filesystem::path &base) {
  SweepPredictor p;
  if (item.IsMap())
    for (const auto &kv : item)
      if (kv.second.IsScalar() && kv.second.Scalar() == "sigma")
        p.follow_sigma.push_back(kv.first.Scalar());
  for (const auto &key : p.follow_sigma)
    item[key] = 1.0;
  p.spec = detail::read_predictor(r, item, axes, base);
  for (const auto &key : p.follow_sigma)
    p.spec.parameters.set(key, 1.0);
  return p;
}

} // namespace

Sweep load_sweep(const std::filesystem::path &path) {
  const std::string file = path.string();
  const detail::YamlReader r(file);
  const YAML::Node root = detail::load_yaml_map(r, path, "sweep");
  r.expect_map(root, "the sweep",
               {"experiment", "name", "description", "plugins", "scenarios", "predictors", "grid",
                "list", "seeds", "noise", "breakdown_factor", "expect", "vary", "variation"});
  if (r.text(root, "experiment", "") != "sweep")
    r.fail(root, "this file is not a sweep (experiment: sweep)");
  Sweep s;
  s.name = r.text(root, "name", path.stem().string());
  if (s.name.empty() || s.name.find_first_of("/\\") != std::string::npos)
    r.fail(root["name"] ? root["name"] : root,
           "name must be non-empty, without '/' (it names the output folder)");
  s.description = r.text(root, "description", "");
  s.vary = r.choice(root, "vary", s.vary, {"noise", "all"});
  s.variation = read_variation(r, root["variation"]);
  if (root["variation"] && s.vary != "all")
    r.fail(root["variation"], "variation spreads the flights of vary: all; this sweep has vary: "
                              "noise (one flight per scenario)");
  s.plugins = detail::read_plugins(r, root["plugins"], path.parent_path());
  const auto list = root["scenarios"];
  if (!list)
    r.fail(root, "the sweep needs scenarios: a list of scenario files (relative to this file)");
  r.expect_sequence(list, "scenarios");
  if (list.size() == 0)
    r.fail(list, "scenarios is empty");
  std::set<std::string> names;
  for (const auto &item : list) {
    try {
      s.scenarios.push_back(load_scenario(path.parent_path() / r.text(item, "scenario")));
    } catch (const ScenarioError &e) {
      r.fail(item, fmt::format("in the scenario: {}", e.what()));
    }
    if (!names.insert(s.scenarios.back().name).second)
      r.fail(item, fmt::format("scenario '{}' is listed twice", s.scenarios.back().name));
  }
  int axes = scenario_axes(s.scenarios.front());
  for (const auto &sc : s.scenarios)
    if (scenario_axes(sc) != axes && root["predictors"])
      r.fail(list, "with a predictors list, every scenario must have the same number of axes");
  if (const auto preds = root["predictors"]) {
    r.expect_sequence(preds, "predictors");
    if (preds.size() == 0)
      r.fail(preds, "predictors is empty");
    for (const auto &item : preds)
      s.predictors.push_back(read_sweep_predictor(r, item, axes, path.parent_path()));
  } else { // the first scenario's list, for every scenario
    for (const auto &spec : s.scenarios.front().predictors)
      s.predictors.push_back({spec, {}});
  }
  std::set<std::string> labels;
  for (std::size_t i = 0; i < s.predictors.size(); ++i)
    if (!labels.insert(s.predictors[i].spec.display_name()).second)
      r.fail(root["predictors"] ? root["predictors"][i] : list,
             fmt::format("two predictors are called '{}': give them labels",
                         s.predictors[i].spec.display_name()));
  if (const auto noise = root["noise"]) {
    r.expect_map(noise, "noise", {"outlier_scale", "dropout_burst", "sigma_floor"});
    s.outlier_scale = r.bounded(noise, "outlier_scale", s.outlier_scale, 0, kInf);
    s.dropout_burst = r.whole(noise, "dropout_burst", s.dropout_burst, 1, 1000000);
    s.sigma_floor = r.bounded(noise, "sigma_floor", s.sigma_floor, 0, kInf, true);
  }
  s.breakdown_factor = r.bounded(root, "breakdown_factor", s.breakdown_factor, 0, kInf, true);

  std::vector<Setting> settings;
  if (root["grid"] && root["list"])
    r.fail(root["list"], "give either a grid or a list of noise settings, not both");
  if (const auto grid = root["grid"]) {
    r.expect_map(grid, "grid",
                 {"sigma", "outlier_rate", "dropout", "detection_probability", "delay",
                  "clutter_rate", "association"});
    const auto sigma = grid["sigma"] ? numbers(r, grid["sigma"], "sigma", 0, kInf, false)
                                     : std::vector<double>{0.0};
    std::vector<std::optional<double>> outliers{std::nullopt}, dropouts{std::nullopt};
    if (grid["outlier_rate"]) {
      outliers.clear();
      for (double v : numbers(r, grid["outlier_rate"], "outlier_rate", 0, 1, false))
        outliers.push_back(v);
    }
    if (grid["dropout"]) {
      dropouts.clear();
      for (double v : numbers(r, grid["dropout"], "dropout", 0, 1, true))
        dropouts.push_back(v);
    }
    std::vector<std::optional<double>> detections{std::nullopt}, delays{std::nullopt};
    if (grid["detection_probability"]) {
      detections.clear();
      for (double v :
           numbers(r, grid["detection_probability"], "detection_probability", 0, 1, false))
        detections.push_back(v);
    }
    if (grid["delay"]) {
      delays.clear();
      for (double v : numbers(r, grid["delay"], "delay", 0, 86400, false))
        delays.push_back(v);
    }
    std::vector<std::optional<double>> clutters{std::nullopt};
    std::vector<std::string> associations{""};
    if (grid["clutter_rate"]) {
      clutters.clear();
      for (double v : numbers(r, grid["clutter_rate"], "clutter_rate", 0, 1e6, false))
        clutters.push_back(v);
    }
    if (const auto a = grid["association"]) {
      r.expect_sequence(a, "grid association");
      associations.clear();
      for (const auto &item : a) {
        const std::string name = r.text(item, "an association");
        if (name != "nearest" && name != "gnn" && name != "pda" && name != "jpda")
          r.fail(item, fmt::format("association '{}' is not one of nearest, gnn, pda, jpda", name));
        associations.push_back(name);
      }
      if (associations.empty())
        r.fail(a, "grid association is empty");
    }
    // Counted before anything is built (each list alone may be long).
    if (static_cast<double>(outliers.size()) * dropouts.size() * sigma.size() * detections.size() *
            delays.size() * clutters.size() * associations.size() >
        kMaxSweepCases)
      r.fail(grid, fmt::format("the grid's {} x {} x {} x {} x {} noise settings are more than "
                               "{:g} cases",
                               sigma.size(), outliers.size(), dropouts.size(), detections.size(),
                               delays.size(), kMaxSweepCases));
    for (const auto &o : outliers)
      for (const auto &d : dropouts)
        for (const auto &pd : detections)
          for (const auto &delay : delays)
            for (const auto &clutter : clutters)
              for (const auto &association : associations)
                for (double sg : sigma)
                  settings.push_back({sg, o, d, pd, delay, clutter, association});
  } else if (const auto items = root["list"]) {
    r.expect_sequence(items, "list");
    for (const auto &item : items) {
      r.expect_map(item, "a noise setting",
                   {"sigma", "outlier_rate", "dropout", "detection_probability", "delay",
                    "clutter_rate", "association"});
      Setting st;
      st.sigma = r.bounded(item, "sigma", 0, 0, kInf);
      if (item["outlier_rate"])
        st.outlier_rate = r.bounded(item, "outlier_rate", 0, 0, 1);
      if (item["dropout"])
        st.dropout = r.bounded(item, "dropout", 0, 0, 1, false, true);
      if (item["detection_probability"])
        st.detection_probability = r.bounded(item, "detection_probability", 0, 0, 1);
      if (item["delay"])
        st.delay = r.bounded(item, "delay", 0, 0, 86400, sim::Quantity::time);
      if (item["clutter_rate"])
        st.clutter_rate = r.bounded(item, "clutter_rate", 0, 0, 1e6);
      st.association = r.text(item, "association", "");
      if (!st.association.empty())
        st.association = r.choice(item, "association", "", {"nearest", "gnn", "pda", "jpda"});
      settings.push_back(st);
    }
    if (settings.empty())
      r.fail(items, "list is empty");
  } else {
    r.fail(root, "the sweep needs a grid (sigma, outlier_rate, dropout lists) or a list of "
                 "noise settings");
  }
  // With a radar, sigma is its range sigma and the angles scale with it.
  const bool detection = std::any_of(settings.begin(), settings.end(), [](const Setting &st) {
    return st.detection_probability.has_value();
  });
  const bool tracking = std::any_of(settings.begin(), settings.end(), [](const Setting &st) {
    return st.clutter_rate.has_value() || !st.association.empty();
  });
  for (std::size_t i = 0; i < s.scenarios.size(); ++i) {
    const auto &radar = s.scenarios[i].sensor.radar;
    const auto at = root["scenarios"] ? root["scenarios"] : root;
    if (tracking && !s.scenarios[i].tracker)
      r.fail(at, fmt::format("clutter_rate or association is swept, but scenario '{}' has no "
                             "tracker:",
                             s.scenarios[i].name));
    if (s.scenarios[i].tracker && s.vary == "all")
      r.fail(root["vary"], "vary: all is for single-target scenarios; a tracker's sweep varies "
                           "the noise and clutter per seed");
    if (radar && !(radar->range_sigma > 0))
      r.fail(at, fmt::format("scenario '{}' has a radar: the sweep's sigma scales its noise from "
                             "its range_sigma, which must be > 0",
                             s.scenarios[i].name));
    if (detection && !radar)
      r.fail(at, fmt::format("detection_probability is swept, but scenario '{}' has no radar",
                             s.scenarios[i].name));
  }
  const auto seeds = read_seeds(r, root["seeds"]);
  const double cases = static_cast<double>(s.scenarios.size()) * s.predictors.size() *
                       settings.size() * seeds.size();
  if (cases > kMaxSweepCases)
    r.fail(root,
           fmt::format("{} scenarios x {} predictors x {} noise settings x {} seeds make {:g} "
                       "cases, more than {:g}",
                       s.scenarios.size(), s.predictors.size(), settings.size(), seeds.size(),
                       cases, kMaxSweepCases));

  // Seeds innermost, so shards (id mod N) each get every predictor and noise level.
  for (int sc = 0; sc < static_cast<int>(s.scenarios.size()); ++sc)
    for (int p = 0; p < static_cast<int>(s.predictors.size()); ++p)
      for (const auto &st : settings)
        for (auto seed : seeds) {
          SweepCase c;
          c.id = static_cast<int>(s.cases.size());
          c.scenario = sc;
          c.predictor = p;
          c.sigma = st.sigma;
          c.outlier_rate = st.outlier_rate;
          c.dropout = st.dropout;
          c.detection_probability = st.detection_probability;
          c.delay = st.delay;
          c.clutter_rate = st.clutter_rate;
          c.association = st.association;
          c.seed = seed;
          s.cases.push_back(c);
        }
  {
    detail::ExpectationTargets targets{ExpectationContext::sweep, {}, {"x", "y", "z"}, {}, {}};
    for (const auto &p : s.predictors)
      targets.predictors.push_back(p.spec);
    for (const auto &sc : s.scenarios)
      targets.scenario_names.push_back(sc.name);
    s.expect = detail::read_expectations(r, root["expect"], targets);
    for (std::size_t i = 0; i < s.expect.size(); ++i)
      if (const auto sg = s.expect[i].sigma;
          sg && std::none_of(settings.begin(), settings.end(), [&](const Setting &st) {
            return std::abs(st.sigma - *sg) <= 1e-12 * std::max(1.0, *sg);
          }))
        r.fail(root["expect"][i]["sigma"], fmt::format("expect: sigma {} is not swept here", *sg));
  }

  Fnv f;
  f.add("chaostrack.sweep/1");
  f.add("seeds: std::seed_seq"); // predictor seeds derived: older files do not mix in
  f.add(s.name);
  for (auto sc : s.scenarios) {
    sc.expect.clear(); // bounds on results do not decide them
    f.add(save_scenario(sc));
  }
  for (const auto &p : s.predictors) {
    f.add(p.spec.type);
    f.add(p.spec.display_name());
    add_parameters(f, p.spec.parameters);
    for (const auto &k : p.follow_sigma)
      f.add("follow:" + k);
  }
  for (const auto &p : s.plugins)
    f.add("plugin:" + p);
  f.add(fmt::format("{} {} {}", s.outlier_scale, s.dropout_burst, s.sigma_floor));
  for (const auto &c : s.cases) {
    f.add(fmt::format("{} {} {} {} {} {} {}", c.id, c.scenario, c.predictor, c.sigma,
                      c.outlier_rate ? *c.outlier_rate : -1.0, c.dropout ? *c.dropout : -1.0,
                      c.seed));
    if (c.detection_probability || c.delay) // only then: older sweeps keep their fingerprints
      f.add(fmt::format("{} {}", c.detection_probability.value_or(-1.0), c.delay.value_or(-1.0)));
    if (c.clutter_rate || !c.association.empty())
      f.add(fmt::format("tracking {} {}", c.clutter_rate.value_or(-1.0), c.association));
  }
  if (s.vary == "all") { // only then: older sweeps keep their fingerprints
    f.add(fmt::format("vary all {} {} {} {} {}", s.variation.position, s.variation.heading,
                      s.variation.waypoints, s.variation.lorenz, s.variation.track_start));
    for (std::size_t i = 0; i < s.scenarios.size(); ++i)
      if (what_varies(s.scenarios[i], s.variation).empty())
        r.fail(root["vary"], fmt::format("vary: all varies no flight of scenario {} ({}) with "
                                         "these spreads: give a spread in variation",
                                         i + 1, s.scenarios[i].name));
  }
  s.fingerprint = fmt::format("{:016x}", f.h);
  return s;
}

} // namespace chaostrack::scenarios
