#pragma once
// Every built-in predictor type (the filters, OTP-SSCT and the learners) in
// one registry, the registry runs use (those and every type registered since),
// and building predictors by type name (target chaostrack::factory).
#include "chaostrack/predictor/registry.hpp"

#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace chaostrack::predictor {

// The built-in types only (their docs, the conformance test).
const PredictorRegistry &builtin_predictors();
// The types runs, sweeps and experiments know: the built-in ones and every
// type registered since (register_predictor_type, plugins, `external`).
PredictorRegistry &predictor_registry();

// A user's type, indistinguishable from a built-in one once registered:
// `parameters` are the keys it accepts (others are refused with the closest
// name; a key `seed` makes it seeded: a run gives it a derived seed, and
// axis a of a per-axis type derive_seed(seed, {a})), passed to the factory
// as given. Per axis: `make(parameters, axis)` is called for
// each axis; whole: `make(parameters, dimension)` once. Throws
// std::invalid_argument for a name registered twice (naming it).
using ScalarFactory = std::function<std::unique_ptr<ScalarPredictor>(const Parameters &, int axis)>;
using WholeFactory = std::function<std::unique_ptr<Predictor>(const Parameters &, int dimension)>;
// `defaults`: the values the type uses for keys not given (e.g. a Python
// class's keyword defaults), so that a run's parameters in force list them;
// the factory still gets only what was given.
void register_predictor_type(const std::string &name, const std::vector<std::string> &parameters,
                             ScalarFactory make, const std::string &summary = "",
                             const Parameters &defaults = {});
void register_predictor_type(const std::string &name, const std::vector<std::string> &parameters,
                             WholeFactory make, const std::string &summary = "",
                             const Parameters &defaults = {});

// Names of predictor_registry()'s types.
std::set<std::string> predictor_types();
// The parameters a type accepts (empty for an unknown type).
std::set<std::string> predictor_parameters(const std::string &type);

// Throws ParameterError (a bad parameter) or std::invalid_argument (an
// unknown type, with a suggestion).
std::unique_ptr<Predictor> make_predictor(const PredictorSpec &spec, int dimension);

// A Markdown table per type of its parameters (key, kind, default, range,
// unit, doc), as predictor/README.md shows them.
std::string parameter_docs(const PredictorRegistry &registry);
std::string parameter_docs(const PredictorType &type);

} // namespace chaostrack::predictor
