// The scenario file: a `predictors:` entry (its type, label, parameters,
// `calibrate:` and `tune:`), and one given on a command line.
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/file/seed_list.hpp"
#include "chaostrack/scenarios/file/yaml_reader.hpp"

#include <fmt/format.h>

#include <cmath>

namespace chaostrack::scenarios {
namespace {

using detail::YamlReader;

// calibrate: false (off), true (on, the defaults) or {coverage, window,
// method, gamma} (on); absent: on where the predictor states no covariance.
predictor::CalibrationSpec read_calibration(const YamlReader &r, const YAML::Node &c) {
  predictor::CalibrationSpec spec;
  if (c.IsScalar()) {
    bool on = false;
    if (!YAML::convert<bool>::decode(c, on))
      r.fail(c, "calibrate is true, false or a map {coverage, window, method, gamma}");
    spec.mode =
        on ? predictor::CalibrationSpec::Mode::always : predictor::CalibrationSpec::Mode::never;
    return spec;
  }
  r.expect_map(c, "calibrate", {"coverage", "window", "method", "gamma"});
  spec.mode = predictor::CalibrationSpec::Mode::always;
  spec.coverage = r.bounded(c, "coverage", spec.coverage, 0, 1, true, true);
  spec.window = r.whole(c, "window", spec.window, 10, 1000000);
  spec.method = r.choice(c, "method", spec.method, {"quantile-tracking", "aci", "agaci"});
  spec.gamma = r.bounded(c, "gamma", spec.gamma, 0, 1, true, true);
  return spec;
}

// tune: {params: [a, b], objective, train_seeds: "101-110" or [101, ...],
// algorithm, budget, bounds: {a: [lo, hi]}}.
predictor::TuneRequest read_tune_request(const YamlReader &r, const YAML::Node &t) {
  r.expect_map(t, "tune", {"params", "objective", "train_seeds", "algorithm", "budget", "bounds"});
  predictor::TuneRequest q;
  if (!t["params"] || !t["params"].IsSequence() || t["params"].size() == 0)
    r.fail(t, "tune needs params: a list of the parameters to tune, e.g. [process_noise]");
  for (const auto &p : t["params"])
    q.params.push_back(r.text(p, "tune params"));
  q.objective = r.text(t, "objective", q.objective);
  if (const auto s = t["train_seeds"]) {
    q.train_seeds.clear();
    if (s.IsSequence()) {
      for (const auto &x : s)
        q.train_seeds.push_back(static_cast<std::uint64_t>(r.integer(x, "a training seed")));
    } else {
      try {
        q.train_seeds = parse_seed_list(r.text(s, "train_seeds"));
      } catch (const std::invalid_argument &e) {
        r.fail(s, std::string("train_seeds: ") + e.what());
      }
    }
  }
  q.algorithm = r.choice(t, "algorithm", q.algorithm,
                         {"bobyqa", "neldermead", "sbplx", "cobyla", "direct", "crs"});
  q.budget = r.whole(t, "budget", q.budget, 1, 100000);
  if (const auto b = t["bounds"]) {
    if (!b.IsMap())
      r.fail(b, "tune bounds is a map {name: [lo, hi]}");
    for (const auto &kv : b) {
      if (!kv.second.IsSequence() || kv.second.size() != 2)
        r.fail(kv.second, "a tune bound is [lo, hi]");
      q.bounds[kv.first.Scalar()] = {r.number(kv.second[0], "a lower bound"),
                                     r.number(kv.second[1], "an upper bound")};
    }
  }
  return q;
}

} // namespace

predictor::PredictorSpec detail::read_predictor(const YamlReader &r, const YAML::Node &item,
                                                int axes, const std::filesystem::path &base) {
  if (!item.IsMap() || !item["type"])
    r.fail(item, "each predictor is a map with a 'type', e.g. {type: cv-kalman}");
  predictor::PredictorSpec spec;
  spec.type = r.text(item["type"], "type");
  if (!predictor::predictor_types().count(spec.type)) {
    std::string list;
    for (const auto &t : predictor::predictor_types())
      list += (list.empty() ? "" : ", ") + t;
    r.fail(item["type"],
           fmt::format("unknown predictor type '{}'{}; known: {}", spec.type,
                       predictor::did_you_mean(spec.type, predictor::predictor_types()), list));
  }
  spec.label = r.text(item, "label", "");
  if (const auto c = item["calibrate"])
    spec.calibrate = read_calibration(r, c);
  if (const auto t = item["tune"])
    spec.tune = read_tune_request(r, t);
  std::vector<std::pair<std::string, YAML::Node>> entries;
  for (const auto &kv : item) {
    const std::string key = kv.first.Scalar();
    if (key == "parameters" && kv.second.IsMap()) {
      for (const auto &inner : kv.second)
        entries.emplace_back("parameters." + inner.first.Scalar(), inner.second);
    } else if (key != "type" && key != "label" && key != "calibrate" && key != "tune") {
      entries.emplace_back(key, kv.second);
    }
  }
  for (const auto &[key, v] : entries) {
    if (v.IsSequence() && v.size() > 0 && v[0].IsMap()) { // member predictors (a mixture's)
      predictor::ParameterList members;
      for (const auto &x : v)
        try {
          members.push_back(predictor::as_member(read_predictor(r, x, axes, base)));
        } catch (const predictor::ParameterError &e) { // calibrate or tune on a member
          r.fail(x, e.what());
        }
      spec.parameters.set(key, members);
      continue;
    }
    if (v.IsSequence()) {
      double d = 0;
      if (v.size() > 0 && !YAML::convert<double>::decode(v[0], d)) { // a list of words
        std::vector<std::string> words;
        for (const auto &x : v)
          words.push_back(r.text(x, key));
        spec.parameters.set(key, words);
        continue;
      }
      std::vector<double> list;
      for (const auto &x : v)
        list.push_back(r.number(x, key));
      spec.parameters.set(key, list);
    } else if (v.IsScalar()) {
      double d = 0;
      bool b = false;
      if (YAML::convert<double>::decode(v, d))
        spec.parameters.set(key, r.number(v, key));
      else if (YAML::convert<bool>::decode(v, b))
        spec.parameters.set(key, b);
      else
        spec.parameters.set(key, v.Scalar());
    } else {
      r.fail(v, fmt::format("predictor parameter '{}' must be a number, boolean, string or list",
                            key));
    }
  }
  if (spec.type == "external" && !spec.parameters.has("directory"))
    spec.parameters.set("directory",
                        std::filesystem::absolute(base.empty() ? std::filesystem::path(".") : base)
                            .lexically_normal()
                            .string());
  try {
    predictor::make_predictor(spec, axes); // checks names, types and ranges now
  } catch (const predictor::ParameterError &e) {
    for (const auto &kv : item) // point at the parameter's name
      if (kv.first.Scalar() == e.key())
        r.fail(kv.first, e.what());
    r.fail(item, e.what());
  } catch (const std::invalid_argument &e) {
    r.fail(item, e.what());
  }
  return spec;
}

predictor::PredictorSpec parse_predictor_spec(const std::string &text, const std::string &what,
                                              int axes) {
  const YamlReader r(what);
  const YAML::Node node = r.load(text);
  if (node && node.IsScalar()) { // a bare type name
    YAML::Node map;
    map["type"] = node.Scalar();
    return detail::read_predictor(r, map, axes, ".");
  }
  return detail::read_predictor(r, node, axes, ".");
}

} // namespace chaostrack::scenarios
