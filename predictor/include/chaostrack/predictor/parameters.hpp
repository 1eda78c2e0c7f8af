#pragma once
// Named predictor parameters, as a scenario gives them, with the checks every
// factory needs: unknown names (with a suggestion), wrong types, per-axis lists.
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace chaostrack::predictor {

// A parameter problem, naming the parameter so a loader can point at it.
class ParameterError : public std::invalid_argument {
public:
  ParameterError(std::string key, const std::string &message)
      : std::invalid_argument(message), key_(std::move(key)) {}
  const std::string &key() const { return key_; }

private:
  std::string key_;
};

class Parameters;
// A list of predictor specs (a mixture's members), each its parameters with
// its "type" (and "label") as strings. Recursive: a member may be a mixture.
using ParameterList = std::vector<Parameters>;
// A list of words (an external predictor's command), then a list of specs.
using ParameterValue = std::variant<double, bool, std::string, std::vector<double>,
                                    std::vector<std::string>, ParameterList>;

class Parameters {
public:
  Parameters() = default;
  explicit Parameters(std::map<std::string, ParameterValue> values) : values_(std::move(values)) {}

  void set(const std::string &key, ParameterValue value) { values_[key] = std::move(value); }
  bool has(const std::string &key) const { return values_.count(key) != 0; }
  const std::map<std::string, ParameterValue> &values() const { return values_; }
  bool operator==(const Parameters &o) const { return values_ == o.values_; }

  // Throws ParameterError for a key not in `allowed`, suggesting the closest.
  void allow_only(const std::set<std::string> &allowed, const std::string &owner) const;
  double number(const std::string &key, double fallback) const;
  bool flag(const std::string &key, bool fallback) const;
  std::string text(const std::string &key, const std::string &fallback) const;
  // A scalar (the same on every axis) or a list of exactly `axes` numbers.
  std::vector<double> per_axis(const std::string &key, double fallback, int axes) const;
  // A list of words, or `fallback` where absent.
  std::vector<std::string> words(const std::string &key,
                                 const std::vector<std::string> &fallback) const;
  // A list of specs (empty where absent).
  ParameterList specs(const std::string &key) const;

private:
  std::map<std::string, ParameterValue> values_;
};

// Edit distance, for "did you mean" suggestions.
std::size_t edit_distance(const std::string &a, const std::string &b);
// The closest candidate within a small distance, or "" if none is close.
std::string closest_match(const std::string &word, const std::set<std::string> &candidates);
// " (did you mean 'x'?)" or "".
std::string did_you_mean(const std::string &word, const std::set<std::string> &candidates);

} // namespace chaostrack::predictor
