#include "chaostrack/predictor/factory.hpp"

#include "chaostrack/predictor/filters/persistence.hpp"
#include "chaostrack/predictor/learners/windowed_regression.hpp"
#include "chaostrack/predictor/otp_ssct/otp_ssct.hpp"

#include <fmt/format.h>

#include <cmath>

namespace chaostrack::predictor {

const PredictorRegistry &builtin_predictors() {
  static const PredictorRegistry registry = [] {
    PredictorRegistry r;
    register_filters(r);
    register_otp_ssct(r);
    register_learners(r);
    return r;
  }();
  return registry;
}

const std::set<std::string> &predictor_types() {
  static const std::set<std::string> types = builtin_predictors().names();
  return types;
}

std::set<std::string> predictor_parameters(const std::string &type) {
  return builtin_predictors().keys(type);
}

std::unique_ptr<Predictor> make_predictor(const PredictorSpec &spec, int dimension) {
  return builtin_predictors().build(spec, dimension).predictor;
}

namespace {
std::string show(const ParameterInfo &p) {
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
