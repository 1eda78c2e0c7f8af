// Seed derivation: one derivation for every stream, none added.
#include "chaostrack/predictor/parameter_table.hpp"
#include "chaostrack/predictor/seeds.hpp"

#include <gtest/gtest.h>

#include <random>
#include <set>

using namespace chaostrack::predictor;

TEST(Seeds, AreStdSeedSeqOfTheWordsOfThePath) {
  // Independently: the 32-bit halves, low first, into std::seed_seq.
  std::seed_seq s{0x89abcdefu, 0x01234567u, 5u, 0u, 7u, 0u};
  std::uint32_t out[2];
  s.generate(out, out + 2);
  const std::uint64_t expected = (std::uint64_t{out[1]} << 32) | out[0];
  EXPECT_EQ(derive_seed(0x0123456789abcdefULL, {5, 7}), expected);
  // A predictor's: its name's FNV-1a hash for the index. FNV-1a of "a" is
  // (offset basis ^ 0x61) * prime mod 2^64 = 0xaf63dc4c8601ec8c.
  EXPECT_EQ(key_hash("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(key_hash(""), 0xcbf29ce484222325ULL);
  std::seed_seq named{0x89abcdefu, 0x01234567u, 0x8601ec8cu, 0xaf63dc4cu, 7u, 0u};
  named.generate(out, out + 2);
  EXPECT_EQ(predictor_seed(0x0123456789abcdefULL, "a", 7),
            ((std::uint64_t{out[1]} << 32) | out[0]) & kMaxSeed);
}

TEST(Seeds, ComeFromTheNameNotThePlaceAndRepeatsGetTheirOwn) {
  EXPECT_EQ(seed_keys({"ours", "lstm", "ours", "ours"}),
            (std::vector<std::string>{"ours", "lstm", "ours#2", "ours#3"}));
  EXPECT_EQ(predictor_seed(1, "lstm"), predictor_seed(1, seed_keys({"ours", "lstm"})[1]));
  EXPECT_EQ(predictor_seed(1, "lstm"), predictor_seed(1, seed_keys({"lstm", "ours"})[0]));
  EXPECT_NE(predictor_seed(1, "ours"), predictor_seed(1, "ours#2"));
}

TEST(Seeds, NoTwoStreamsOfARunOrOfTwoRunsStartAlike) {
  // Every stream a comparison of 12 predictors x 3 axes x 3 roles draws in
  // runs 0 and 1 with master seeds 1 and 2: the first number of each differs,
  // and so does each seed. Adding (seed + axis, seed + 1 for the warm search,
  // seed + run) made axis 0's warm search repeat axis 1's first.
  std::set<std::uint64_t> seeds, first_draws;
  int streams = 0;
  for (std::uint64_t master : {1u, 2u})
    for (std::uint64_t run : {0u, 1u})
      for (std::size_t p = 0; p < 12; ++p) {
        const std::uint64_t s = predictor_seed(master, "p" + std::to_string(p), run);
        EXPECT_LE(s, kMaxSeed);
        for (std::uint64_t axis = 0; axis < 3; ++axis)
          for (std::uint64_t role : {kFirstSearch, kWarmSearch, kWeights}) {
            const std::uint64_t stream = derive_seed(derive_seed(s, {axis}), {role});
            seeds.insert(stream);
            first_draws.insert(std::mt19937_64(stream)());
            ++streams;
          }
      }
  EXPECT_EQ(seeds.size(), static_cast<std::size_t>(streams));
  EXPECT_EQ(first_draws.size(), static_cast<std::size_t>(streams));
}
