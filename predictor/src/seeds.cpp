#include "chaostrack/predictor/seeds.hpp"

#include "chaostrack/predictor/parameter_table.hpp"

#include <array>
#include <map>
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

std::uint64_t key_hash(std::string_view key) {
  std::uint64_t h = 0xcbf29ce484222325ULL; // the FNV-1a offset basis and prime
  for (const unsigned char c : key) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::uint64_t predictor_seed(std::uint64_t master, std::string_view key, std::uint64_t run) {
  return derive_seed(master, {key_hash(key), run}) & kMaxSeed;
}

std::vector<std::string> seed_keys(const std::vector<std::string> &names) {
  std::map<std::string, int> seen;
  std::vector<std::string> keys;
  keys.reserve(names.size());
  for (const auto &n : names) {
    const int k = ++seen[n];
    keys.push_back(k == 1 ? n : n + "#" + std::to_string(k));
  }
  return keys;
}

} // namespace chaostrack::predictor
