#include "chaostrack/predictor/seeds.hpp"

#include "chaostrack/predictor/parameter_table.hpp"

#include <array>
#include <random>
#include <vector>

namespace chaostrack::predictor {

std::uint64_t derive_seed(std::uint64_t seed, std::initializer_list<std::uint64_t> path) {
  std::vector<std::uint32_t> words;
  words.reserve(2 * (path.size() + 1));
  const auto push = [&](std::uint64_t v) {
    words.push_back(static_cast<std::uint32_t>(v));
    words.push_back(static_cast<std::uint32_t>(v >> 32));
  };
  push(seed);
  for (std::uint64_t v : path)
    push(v);
  std::seed_seq sequence(words.begin(), words.end());
  std::array<std::uint32_t, 2> out{};
  sequence.generate(out.begin(), out.end());
  return (static_cast<std::uint64_t>(out[1]) << 32) | out[0];
}

std::uint64_t predictor_seed(std::uint64_t master, std::size_t index, std::uint64_t run) {
  return derive_seed(master, {static_cast<std::uint64_t>(index), run}) & kMaxSeed;
}

} // namespace chaostrack::predictor
