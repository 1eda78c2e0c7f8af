#include "chaostrack/scenarios/file/seed_list.hpp"

#include "chaostrack/predictor/parameter_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace chaostrack::scenarios {

std::string seed_list_text(const std::vector<std::uint64_t> &s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    std::size_t j = i;
    while (j + 1 < s.size() && s[j + 1] == s[j] + 1)
      ++j;
    out += (out.empty() ? "" : ",") +
           (j > i ? fmt::format("{}-{}", s[i], s[j]) : fmt::format("{}", s[i]));
    i = j;
  }
  return out;
}

std::vector<std::uint64_t> parse_seed_list(const std::string &text) {
  std::vector<std::uint64_t> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    const auto dash = item.find('-', 1);
    const auto whole = [&](const std::string &s) {
      std::size_t used = 0;
      unsigned long long v = 0;
      try {
        v = std::stoull(s, &used);
      } catch (const std::exception &) {
        used = 0;
      }
      if (s.empty() || used != s.size() || s[0] == '-' || v > predictor::kMaxSeed)
        throw std::invalid_argument(
            fmt::format("'{}' is not a seed or a range of seeds (e.g. 1-10)", item));
      return static_cast<std::uint64_t>(v);
    };
    const std::uint64_t a = whole(item.substr(0, dash));
    const std::uint64_t b = dash == std::string::npos ? a : whole(item.substr(dash + 1));
    if (b < a || b - a > 100000)
      throw std::invalid_argument(fmt::format("'{}' is an empty or inverted range", item));
    for (std::uint64_t s = a; s <= b; ++s)
      out.push_back(s);
    start = end + 1;
  }
  return out;
}

} // namespace chaostrack::scenarios
