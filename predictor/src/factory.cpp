#include "chaostrack/predictor/factory.hpp"

#include "chaostrack/predictor/analogues/analog.hpp"
#include "chaostrack/predictor/ensemble/mixture.hpp"
#include "chaostrack/predictor/external/external.hpp"
#include "chaostrack/predictor/filters/persistence.hpp"
#include "chaostrack/predictor/learners/windowed_regression.hpp"
#include "chaostrack/predictor/otp_ssct/otp_ssct.hpp"
#include "chaostrack/predictor/reservoir/ngrc.hpp"
#include "chaostrack/predictor/seeds.hpp"

#include <fmt/format.h>

#include <cmath>

namespace chaostrack::predictor {

namespace {

// The mixture's default members: the analogues twice (invariant to heading,
// and to position only, which keeps the wind's direction: they err
// differently), the IMM (3 axes only), the robust OTP-SSCT, the CV Kalman
// filter and the Singer filter (measured: predictor/README.md).
ParameterList default_members(int dimension) {
  ParameterList specs;
  specs.push_back(as_member({"analog", "", {}}));
  Parameters position;
  position.set("invariance", std::string("position"));
  position.set("mirror", false);
  specs.push_back(as_member({"analog", "analog-position", position}));
  if (dimension == 3) // the IMM needs x, y, z
    specs.push_back(as_member({"imm", "", {}}));
  for (const char *type : {"otp-ssct-robust", "cv-kalman", "singer"})
    specs.push_back(as_member({type, "", {}}));
  return specs;
}

// The mixture: its members are full specs, built by the registry in use
// (plugins' and users' types included), so it is registered here, above the rooms.
PredictorType mixture_type() {
  PredictorType t;
  t.name = "mixture";
  t.summary = "Online expert mixture of its members (BOA, ML-Poly or Fixed-Share weights per "
              "horizon)";
  ParameterInfo members;
  members.key = "members";
  members.kind = ParameterKind::any;
  members.doc = "the member predictors, each a full spec ({type: ..., ...}); default analog, "
                "analog-position (invariance position, no mirror), imm (3 axes), "
                "otp-ssct-robust, cv-kalman, singer";
  ParameterInfo rule;
  rule.key = "rule";
  rule.kind = ParameterKind::choice;
  rule.choices = {"boa", "ml-poly", "fixed-share"};
  rule.default_value = std::string("boa");
  rule.doc = "the weights: Bernstein online aggregation or ML-Poly (second-order bounds, the "
             "gradient trick), or Fixed-Share";
  ParameterInfo share;
  share.key = "share";
  share.range = Range::between(0, 0.999);
  share.default_value = MixtureOptions{}.share;
  share.doc = "fixed-share: alpha, the rate (0: no sharing, exponential weights)";
  ParameterInfo eta;
  eta.key = "eta";
  eta.kind = ParameterKind::choice;
  eta.choices = {"calibrated", "bound"};
  eta.default_value = std::string("calibrated");
  eta.doc = "fixed-share: the learning rate, 1 / (2 B^2) (the exp-concavity bound) or the best of "
            "4^j times it";
  ParameterInfo memory;
  memory.key = "calibration_memory";
  memory.range = Range::at_least(0);
  memory.unit = "samples";
  memory.default_value = MixtureOptions{}.calibration_memory;
  memory.doc =
      "fixed-share, calibrated: each eta's error discounted over this many samples (0: never)";
  ParameterInfo calibrate_share;
  calibrate_share.key = "calibrate_share";
  calibrate_share.kind = ParameterKind::flag;
  calibrate_share.default_value = MixtureOptions{}.calibrate_share;
  calibrate_share.doc = "fixed-share, calibrated: each eta also with share / 10, share / 100 and 0";
  t.parameters = {members, rule, share, eta, memory, calibrate_share, seed_parameter()};
  t.build = [](const Parameters &p, int dimension) {
    MixtureOptions o;
    o.share = p.number("share", o.share);
    o.calibration_memory = p.number("calibration_memory", o.calibration_memory);
    const std::string weights = p.text("rule", "boa");
    if (weights != "boa" && weights != "ml-poly" && weights != "fixed-share")
      throw ParameterError("rule",
                           fmt::format("rule '{}' is not boa, ml-poly or fixed-share", weights));
    o.rule = weights == "boa"       ? MixtureOptions::Rule::boa
             : weights == "ml-poly" ? MixtureOptions::Rule::ml_poly
                                    : MixtureOptions::Rule::fixed_share;
    const std::string rule = p.text("eta", "calibrated");
    if (rule != "calibrated" && rule != "bound")
      throw ParameterError("eta", fmt::format("eta '{}' is not calibrated or bound", rule));
    o.calibrated = rule == "calibrated";
    o.calibrate_share = p.flag("calibrate_share", o.calibrate_share);
    o.validate();
    const double seed_value = p.number("seed", 1.0);
    check_number(seed_parameter(), seed_value);
    const auto seed = static_cast<std::uint64_t>(seed_value);
    ParameterList specs = p.specs("members");
    if (!p.has("members"))
      specs = default_members(dimension);
    if (specs.empty())
      throw ParameterError("members", "a mixture needs at least one member");
    std::vector<std::unique_ptr<Predictor>> built;
    std::vector<std::string> labels;
    ParameterList in_force;
    std::vector<std::string> names; // members seeded by name, not by place
    for (const auto &m : specs) {
      try {
        names.push_back(member_spec(m).display_name());
      } catch (const std::invalid_argument &) {
        names.push_back(""); // refused below, with the member's number
      }
    }
    const auto keys = seed_keys(names);
    for (std::size_t i = 0; i < specs.size(); ++i) {
      PredictorSpec spec;
      try {
        spec = member_spec(specs[i]);
        const PredictorType *type = predictor_registry().find(spec.type);
        if (type && type->seeded() && !spec.parameters.has("seed"))
          spec.parameters.set("seed", static_cast<double>(predictor_seed(seed, keys[i])));
        BuiltPredictor b = predictor_registry().build(spec, dimension);
        built.push_back(std::move(b.predictor));
        in_force.push_back(as_member({spec.type, spec.label, b.in_force}));
      } catch (const std::invalid_argument &e) { // a member's error, named as the mixture's
        throw ParameterError("members", fmt::format("member {} ({}): {}", i + 1,
                                                    spec.type.empty() ? "?" : spec.type, e.what()));
      }
      labels.push_back(spec.display_name());
    }
    for (std::size_t i = 0; i < labels.size(); ++i) // duplicate labels get their position
      if (std::count(labels.begin(), labels.end(), labels[i]) > 1)
        labels[i] += fmt::format("#{}", i + 1);
    Parameters force;
    force.set("members", in_force);
    force.set("rule", weights);
    force.set("share", o.share);
    force.set("eta", rule);
    force.set("calibration_memory", o.calibration_memory);
    force.set("calibrate_share", o.calibrate_share);
    force.set("seed", static_cast<double>(seed));
    return BuiltPredictor{
        std::make_unique<MixturePredictor>(std::move(built), std::move(labels), o), force};
  };
  return t;
}

} // namespace

const PredictorRegistry &builtin_predictors() {
  static const PredictorRegistry registry = [] {
    PredictorRegistry r;
    register_filters(r);
    register_otp_ssct(r);
    register_learners(r);
    register_reservoir(r);
    register_analogues(r);
    r.add(mixture_type());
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

// The parameters in force: the defaults, then what was given.
static Parameters in_force(const Parameters &defaults, const Parameters &given) {
  Parameters all = defaults;
  for (const auto &[key, value] : given.values())
    all.set(key, value);
  return all;
}

void register_predictor_type(const std::string &name, const std::vector<std::string> &parameters,
                             ScalarFactory make, const std::string &summary,
                             const Parameters &defaults) {
  if (!make)
    throw std::invalid_argument(fmt::format("predictor type '{}': no factory", name));
  PredictorType t = user_type(name, parameters, summary);
  t.build = [name, make, defaults](const Parameters &p, int dimension) {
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
    return BuiltPredictor{std::make_unique<PerAxisPredictor>(std::move(axes)),
                          in_force(defaults, p)};
  };
  predictor_registry().add(std::move(t));
}

void register_predictor_type(const std::string &name, const std::vector<std::string> &parameters,
                             WholeFactory make, const std::string &summary,
                             const Parameters &defaults) {
  if (!make)
    throw std::invalid_argument(fmt::format("predictor type '{}': no factory", name));
  PredictorType t = user_type(name, parameters, summary);
  t.build = [name, make, defaults](const Parameters &p, int dimension) {
    auto predictor = make(p, dimension);
    if (!predictor)
      throw std::invalid_argument(fmt::format("predictor type '{}': its factory gave none", name));
    if (predictor->dimension() != dimension)
      throw std::invalid_argument(
          fmt::format("predictor type '{}': made for {} axes, the source has {}", name,
                      predictor->dimension(), dimension));
    return BuiltPredictor{std::move(predictor), in_force(defaults, p)};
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
