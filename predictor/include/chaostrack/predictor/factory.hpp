#pragma once
// Every built-in predictor type (the filters, OTP-SSCT and the learners) in
// one registry, and building predictors by type name (target chaostrack::factory).
#include "chaostrack/predictor/registry.hpp"

#include <memory>
#include <set>
#include <string>

namespace chaostrack::predictor {

const PredictorRegistry &builtin_predictors();

const std::set<std::string> &predictor_types();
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
