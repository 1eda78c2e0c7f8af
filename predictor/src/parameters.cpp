#include "chaostrack/predictor/parameter_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace chaostrack::predictor {
namespace {
const char *type_name(const ParameterValue &v) {
  switch (v.index()) {
  case 0:
    return "a number";
  case 1:
    return "a boolean";
  case 2:
    return "a string";
  case 3:
    return "a list of numbers";
  case 4:
    return "a list of words";
  default:
    return "a list of predictors";
  }
}
} // namespace

std::size_t edit_distance(const std::string &a, const std::string &b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string closest_match(const std::string &word, const std::set<std::string> &candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 2) + 1;
  for (const auto &c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

std::string did_you_mean(const std::string &word, const std::set<std::string> &candidates) {
  const std::string best = closest_match(word, candidates);
  return best.empty() ? std::string() : fmt::format(" (did you mean '{}'?)", best);
}

void Parameters::allow_only(const std::set<std::string> &allowed, const std::string &owner) const {
  for (const auto &[key, value] : values_)
    if (!allowed.count(key)) {
      std::string list;
      for (const auto &a : allowed)
        list += (list.empty() ? "" : ", ") + a;
      throw ParameterError(key,
                           fmt::format("{}: unknown parameter '{}'{}; known: {}", owner, key,
                                       did_you_mean(key, allowed), list.empty() ? "none" : list));
    }
}

double Parameters::number(const std::string &key, double fallback) const {
  const auto it = values_.find(key);
  if (it == values_.end())
    return fallback;
  const auto *v = std::get_if<double>(&it->second);
  if (!v)
    throw ParameterError(
        key, fmt::format("parameter '{}' must be a number, not {}", key, type_name(it->second)));
  if (!std::isfinite(*v))
    throw ParameterError(key, fmt::format("parameter '{}' must be finite, got {}", key, *v));
  return *v;
}

bool Parameters::flag(const std::string &key, bool fallback) const {
  const auto it = values_.find(key);
  if (it == values_.end())
    return fallback;
  const auto *v = std::get_if<bool>(&it->second);
  if (!v)
    throw ParameterError(key, fmt::format("parameter '{}' must be true or false, not {}", key,
                                          type_name(it->second)));
  return *v;
}

std::string Parameters::text(const std::string &key, const std::string &fallback) const {
  const auto it = values_.find(key);
  if (it == values_.end())
    return fallback;
  const auto *v = std::get_if<std::string>(&it->second);
  if (!v)
    throw ParameterError(
        key, fmt::format("parameter '{}' must be a string, not {}", key, type_name(it->second)));
  return *v;
}

std::vector<double> Parameters::per_axis(const std::string &key, double fallback, int axes) const {
  const auto it = values_.find(key);
  if (it == values_.end())
    return std::vector<double>(axes, fallback);
  if (const auto *v = std::get_if<std::vector<double>>(&it->second)) {
    if (static_cast<int>(v->size()) != axes)
      throw ParameterError(key,
                           fmt::format("parameter '{}' lists {} values, expected one per axis ({})",
                                       key, v->size(), axes));
    for (double x : *v)
      if (!std::isfinite(x))
        throw ParameterError(key, fmt::format("parameter '{}' must be finite, got {}", key, x));
    return *v;
  }
  return std::vector<double>(axes, number(key, fallback));
}

} // namespace chaostrack::predictor

namespace chaostrack::predictor {

std::vector<std::string> Parameters::words(const std::string &key,
                                           const std::vector<std::string> &fallback) const {
  const auto it = values_.find(key);
  if (it == values_.end())
    return fallback;
  if (const auto *w = std::get_if<std::vector<std::string>>(&it->second))
    return *w;
  throw ParameterError(key, fmt::format("parameter '{}' must be a list of words, not {}", key,
                                        type_name(it->second)));
}

ParameterList Parameters::specs(const std::string &key) const {
  const auto it = values_.find(key);
  if (it == values_.end())
    return {};
  if (const auto *l = std::get_if<ParameterList>(&it->second))
    return *l;
  throw ParameterError(key, fmt::format("parameter '{}' must be a list of predictors ({{type: "
                                        "...}} maps), not {}",
                                        key, type_name(it->second)));
}

const char *to_string(ParameterKind kind) {
  switch (kind) {
  case ParameterKind::integer:
    return "integer";
  case ParameterKind::flag:
    return "flag";
  case ParameterKind::choice:
    return "choice";
  case ParameterKind::seed:
    return "seed";
  case ParameterKind::any:
    return "any";
  default:
    return "number";
  }
}

bool Range::contains(double v) const {
  return (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max);
}

std::string Range::describe() const {
  const bool low = std::isfinite(min), high = std::isfinite(max);
  if (low && high)
    return fmt::format("{}{}, {}{}", min_open ? "(" : "[", min, max, max_open ? ")" : "]");
  if (low)
    return fmt::format("{} {}", min_open ? ">" : ">=", min);
  if (high)
    return fmt::format("{} {}", max_open ? "<" : "<=", max);
  return "any";
}

void check_number(const ParameterInfo &info, double value) {
  const std::string &key = info.key;
  if (!std::isfinite(value))
    throw ParameterError(key, fmt::format("parameter '{}' must be finite, got {}", key, value));
  const bool whole = info.kind == ParameterKind::integer || info.kind == ParameterKind::seed;
  if (whole && value != std::floor(value))
    throw ParameterError(key,
                         fmt::format("parameter '{}' must be a whole number, got {}", key, value));
  if (info.kind == ParameterKind::integer && std::abs(value) > 1e9) // an int holds it
    throw ParameterError(key, fmt::format("parameter '{}' must be a whole number with |value| <= "
                                          "1e9, got {}",
                                          key, value));
  if (info.kind == ParameterKind::seed && (value < 0 || value > static_cast<double>(kMaxSeed)))
    throw ParameterError(key, fmt::format("parameter '{}' must be a whole number in [0, 2^53), got "
                                          "{}",
                                          key, value));
  if (!info.range.contains(value))
    throw ParameterError(
        key,
        fmt::format("parameter '{}' must be {}{}, got {}", key,
                    std::isfinite(info.range.min) && std::isfinite(info.range.max) ? "in " : "",
                    info.range.describe(), value));
}

ParameterValue read_parameter(const ParameterInfo &info, const Parameters &p, int axis, int axes,
                              const ParameterValue &fallback) {
  const std::string &key = info.key;
  switch (info.kind) {
  case ParameterKind::flag:
    return p.flag(key, std::get<bool>(fallback));
  case ParameterKind::choice: {
    const std::string v = p.text(key, std::get<std::string>(fallback));
    const std::set<std::string> choices(info.choices.begin(), info.choices.end());
    if (!choices.count(v)) {
      std::string list;
      for (const auto &c : info.choices)
        list += (list.empty() ? "" : ", ") + c;
      throw ParameterError(key, fmt::format("parameter '{}' is one of {}, not '{}'{}", key, list, v,
                                            did_you_mean(v, choices)));
    }
    return v;
  }
  default: {
    const double d = std::get<double>(fallback);
    const double v = info.per_axis ? p.per_axis(key, d, axes)[axis] : p.number(key, d);
    check_number(info, v);
    return v;
  }
  }
}

} // namespace chaostrack::predictor
