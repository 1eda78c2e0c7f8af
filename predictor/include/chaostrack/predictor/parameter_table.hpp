#pragma once
// Each predictor parameter declared once (after Stone Soup's declared
// properties): its key, the options field it sets, its kind, range, unit and
// one-line doc; its default is the field's default. The declaration drives
// the keys a predictor accepts, reading, validation (a ParameterError that
// carries the key), the settings in force, and the docs table.
#include "chaostrack/predictor/parameters.hpp"

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace chaostrack::predictor {

// any: a registered type's own parameter, passed to its factory as given.
enum class ParameterKind { number, integer, flag, choice, seed, any };
const char *to_string(ParameterKind kind);

// Seeds are whole numbers below 2^53, so YAML, JSON and doubles carry them exactly.
constexpr std::uint64_t kMaxSeed = (std::uint64_t{1} << 53) - 1;
// Upper bounds of sizes and counts, checked before anything is allocated.
constexpr int kMaxWindow = 100000;      // samples in a window, sigma
constexpr int kMaxIterations = 1000000; // iterations of a search

struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;
  static Range any() { return {}; }
  static Range at_least(double v) { return {v, Range{}.max, false, false}; }
  static Range above(double v) { return {v, Range{}.max, true, false}; }
  static Range between(double lo, double hi) { return {lo, hi, false, false}; }
  static Range open(double lo, double hi) { return {lo, hi, true, true}; }
  bool contains(double v) const;
  std::string describe() const; // "any", ">= 0", "> 0", "[0, 1]", "(0, 2)"
};

struct ParameterInfo {
  std::string key;
  ParameterKind kind = ParameterKind::number;
  Range range;
  bool per_axis = false;            // a scalar, or one value per axis
  std::vector<std::string> choices; // kind choice
  std::string unit, doc;
  ParameterValue default_value;
};

// Throws ParameterError(info.key) unless `value` is finite, of the kind
// (whole for integers and seeds) and in range.
void check_number(const ParameterInfo &info, double value);
// Reads info.key from `p` for `axis` of `axes` (per-axis lists allowed where
// declared), checked; `fallback` where absent.
ParameterValue read_parameter(const ParameterInfo &info, const Parameters &p, int axis, int axes,
                              const ParameterValue &fallback);

template <class Options> class ParameterTable {
public:
  struct Entry {
    ParameterInfo info;
    std::function<ParameterValue(const Options &)> get;
    std::function<void(Options &, const ParameterValue &)> set;
  };

  // A field of Options reached by `access(Options &) -> T &`; T (double, int,
  // bool, std::uint64_t) gives the kind.
  template <class Access>
  ParameterTable &add(std::string key, Access access, Range range, std::string unit,
                      std::string doc, bool per_axis = false) {
    using T = std::remove_reference_t<decltype(access(std::declval<Options &>()))>;
    Entry e;
    e.info.key = std::move(key);
    e.info.kind = std::is_same_v<T, bool>            ? ParameterKind::flag
                  : std::is_same_v<T, int>           ? ParameterKind::integer
                  : std::is_same_v<T, std::uint64_t> ? ParameterKind::seed
                                                     : ParameterKind::number;
    e.info.range = range;
    e.info.per_axis = per_axis;
    e.info.unit = std::move(unit);
    e.info.doc = std::move(doc);
    e.get = [access](const Options &o) -> ParameterValue {
      const T &v = access(const_cast<Options &>(o)); // read only
      if constexpr (std::is_same_v<T, bool>)
        return v;
      else
        return static_cast<double>(v);
    };
    e.set = [access](Options &o, const ParameterValue &v) {
      if constexpr (std::is_same_v<T, bool>)
        access(o) = std::get<bool>(v);
      else
        access(o) = static_cast<T>(std::get<double>(v));
    };
    return push(std::move(e));
  }

  // A named choice, stored through get/set (e.g. an enum).
  ParameterTable &choice(std::string key, std::vector<std::string> choices,
                         std::function<std::string(const Options &)> get,
                         std::function<void(Options &, const std::string &)> set, std::string doc) {
    Entry e;
    e.info.key = std::move(key);
    e.info.kind = ParameterKind::choice;
    e.info.choices = std::move(choices);
    e.info.doc = std::move(doc);
    e.get = [get](const Options &o) -> ParameterValue { return get(o); };
    e.set = [set](Options &o, const ParameterValue &v) { set(o, std::get<std::string>(v)); };
    return push(std::move(e));
  }

  // Every entry of a sub-table, reached through `project(Options &) -> Sub &`.
  template <class Sub, class Project>
  ParameterTable &include(const ParameterTable<Sub> &sub, Project project) {
    for (const auto &s : sub.entries()) {
      Entry e;
      e.info = s.info;
      e.get = [get = s.get, project](const Options &o) {
        return get(project(const_cast<Options &>(o)));
      };
      e.set = [set = s.set, project](Options &o, const ParameterValue &v) { set(project(o), v); };
      push(std::move(e));
    }
    return *this;
  }
  // A base class's table.
  template <class Base> ParameterTable &include(const ParameterTable<Base> &base) {
    return include(base, [](Options &o) -> Base & { return o; });
  }

  const std::vector<Entry> &entries() const { return entries_; }
  std::vector<ParameterInfo> info() const {
    std::vector<ParameterInfo> out;
    for (const auto &e : entries_)
      out.push_back(e.info);
    return out;
  }

  // The given parameters of axis `axis` into `o` (absent ones keep o's value).
  void read(const Parameters &p, int axis, int axes, Options &o) const {
    for (const auto &e : entries_)
      if (p.has(e.info.key))
        e.set(o, read_parameter(e.info, p, axis, axes, e.get(o)));
  }
  // Every numeric field finite, whole where it must be, and in range.
  void check(const Options &o) const {
    for (const auto &e : entries_) {
      const ParameterValue v = e.get(o);
      if (const auto *d = std::get_if<double>(&v))
        check_number(e.info, *d);
    }
  }
  // The settings in force over the axes: a per-axis parameter whose axes
  // differ is written as a list.
  void write(const std::vector<Options> &axes, Parameters &out) const {
    for (const auto &e : entries_) {
      const ParameterValue first = e.get(axes.front());
      bool same = true;
      std::vector<double> list;
      for (const auto &o : axes) {
        const ParameterValue v = e.get(o);
        same = same && v == first;
        if (const auto *d = std::get_if<double>(&v))
          list.push_back(*d);
      }
      if (same || !e.info.per_axis)
        out.set(e.info.key, first);
      else
        out.set(e.info.key, list);
    }
  }

private:
  ParameterTable &push(Entry e) {
    e.info.default_value = e.get(Options{});
    entries_.push_back(std::move(e));
    return *this;
  }
  std::vector<Entry> entries_;
};

} // namespace chaostrack::predictor
