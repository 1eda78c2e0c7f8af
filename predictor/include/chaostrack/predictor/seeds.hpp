#pragma once
// Every random stream of a run derived from one master seed along a path
// (predictor name and run, then axis and role inside a predictor), never by
// adding: seeds a + 1 and b share nothing, so no two streams start alike.
// The mixing is std::seed_seq's, which the C++ standard specifies exactly.
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace chaostrack::predictor {

std::uint64_t derive_seed(std::uint64_t seed, std::initializer_list<std::uint64_t> path);

// FNV-1a (64 bits) of `key`'s bytes: a hash the code fixes, unlike
// std::hash, so a label's seed is the same on every machine.
std::uint64_t key_hash(std::string_view key);

// The `seed` of the predictor called `key` (its label, else its type; see
// seed_keys) in run `run` of a run, sweep or comparison seeded with
// `master`: from its name, not its place, so reordering the list changes no
// predictor's stream. Below 2^53 (kMaxSeed), so it is written exactly.
std::uint64_t predictor_seed(std::uint64_t master, std::string_view key, std::uint64_t run = 0);

// Each name's seed key: the name, and for its k-th repeat (k >= 2) "name#k",
// so that two unlabelled entries of one type draw streams of their own.
std::vector<std::string> seed_keys(const std::vector<std::string> &names);

// Roles of the streams inside one axis of a predictor.
enum SeedRole : std::uint64_t { kFirstSearch = 0, kWarmSearch = 1, kWeights = 2 };

} // namespace chaostrack::predictor
