#include "chaostrack/predictor/registry.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace chaostrack::predictor {

bool PredictorType::seeded() const {
  for (const auto &p : parameters)
    if (p.kind == ParameterKind::seed)
      return true;
  return false;
}

ParameterInfo seed_parameter() {
  ParameterInfo s;
  s.key = "seed";
  s.kind = ParameterKind::seed;
  s.range = Range::at_least(0);
  s.doc = "the predictor's random streams; default: derived from the run's seed and the "
          "predictor's name (its label, else its type)";
  s.default_value = 1.0;
  return s;
}

PredictorRegistry::PredictorRegistry(const PredictorRegistry &other) {
  const std::lock_guard<std::mutex> lock(other.mutex_);
  types_ = other.types_;
}

PredictorRegistry &PredictorRegistry::operator=(const PredictorRegistry &other) {
  if (this != &other) {
    const std::scoped_lock lock(mutex_, other.mutex_);
    types_ = other.types_;
  }
  return *this;
}

void PredictorRegistry::add(PredictorType type) {
  if (type.name.empty() || !type.build)
    throw std::invalid_argument("a predictor type needs a name and a builder");
  const std::string name = type.name;
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!types_.emplace(name, std::move(type)).second)
    throw std::invalid_argument(fmt::format("predictor type '{}' is registered twice", name));
}

const PredictorType *PredictorRegistry::find(const std::string &name) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = types_.find(name);
  return it == types_.end() ? nullptr : &it->second;
}

std::set<std::string> PredictorRegistry::names() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::set<std::string> n;
  for (const auto &[name, type] : types_)
    n.insert(name);
  return n;
}

const PredictorType &PredictorRegistry::at(const std::string &name) const {
  if (const auto *t = find(name))
    return *t;
  std::string list;
  for (const auto &n : names())
    list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument(fmt::format("unknown predictor type '{}'{}; known: {}", name,
                                          did_you_mean(name, names()), list));
}

std::set<std::string> PredictorRegistry::keys(const std::string &type) const {
  std::set<std::string> k;
  if (const auto *t = find(type))
    for (const auto &p : t->parameters)
      k.insert(p.key);
  return k;
}

BuiltPredictor PredictorRegistry::build(const PredictorSpec &spec, int dimension) const {
  const PredictorType &type = at(spec.type);
  if (dimension < 1)
    throw std::invalid_argument(fmt::format("predictor dimension must be >= 1, got {}", dimension));
  auto allowed = keys(spec.type);
  if (!type.passthrough_prefix.empty())
    for (const auto &[key, value] : spec.parameters.values())
      if (key.rfind(type.passthrough_prefix, 0) == 0)
        allowed.insert(key);
  spec.parameters.allow_only(allowed, fmt::format("predictor '{}'", spec.type));
  try {
    return type.build(spec.parameters, dimension);
  } catch (const ParameterError &) {
    throw;
  } catch (const std::invalid_argument &e) { // a check across parameters, or a constructor's
    throw ParameterError("", fmt::format("predictor '{}': {}", spec.type, e.what()));
  }
}

Parameters as_member(const PredictorSpec &spec) {
  if (spec.tune)
    throw ParameterError("tune", "a member predictor has no 'tune': tune the mixture's members "
                                 "as predictors of their own, then give their settings");
  if (spec.calibrate != CalibrationSpec{})
    throw ParameterError("calibrate", "a member predictor has no 'calibrate': a run calibrates "
                                      "the predictors it scores, not their members");
  Parameters p = spec.parameters;
  p.set("type", spec.type);
  if (!spec.label.empty())
    p.set("label", spec.label);
  return p;
}

std::vector<std::string> display_names(const std::vector<PredictorSpec> &specs) {
  std::vector<std::string> names;
  names.reserve(specs.size());
  for (const auto &s : specs)
    names.push_back(s.display_name());
  return names;
}

PredictorSpec member_spec(const Parameters &member) {
  PredictorSpec spec;
  spec.type = member.text("type", "");
  if (spec.type.empty())
    throw ParameterError("type", "a member predictor needs a 'type'");
  spec.label = member.text("label", "");
  for (const auto &[key, value] : member.values())
    if (key != "type" && key != "label")
      spec.parameters.set(key, value);
  return spec;
}

} // namespace chaostrack::predictor

namespace chaostrack::predictor {

void CalibrationSpec::validate() const {
  if (!(coverage > 0 && coverage < 1))
    throw ParameterError("calibrate.coverage", fmt::format("must be in (0, 1), got {}", coverage));
  if (window < 10)
    throw ParameterError("calibrate.window", fmt::format("must be >= 10 errors, got {}", window));
  if (method != "quantile-tracking" && method != "aci" && method != "agaci")
    throw ParameterError("calibrate.method",
                         fmt::format("must be quantile-tracking, aci or agaci, got '{}'", method));
  if (!(gamma > 0 && gamma < 1))
    throw ParameterError("calibrate.gamma", fmt::format("must be in (0, 1), got {}", gamma));
}

} // namespace chaostrack::predictor
