// The files a sharded sweep writes: results.shard-I-of-N.jsonl, one per shard.
#include "chaostrack/scenarios/sweeps/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace chaostrack::scenarios {
namespace {

// "123" -> 123; anything else (empty, a sign, over 6 digits) -> -1. (No
// std::regex: GCC 12 warns inside it under the sanitizers.)
int small_number(const std::string &s) {
  if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos)
    return -1;
  return std::stoi(s);
}

bool is_shard_file(const std::string &name) {
  const std::string head = "results.shard-", tail = ".jsonl";
  if (name.size() <= head.size() + tail.size() || name.compare(0, head.size(), head) != 0 ||
      name.compare(name.size() - tail.size(), tail.size(), tail) != 0)
    return false;
  const std::string middle = name.substr(head.size(), name.size() - head.size() - tail.size());
  const auto of = middle.find("-of-");
  return of != std::string::npos && small_number(middle.substr(0, of)) >= 0 &&
         small_number(middle.substr(of + 4)) > 0;
}

} // namespace

std::optional<std::pair<int, int>> parse_shard(const std::string &text) {
  const auto slash = text.find('/');
  const int index = small_number(text.substr(0, slash));
  const int count = slash == std::string::npos ? -1 : small_number(text.substr(slash + 1));
  if (index < 0 || count < 0)
    return std::nullopt;
  return std::make_pair(index, count);
}

std::filesystem::path shard_results_file(const std::filesystem::path &directory, int shard_index,
                                         int shard_count) {
  return directory / fmt::format("results.shard-{}-of-{}.jsonl", shard_index, shard_count);
}

std::vector<std::filesystem::path> shard_results_files(const std::filesystem::path &directory) {
  std::vector<std::filesystem::path> files;
  if (std::filesystem::is_directory(directory))
    for (const auto &e : std::filesystem::directory_iterator(directory))
      if (is_shard_file(e.path().filename().string()))
        files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

} // namespace chaostrack::scenarios
