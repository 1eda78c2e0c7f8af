#pragma once
// Predictor types by name, each with its declared parameters and a builder
// (type erasure, as pagmo's algorithms): a room registers its types
// (register_filters, register_otp_ssct, register_learners) and the factory
// (factory.hpp) holds every built-in one.
#include "chaostrack/predictor/calibration_spec.hpp"
#include "chaostrack/predictor/parameter_table.hpp"
#include "chaostrack/predictor/predictor.hpp"
#include "chaostrack/predictor/seeds.hpp"
#include "chaostrack/predictor/tune_request.hpp"

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace chaostrack::predictor {

struct PredictorSpec {
  PredictorSpec() = default;
  PredictorSpec(std::string type_, std::string label_ = "", Parameters parameters_ = {},
                CalibrationSpec calibrate_ = {})
      : type(std::move(type_)), label(std::move(label_)), parameters(std::move(parameters_)),
        calibrate(std::move(calibrate_)) {}
  std::string type;  // e.g. "cv-kalman"
  std::string label; // shown in tables and plots; defaults to the type
  Parameters parameters;
  CalibrationSpec calibrate;       // the run's, not the type's: no parameter
  std::optional<TuneRequest> tune; // fitted before the run (scenarios::tune)
  std::string display_name() const { return label.empty() ? type : label; }
  bool operator==(const PredictorSpec &o) const {
    return type == o.type && label == o.label && parameters == o.parameters &&
           calibrate == o.calibrate && tune == o.tune;
  }
};

// Each spec's display_name(), in order (predictor_seed's keys).
std::vector<std::string> display_names(const std::vector<PredictorSpec> &specs);

// A spec as a member of a list (ParameterList): its parameters with "type"
// and, where given, "label"; and back (throws ParameterError without a type,
// and for a member's `calibrate`, which only a run's predictors have).
Parameters as_member(const PredictorSpec &spec);
PredictorSpec member_spec(const Parameters &member);

struct BuiltPredictor {
  std::unique_ptr<Predictor> predictor;
  Parameters in_force; // every parameter, defaults included
};

struct PredictorType {
  std::string name, summary;
  std::vector<ParameterInfo> parameters;
  // From parameters with known keys; throws ParameterError naming the key.
  std::function<BuiltPredictor(const Parameters &, int dimension)> build;
  // Keys with this prefix (e.g. "parameters.") are accepted as given, besides
  // the declared ones; empty: none.
  std::string passthrough_prefix;
  // Where given: whether a predictor of these parameters needs a sensor's raw
  // readings (a radar's), so that a scenario without them is refused at load.
  std::function<bool(const Parameters &)> needs_raw_readings;
  bool seeded() const;
};

// Adding and looking up are safe from several threads (a mutex). A program
// never removes a type, so a found type stays valid; only assigning a whole
// registry (a test putting back the registry it found) replaces them.
class PredictorRegistry {
public:
  PredictorRegistry() = default;
  PredictorRegistry(const PredictorRegistry &other);
  PredictorRegistry &operator=(const PredictorRegistry &other);
  void add(PredictorType type); // throws std::invalid_argument for a taken name
  const PredictorType *find(const std::string &name) const;
  // Throws std::invalid_argument for an unknown name, with a suggestion.
  const PredictorType &at(const std::string &name) const;
  std::set<std::string> names() const;
  std::set<std::string> keys(const std::string &type) const; // empty for an unknown type
  // Throws ParameterError (a bad parameter) or std::invalid_argument.
  BuiltPredictor build(const PredictorSpec &spec, int dimension) const;

private:
  mutable std::mutex mutex_;
  std::map<std::string, PredictorType> types_;
};

// The `seed` parameter of a seeded type; an axis gets derive_seed(seed, {axis}).
ParameterInfo seed_parameter();

// A type with one ScalarPredictor per axis, each from Options read for its
// axis by `table`. `make(const Options &)` returns the axis's predictor;
// `seed_into(Options &, axis seed)`, where given, makes the type seeded.
template <class Options, class Make>
PredictorType per_axis_type(std::string name, std::string summary,
                            const ParameterTable<Options> &table, Make make,
                            void (*seed_into)(Options &, std::uint64_t) = nullptr) {
  PredictorType t{std::move(name), std::move(summary), table.info(), nullptr, {}, nullptr};
  if (seed_into)
    t.parameters.push_back(seed_parameter());
  t.build = [&table, make, seed_into](const Parameters &p, int dimension) {
    const ParameterInfo seed_info = seed_parameter();
    const auto seed = seed_into ? static_cast<std::uint64_t>(std::get<double>(read_parameter(
                                      seed_info, p, 0, dimension, seed_info.default_value)))
                                : 0;
    std::vector<Options> axes(dimension);
    std::vector<std::unique_ptr<ScalarPredictor>> predictors;
    for (int a = 0; a < dimension; ++a) {
      table.read(p, a, dimension, axes[a]);
      if (seed_into)
        seed_into(axes[a], derive_seed(seed, {static_cast<std::uint64_t>(a)}));
      predictors.push_back(make(axes[a]));
    }
    BuiltPredictor b{std::make_unique<PerAxisPredictor>(std::move(predictors)), {}};
    table.write(axes, b.in_force);
    if (seed_into)
      b.in_force.set(seed_info.key, static_cast<double>(seed));
    return b;
  };
  return t;
}

// A type with one predictor over every axis: `make(const Options &, dimension)`.
template <class Options, class Make>
PredictorType whole_type(std::string name, std::string summary,
                         const ParameterTable<Options> &table, Make make) {
  PredictorType t{std::move(name), std::move(summary), table.info(), nullptr, {}, nullptr};
  t.build = [&table, make](const Parameters &p, int dimension) {
    std::vector<Options> o(1);
    table.read(p, 0, dimension, o[0]);
    BuiltPredictor b{make(o[0], dimension), {}};
    table.write(o, b.in_force);
    return b;
  };
  return t;
}

} // namespace chaostrack::predictor
