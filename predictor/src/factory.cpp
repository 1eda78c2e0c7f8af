#include "chaostrack/predictor/factory.hpp"

#include "chaostrack/predictor/external/external.hpp"
#include "chaostrack/predictor/filters/persistence.hpp"
#include "chaostrack/predictor/learners/windowed_regression.hpp"
#include "chaostrack/predictor/otp_ssct/otp_ssct.hpp"
#include "chaostrack/predictor/reservoir/ngrc.hpp"

#include <fmt/format.h>

#include <cmath>

namespace chaostrack::predictor {

const PredictorRegistry &builtin_predictors() {
  static const PredictorRegistry registry = [] {
    PredictorRegistry r;
    register_filters(r);
    register_otp_ssct(r);
    register_learners(r);
    register_reservoir(r);
    register_external(r);
    return r;
  }();
  return registry;
}

PredictorRegistry &predictor_registry() {
  static PredictorRegistry registry(builtin_predictors());
  return registry;
}

namespace {

PredictorType user_type(const std::string &name, const std::vector<std::string> &keys,
                        const std::string &summary) {
  PredictorType t;
  t.name = name;
  t.summary = summary.empty() ? "a registered type" : summary;
  for (const auto &key : keys) {
    ParameterInfo info;
    info.key = key;
    info.kind = key == "seed" ? ParameterKind::seed : ParameterKind::any;
    info.doc = key == "seed" ? seed_parameter().doc : "passed to the type's factory as given";
    t.parameters.push_back(info);
  }
  return t;
}

} // namespace

void register_predictor_type(const std::string &name, const std::vector<std::string> &parameters,
                             ScalarFactory make, const std::string &summary) {
  if (!make)
    throw std::invalid_argument(fmt::format("predictor type '{}': no factory", name));
  PredictorType t = user_type(name, parameters, summary);
  t.build = [name, make](const Parameters &p, int dimension) {
    std::vector<std::unique_ptr<ScalarPredictor>> axes;
    for (int a = 0; a < dimension; ++a) {
      Parameters axis = p; // each axis its own stream, as the built-in types
      if (p.has("seed"))
        axis.set("seed",
                 static_cast<double>(derive_seed(static_cast<std::uint64_t>(p.number("seed", 0)),
                                                 {static_cast<std::uint64_t>(a)})));
      axes.push_back(make(axis, a));
      if (!axes.back())
        throw std::invalid_argument(
            fmt::format("predictor type '{}': its factory gave no predictor for axis {}", name, a));
    }
    return BuiltPredictor{std::make_unique<PerAxisPredictor>(std::move(axes)), p};
  };
  predictor_registry().add(std::move(t));
}

void register_predictor_type(const std::string &name, const std::vector<std::string> &parameters,
                             WholeFactory make, const std::string &summary) {
  if (!make)
    throw std::invalid_argument(fmt::format("predictor type '{}': no factory", name));
  PredictorType t = user_type(name, parameters, summary);
  t.build = [name, make](const Parameters &p, int dimension) {
    auto predictor = make(p, dimension);
    if (!predictor)
      throw std::invalid_argument(fmt::format("predictor type '{}': its factory gave none", name));
    if (predictor->dimension() != dimension)
      throw std::invalid_argument(
          fmt::format("predictor type '{}': made for {} axes, the source has {}", name,
                      predictor->dimension(), dimension));
    return BuiltPredictor{std::move(predictor), p};
  };
  predictor_registry().add(std::move(t));
}

std::set<std::string> predictor_types() { return predictor_registry().names(); }

std::set<std::string> predictor_parameters(const std::string &type) {
  return predictor_registry().keys(type);
}

std::unique_ptr<Predictor> make_predictor(const PredictorSpec &spec, int dimension) {
  return predictor_registry().build(spec, dimension).predictor;
}

namespace {
std::string show(const ParameterInfo &p) {
  if (p.kind == ParameterKind::any)
    return "";
  const auto &v = p.default_value;
  if (const auto *b = std::get_if<bool>(&v))
    return *b ? "true" : "false";
  if (const auto *s = std::get_if<std::string>(&v))
    return *s;
  if (const auto *d = std::get_if<double>(&v))
    return p.kind == ParameterKind::seed ? "derived" : fmt::format("{}", *d);
  return "";
}
} // namespace

std::string parameter_docs(const PredictorType &t) {
  std::string out = fmt::format("### `{}`\n\n{}.\n\n", t.name, t.summary);
  if (t.parameters.empty())
    return out + "No parameters.\n\n";
  out += "| key | kind | default | range | unit | what |\n|---|---|---|---|---|---|\n";
  for (const auto &p : t.parameters) {
    std::string range = p.range.describe();
    if (p.kind == ParameterKind::flag)
      range = "true, false";
    else if (p.kind == ParameterKind::choice) {
      range.clear();
      for (const auto &c : p.choices)
        range += (range.empty() ? "" : ", ") + c;
    } else if (p.kind == ParameterKind::seed)
      range = "[0, 2^53)";
    out += fmt::format("| `{}` | {}{} | {} | {} | {} | {} |\n", p.key, to_string(p.kind),
                       p.per_axis ? ", per axis" : "", show(p), range, p.unit, p.doc);
  }
  return out + "\n";
}

std::string parameter_docs(const PredictorRegistry &registry) {
  std::string out;
  for (const auto &name : registry.names())
    out += parameter_docs(*registry.find(name));
  return out;
}

} // namespace chaostrack::predictor
