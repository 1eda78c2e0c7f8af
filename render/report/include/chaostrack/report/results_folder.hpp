#pragma once
// A results folder: one run (metrics.json in it) or a suite (a metrics.json
// in each of its subfolders), as `chaostrack run` writes them.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace chaostrack::report {

// Not a results folder, or an unreadable metrics.json: bad input (exit 2).
class ResultsFolderError : public std::invalid_argument {
public:
  using std::invalid_argument::invalid_argument;
};

struct RunRecord {
  std::string scenario;
  std::filesystem::path directory;
  nlohmann::json metrics; // metrics.json
};

// Sorted by scenario. Throws ResultsFolderError.
std::vector<RunRecord> read_results_folder(const std::filesystem::path &folder);
RunRecord read_run_folder(const std::filesystem::path &folder);

// A number of metrics.json: none for null or absent (nothing scored).
std::optional<double> json_number(const nlohmann::json &j, const char *key);

// Writes `text` to `path` atomically (a temporary name, then rename).
void write_text_file(const std::filesystem::path &path, const std::string &text);

} // namespace chaostrack::report
