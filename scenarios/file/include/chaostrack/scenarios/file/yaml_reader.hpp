#pragma once
// The scenario file room: the YAML reader of every file format here.
// Typed access to a yaml-cpp tree with one clear message per problem, naming
// file, line and column (1-based).
#include "chaostrack/scenarios/file/expectation.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/sim/units.hpp"

#include <yaml-cpp/yaml.h>

#include <array>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace chaostrack::scenarios::detail {

class YamlReader {
public:
  explicit YamlReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node &at, const std::string &message) const;
  [[noreturn]] void fail(const YAML::Mark &at, const std::string &message) const;
  // YAML text to a node: refuses text that is not UTF-8 (yaml-cpp would
  // replace the bytes, so a saved copy would differ) and syntax errors, at
  // their line and column, and duplicate keys in a map (both places named).
  YAML::Node load(const std::string &text) const;

  // `node` must be a map whose keys are all in `allowed` (a typo gets a suggestion).
  void expect_map(const YAML::Node &node, const std::string &what,
                  const std::set<std::string> &allowed) const;
  void expect_sequence(const YAML::Node &node, const std::string &what) const;

  double number(const YAML::Node &node, const std::string &what) const;
  double number(const YAML::Node &map, const std::string &key, double fallback) const;
  std::optional<double> optional_number(const YAML::Node &map, const std::string &key) const;
  // A number in [lo, hi] (inclusive unless the flags say otherwise).
  double bounded(const YAML::Node &map, const std::string &key, double fallback, double lo,
                 double hi, bool lo_open = false, bool hi_open = false) const;
  // The same for a quantity: a number in its default unit or a string with
  // its unit ("35 deg", "2 km"), returned in the default unit.
  double number(const YAML::Node &node, const std::string &what, sim::Quantity q) const;
  double number(const YAML::Node &map, const std::string &key, double fallback,
                sim::Quantity q) const;
  double bounded(const YAML::Node &map, const std::string &key, double fallback, double lo,
                 double hi, sim::Quantity q, bool lo_open = false, bool hi_open = false) const;

  // A warning at `at` ("file:line:column: warning: ..."), kept for the caller.
  void warn(const YAML::Node &at, const std::string &message) const;
  const std::vector<std::string> &warnings() const { return warnings_; }
  void check_unique_keys(const YAML::Node &root) const;
  long long integer(const YAML::Node &node, const std::string &what) const;
  // A whole number in [lo, hi] under `key` of `map`, or `fallback` if absent.
  int whole(const YAML::Node &map, const std::string &key, int fallback, int lo, int hi) const;
  std::optional<std::uint64_t> optional_seed(const YAML::Node &map, const std::string &key) const;
  bool boolean(const YAML::Node &map, const std::string &key, bool fallback) const;
  std::string text(const YAML::Node &node, const std::string &what) const;
  std::string text(const YAML::Node &map, const std::string &key,
                   const std::string &fallback) const;
  std::string choice(const YAML::Node &map, const std::string &key, const std::string &fallback,
                     const std::set<std::string> &choices) const;
  // A scalar (for all three) or a list of three numbers.
  std::array<double, 3> triple(const YAML::Node &map, const std::string &key,
                               std::array<double, 3> fallback,
                               std::optional<sim::Quantity> q = std::nullopt) const;

private:
  double read_number(const YAML::Node &node, const std::string &what,
                     std::optional<sim::Quantity> q) const;
  double read_bounded(const YAML::Node &map, const std::string &key, double fallback, double lo,
                      double hi, bool lo_open, bool hi_open, std::optional<sim::Quantity> q) const;
  std::string file_;
  mutable std::vector<std::string> warnings_;
};

// The YAML tree of a file (an experiment or a sweep): ScenarioError naming
// the file if it cannot be read or parsed, or if it is not a map.
YAML::Node load_yaml_map(const YamlReader &r, const std::filesystem::path &path,
                         const std::string &what);

// The scenario's `source:` (root["source"]), by its type; relative files
// from `base_directory`.
Source read_source(const YamlReader &r, const YAML::Node &root,
                   const std::filesystem::path &base_directory);
// One entry of a predictors list ({type: ..., label: ..., parameters}),
// checked against the factory for a source of `axes` axes.
// `base`: the file's directory, where an external predictor's relative paths
// resolve (written into its `directory`). A `parameters:` map becomes keys
// `parameters.KEY` (passed through to a type that takes them).
predictor::PredictorSpec read_predictor(const YamlReader &r, const YAML::Node &item, int axes,
                                        const std::filesystem::path &base = ".");

// A `plugins:` list (paths relative to `base`): each is loaded now, so the
// predictors after it may use its types. Returns the absolute paths; a plugin
// that cannot be loaded fails at its entry.
std::vector<std::string> read_plugins(const YamlReader &r, const YAML::Node &node,
                                      const std::filesystem::path &base);

// An `expect:` list, each entry checked now: its predictor among
// `predictors` (or "*"), its metric known in `context`, its axis among
// `axes`, its horizon among `horizons` (unchecked when empty) and, in a
// sweep, its scenario among `scenario_names`.
struct ExpectationTargets {
  ExpectationContext context = ExpectationContext::run;
  std::vector<predictor::PredictorSpec> predictors;
  std::vector<std::string> axes;
  std::vector<int> horizons;
  std::vector<std::string> scenario_names; // sweeps
};
std::vector<Expectation> read_expectations(const YamlReader &r, const YAML::Node &node,
                                           const ExpectationTargets &targets);

} // namespace chaostrack::scenarios::detail
