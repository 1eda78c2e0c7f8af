#include "chaostrack/report/results_folder.hpp"

#include "chaostrack/sim/csv_output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <sstream>

namespace chaostrack::report {

namespace fs = std::filesystem;

RunRecord read_run_folder(const fs::path &folder) {
  const fs::path file = folder / "metrics.json";
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw ResultsFolderError(fmt::format("{}: cannot read", file.string()));
  RunRecord r;
  r.directory = folder;
  try {
    r.metrics = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception &e) {
    throw ResultsFolderError(fmt::format("{}: not JSON: {}", file.string(), e.what()));
  }
  const auto schema = r.metrics.value("schema", std::string());
  if (schema.rfind("chaostrack.metrics/", 0) != 0 || !r.metrics.contains("predictors") ||
      !r.metrics["predictors"].is_array())
    throw ResultsFolderError(
        fmt::format("{}: not a chaostrack metrics file (schema '{}')", file.string(), schema));
  r.scenario = r.metrics.value("scenario", folder.filename().string());
  return r;
}

std::vector<RunRecord> read_results_folder(const fs::path &folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw ResultsFolderError(fmt::format("{}: not a folder", folder.string()));
  if (fs::exists(folder / "metrics.json"))
    return {read_run_folder(folder)};
  std::vector<RunRecord> runs;
  for (const auto &entry : fs::directory_iterator(folder, ec))
    if (entry.is_directory() && fs::exists(entry.path() / "metrics.json"))
      runs.push_back(read_run_folder(entry.path()));
  if (runs.empty())
    throw ResultsFolderError(fmt::format(
        "{}: not a results folder (no metrics.json in it or in its subfolders)", folder.string()));
  std::sort(runs.begin(), runs.end(),
            [](const RunRecord &a, const RunRecord &b) { return a.scenario < b.scenario; });
  return runs;
}

std::optional<double> json_number(const nlohmann::json &j, const char *key) {
  if (!j.is_object())
    return std::nullopt;
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number())
    return std::nullopt;
  return it->get<double>();
}

void write_text_file(const fs::path &path, const std::string &text) {
  std::error_code ec;
  if (path.has_parent_path())
    fs::create_directories(path.parent_path(), ec);
  sim::AtomicOutputFile out(path);
  out.stream() << text;
  out.commit();
}

} // namespace chaostrack::report
