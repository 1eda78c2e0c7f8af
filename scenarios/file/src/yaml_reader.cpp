#include "chaostrack/scenarios/file/yaml_reader.hpp"

#include "chaostrack/predictor/parameters.hpp"

#include <fmt/format.h>

#include <map>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>
#include <vector>

namespace chaostrack::scenarios::detail {

void YamlReader::fail(const YAML::Mark &at, const std::string &message) const {
  if (at.is_null())
    throw ScenarioError(fmt::format("{}: {}", file_, message));
  throw ScenarioError(fmt::format("{}:{}:{}: {}", file_, at.line + 1, at.column + 1, message));
}

namespace {
// Length of the UTF-8 sequence starting at text[i] (RFC 3629: no overlong
// forms, no surrogates, at most U+10FFFF), or 0 if it is not one.
std::size_t utf8_length(const std::string &text, std::size_t i) {
  const auto byte = [&](std::size_t k) {
    return k < text.size() ? static_cast<unsigned char>(text[k]) : 0u;
  };
  const unsigned c = byte(i);
  const auto continuation = [&](std::size_t k) { return (byte(k) & 0xC0u) == 0x80u; };
  if (c < 0x80)
    return 1;
  if (c >= 0xC2 && c <= 0xDF)
    return continuation(i + 1) ? 2 : 0;
  if (c >= 0xE0 && c <= 0xEF) {
    const unsigned lo = c == 0xE0 ? 0xA0 : 0x80, hi = c == 0xED ? 0x9F : 0xBF;
    return byte(i + 1) >= lo && byte(i + 1) <= hi && continuation(i + 2) ? 3 : 0;
  }
  if (c >= 0xF0 && c <= 0xF4) {
    const unsigned lo = c == 0xF0 ? 0x90 : 0x80, hi = c == 0xF4 ? 0x8F : 0xBF;
    return byte(i + 1) >= lo && byte(i + 1) <= hi && continuation(i + 2) && continuation(i + 3) ? 4
                                                                                                : 0;
  }
  return 0;
}
} // namespace

namespace {
// What yaml-cpp's syntax messages leave out: where an unclosed bracket
// opened, and that a tab cannot indent.
std::string syntax_hint(const std::string &text, const std::string &message) {
  std::vector<std::pair<char, YAML::Mark>> open; // unmatched { and [
  YAML::Mark at;
  int tab_line = 0;
  bool indent = true;
  char quote = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++at.line;
      at.column = 0;
      indent = true;
      quote = 0;
      continue;
    }
    if (indent && c == '\t' && !tab_line)
      tab_line = at.line + 1;
    if (c != ' ' && c != '\t')
      indent = false;
    if (quote) {
      if (c == quote)
        quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#') {
      while (i + 1 < text.size() && text[i + 1] != '\n')
        ++i;
    } else if (c == '{' || c == '[') {
      open.emplace_back(c, at);
    } else if ((c == '}' || c == ']') && !open.empty()) {
      open.pop_back();
    }
    ++at.column;
  }
  std::string hint;
  if (message.find("flow not found") != std::string::npos && !open.empty())
    hint += fmt::format("; the '{}' opened at line {}, column {} is not closed", open.back().first,
                        open.back().second.line + 1, open.back().second.column + 1);
  if (tab_line)
    hint += fmt::format("; line {} indents with a tab: YAML does not allow tabs for indentation",
                        tab_line);
  return hint;
}
} // namespace

YAML::Node YamlReader::load(const std::string &text) const {
  YAML::Mark at;
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8_length(text, i);
    if (n == 0)
      fail(at, fmt::format("the text is not UTF-8 (byte 0x{:02x})",
                           static_cast<unsigned char>(text[i])));
    if (text[i] == '\n') {
      ++at.line;
      at.column = 0;
    } else {
      ++at.column;
    }
    i += n;
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception &e) {
    fail(e.mark, e.msg + syntax_hint(text, e.msg));
  }
  check_unique_keys(root);
  return root;
}

// YAML requires the keys of a map to be unique; yaml-cpp keeps both and
// answers lookups with the first. Walked with an explicit stack and a node
// budget: aliases can make a small text a huge tree.
void YamlReader::check_unique_keys(const YAML::Node &root) const {
  constexpr std::size_t kMaxNodes = 1000000;
  std::vector<YAML::Node> stack{root};
  std::size_t visited = 0;
  while (!stack.empty()) {
    const YAML::Node node = stack.back();
    stack.pop_back();
    if (++visited > kMaxNodes)
      fail(node, fmt::format("the document has more than {} nodes (aliases expanded)", kMaxNodes));
    if (node.IsSequence()) {
      for (const auto &item : node)
        stack.push_back(item);
    } else if (node.IsMap()) {
      std::map<std::string, YAML::Mark> seen;
      for (const auto &kv : node) {
        if (kv.first.IsScalar()) {
          const auto [it, fresh] = seen.emplace(kv.first.Scalar(), kv.first.Mark());
          if (!fresh)
            fail(kv.first,
                 fmt::format("duplicate key '{}' (first at line {}, column {}): keys "
                             "must be unique in a map",
                             kv.first.Scalar(), it->second.line + 1, it->second.column + 1));
        }
        stack.push_back(kv.second);
      }
    }
  }
}

void YamlReader::fail(const YAML::Node &at, const std::string &message) const {
  fail(at.Mark(), message);
}

void YamlReader::expect_map(const YAML::Node &node, const std::string &what,
                            const std::set<std::string> &allowed) const {
  if (!node.IsMap())
    fail(node, fmt::format("{} must be a map of key: value", what));
  for (const auto &kv : node) {
    if (!kv.first.IsScalar())
      fail(kv.first, fmt::format("{}: keys must be plain names", what));
    const std::string key = kv.first.Scalar();
    if (!allowed.count(key)) {
      std::string list;
      for (const auto &a : allowed)
        list += (list.empty() ? "" : ", ") + a;
      fail(kv.first, fmt::format("unknown key '{}' in {}{}; expected one of: {}", key, what,
                                 predictor::did_you_mean(key, allowed), list));
    }
  }
}

void YamlReader::expect_sequence(const YAML::Node &node, const std::string &what) const {
  if (!node.IsSequence())
    fail(node, fmt::format("{} must be a list", what));
}

double YamlReader::read_number(const YAML::Node &node, const std::string &what,
                               std::optional<sim::Quantity> q) const {
  if (!node.IsScalar())
    fail(node, fmt::format("{} must be a number", what));
  double v = 0;
  if (!YAML::convert<double>::decode(node, v)) {
    if (!q)
      fail(node, fmt::format("{} must be a number, got '{}'", what, node.Scalar()));
    try {
      v = sim::parse_quantity(node.Scalar(), *q);
    } catch (const std::invalid_argument &e) {
      fail(node, fmt::format("{}: {}", what, e.what()));
    }
  }
  if (!std::isfinite(v))
    fail(node, fmt::format("{} must be finite, got '{}'", what, node.Scalar()));
  if (q == sim::Quantity::length && std::abs(v) > sim::kMaxLength)
    fail(node, fmt::format("{} = {:.6g} m is beyond +-{:g} m, the largest length a scenario takes",
                           what, v, sim::kMaxLength));
  return v;
}

double YamlReader::number(const YAML::Node &node, const std::string &what) const {
  return read_number(node, what, std::nullopt);
}

double YamlReader::number(const YAML::Node &node, const std::string &what, sim::Quantity q) const {
  return read_number(node, what, q);
}

double YamlReader::number(const YAML::Node &map, const std::string &key, double fallback) const {
  const auto node = map[key];
  return node ? number(node, key) : fallback;
}

double YamlReader::number(const YAML::Node &map, const std::string &key, double fallback,
                          sim::Quantity q) const {
  const auto node = map[key];
  return node ? number(node, key, q) : fallback;
}

std::optional<double> YamlReader::optional_number(const YAML::Node &map,
                                                  const std::string &key) const {
  const auto node = map[key];
  if (!node)
    return std::nullopt;
  return number(node, key);
}

double YamlReader::bounded(const YAML::Node &map, const std::string &key, double fallback,
                           double lo, double hi, bool lo_open, bool hi_open) const {
  return read_bounded(map, key, fallback, lo, hi, lo_open, hi_open, std::nullopt);
}

double YamlReader::bounded(const YAML::Node &map, const std::string &key, double fallback,
                           double lo, double hi, sim::Quantity q, bool lo_open,
                           bool hi_open) const {
  return read_bounded(map, key, fallback, lo, hi, lo_open, hi_open, q);
}

double YamlReader::read_bounded(const YAML::Node &map, const std::string &key, double fallback,
                                double lo, double hi, bool lo_open, bool hi_open,
                                std::optional<sim::Quantity> q) const {
  const auto node = map[key];
  if (!node)
    return fallback;
  const double v = read_number(node, key, q);
  const bool ok = (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok) {
    const auto bound = [](double b) {
      return std::isinf(b) ? std::string(b > 0 ? "inf" : "-inf") : fmt::format("{}", b);
    };
    fail(node, fmt::format("{} = {}{} is out of range {}{}, {}{}", key, v,
                           q ? std::string(" ") + sim::default_unit(*q) : "", lo_open ? '(' : '[',
                           bound(lo), bound(hi), hi_open ? ')' : ']'));
  }
  return v;
}

void YamlReader::warn(const YAML::Node &at, const std::string &message) const {
  const auto mark = at.Mark();
  warnings_.push_back(mark.is_null() ? fmt::format("{}: warning: {}", file_, message)
                                     : fmt::format("{}:{}:{}: warning: {}", file_, mark.line + 1,
                                                   mark.column + 1, message));
}

long long YamlReader::integer(const YAML::Node &node, const std::string &what) const {
  const double v = number(node, what);
  if (v != std::floor(v) || std::abs(v) > 9.0e15)
    fail(node, fmt::format("{} must be a whole number, got '{}'", what, node.Scalar()));
  return static_cast<long long>(v);
}

int YamlReader::whole(const YAML::Node &map, const std::string &key, int fallback, int lo,
                      int hi) const {
  const auto node = map[key];
  if (!node)
    return fallback;
  const long long v = integer(node, key);
  if (v < lo || v > hi)
    fail(node, fmt::format("{} = {} is out of range [{}, {}]", key, v, lo, hi));
  return static_cast<int>(v);
}

std::optional<std::uint64_t> YamlReader::optional_seed(const YAML::Node &map,
                                                       const std::string &key) const {
  const auto node = map[key];
  if (!node)
    return std::nullopt;
  // Any 64-bit seed: derived noise seeds use the whole range.
  std::uint64_t v = 0;
  if (!node.IsScalar() || !YAML::convert<std::uint64_t>::decode(node, v) ||
      node.Scalar().find_first_not_of("0123456789") != std::string::npos)
    fail(node, fmt::format("{} must be a whole number in [0, 2^64), got '{}'", key,
                           node.IsScalar() ? node.Scalar() : "a map or list"));
  return v;
}

bool YamlReader::boolean(const YAML::Node &map, const std::string &key, bool fallback) const {
  const auto node = map[key];
  if (!node)
    return fallback;
  bool v = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, v))
    fail(node, fmt::format("{} must be true or false", key));
  return v;
}

std::string YamlReader::text(const YAML::Node &node, const std::string &what) const {
  if (!node.IsScalar())
    fail(node, fmt::format("{} must be a string", what));
  return node.Scalar();
}

std::string YamlReader::text(const YAML::Node &map, const std::string &key,
                             const std::string &fallback) const {
  const auto node = map[key];
  return node ? text(node, key) : fallback;
}

std::string YamlReader::choice(const YAML::Node &map, const std::string &key,
                               const std::string &fallback,
                               const std::set<std::string> &choices) const {
  const std::string v = text(map, key, fallback);
  if (!choices.count(v)) {
    std::string list;
    for (const auto &c : choices)
      list += (list.empty() ? "" : ", ") + c;
    fail(map[key], fmt::format("{} '{}' is not one of {}{}", key, v, list,
                               predictor::did_you_mean(v, choices)));
  }
  return v;
}

std::array<double, 3> YamlReader::triple(const YAML::Node &map, const std::string &key,
                                         std::array<double, 3> fallback,
                                         std::optional<sim::Quantity> q) const {
  const auto node = map[key];
  if (!node)
    return fallback;
  if (node.IsScalar()) {
    const double v = read_number(node, key, q);
    return {v, v, v};
  }
  if (!node.IsSequence() || node.size() != 3)
    fail(node, fmt::format("{} must be a number or a list of three numbers", key));
  return {read_number(node[0], key, q), read_number(node[1], key, q), read_number(node[2], key, q)};
}

YAML::Node load_yaml_map(const YamlReader &r, const std::filesystem::path &path,
                         const std::string &what) {
  std::ifstream in(path);
  if (!in)
    throw ScenarioError(fmt::format("{}: cannot open the {} file", path.string(), what));
  std::ostringstream text;
  text << in.rdbuf();
  const YAML::Node root = r.load(text.str());
  if (!root || !root.IsMap())
    throw ScenarioError(fmt::format("{}: the {} is empty or not a map", path.string(), what));
  return root;
}

} // namespace chaostrack::scenarios::detail
