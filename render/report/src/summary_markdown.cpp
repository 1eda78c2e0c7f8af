#include "chaostrack/report/summary_markdown.hpp"

#include <fmt/format.h>

namespace chaostrack::report {

namespace fs = std::filesystem;

std::string cell(const std::optional<double> &v) { return v ? fmt::format("{:.4g}", *v) : "-"; }

namespace {

std::string link(const fs::path &target, const fs::path &summary_file) {
  const fs::path base = fs::absolute(summary_file).parent_path();
  return fs::absolute(target).lexically_relative(base).generic_string();
}

} // namespace

std::string summary_markdown(const std::vector<RunRecord> &runs,
                             const std::vector<FailedRun> &failed, const fs::path &summary_file) {
  int checked = 0, missed = 0;
  std::string failures;
  for (const auto &r : runs)
    for (const auto &o : r.metrics.value("expectations", nlohmann::json::array())) {
      ++checked;
      if (!o.value("passed", false)) {
        ++missed;
        failures += fmt::format("- **{}** {} {}: {}\n", r.scenario, o.value("predictor", ""),
                                o.value("metric", ""), o.value("message", ""));
      }
    }
  for (const auto &f : failed)
    failures += fmt::format("- **{}**: the run failed: {}\n", f.scenario, f.message);

  std::string md = "## chaostrack results\n\n";
  md += fmt::format("{} scenario(s) run, {} failed; expectations: {} passed, {} failed.\n\n",
                    runs.size() + failed.size(), failed.size(), checked - missed, missed);
  if (!failures.empty())
    md += "### Failures\n\n" + failures + "\n";
  for (const auto &r : runs) {
    md += fmt::format("### {}\n\n", r.scenario);
    const auto description = r.metrics.value("description", std::string());
    if (!description.empty())
      md += description + "\n\n";
    md += "| predictor | scored | 3-D RMSE (m) | max 3-D error (m) | step median (us) |\n";
    md += "|---|---:|---:|---:|---:|\n";
    for (const auto &p : r.metrics["predictors"]) {
      const auto &truth = p.value("against_truth", nlohmann::json::object());
      md +=
          fmt::format("| {} | {} | {} | {} | {} |\n", p.value("name", ""), truth.value("scored", 0),
                      cell(json_number(p, "rmse_3d")), cell(json_number(p, "max_error_3d")),
                      cell(json_number(p.value("step_time_us", nlohmann::json()), "median")));
    }
    std::string files;
    for (const char *f : {"report.html", "video.mp4", "metrics.json"})
      if (fs::exists(r.directory / f))
        files += fmt::format("{}[{}]({})", files.empty() ? "" : " · ", f,
                             link(r.directory / f, summary_file));
    md += "\n" + (files.empty() ? std::string() : files + "\n\n");
  }
  return md;
}

std::string folder_summary_markdown(const std::string &title, const std::string &description,
                                    const nlohmann::json &outcomes,
                                    const std::string &table_markdown) {
  std::string md = fmt::format("## {}\n\n", title);
  if (!description.empty())
    md += description + "\n\n";
  std::string failures;
  std::size_t failed = 0;
  for (const auto &e : outcomes)
    if (!e.at("passed").get<bool>()) {
      ++failed;
      failures +=
          fmt::format("- **{}** {} {}: {}\n", e.at("scenario").get<std::string>(),
                      e.at("predictor").get<std::string>(), e.at("metric").get<std::string>(),
                      e.at("message").get<std::string>());
    }
  md += fmt::format("Expectations: {} checked, {} failed.\n\n", outcomes.size(), failed);
  if (!failures.empty())
    md += "### Failures\n\n" + failures + "\n";
  md += table_markdown + "\n";
  return md;
}

} // namespace chaostrack::report
