#pragma once
// The scenario file room: lists of seeds as files and options write them
// (`train_seeds: "101-110"`, `--train-seeds 1-10,12`).
#include <cstdint>
#include <string>
#include <vector>

namespace chaostrack::scenarios {

// "1-10", "1,3,5-7": seeds, ascending ranges; throws std::invalid_argument
// naming the item.
std::vector<std::uint64_t> parse_seed_list(const std::string &text);
// The other way: "1-10,12".
std::string seed_list_text(const std::vector<std::uint64_t> &seeds);

} // namespace chaostrack::scenarios
