#pragma once
// Every random stream of a run derived from one master seed along a path
// (predictor index and run, then axis and role inside a predictor), never by
// adding: seeds a + 1 and b share nothing, so no two streams start alike.
// The mixing is std::seed_seq's, which the C++ standard specifies exactly.
#include <cstddef>
#include <cstdint>
#include <initializer_list>

namespace chaostrack::predictor {

std::uint64_t derive_seed(std::uint64_t seed, std::initializer_list<std::uint64_t> path);

// The `seed` of predictor `index` in run `run` of a run (or comparison)
// seeded with `master`; below 2^53 (kMaxSeed), so it is written exactly.
std::uint64_t predictor_seed(std::uint64_t master, std::size_t index, std::uint64_t run = 0);

// Roles of the streams inside one axis of a predictor.
enum SeedRole : std::uint64_t { kFirstSearch = 0, kWarmSearch = 1, kWeights = 2 };

} // namespace chaostrack::predictor
