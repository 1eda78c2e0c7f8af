#include "chaostrack/report/html_report.hpp"

#include "chaostrack/report/junit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>

namespace chaostrack::report {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char *kStyle = R"(
body{font:15px/1.45 system-ui,sans-serif;margin:2em auto;max-width:1320px;padding:0 1em;color:#222}
h1{font-size:1.6em;margin-bottom:.2em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ddd}
table{border-collapse:collapse;margin:.5em 0}th,td{padding:.25em .7em;border-bottom:1px solid #e4e4e4}
th{background:#f3f3f3;text-align:left;cursor:pointer;user-select:none}td.n{text-align:right;font-variant-numeric:tabular-nums}
tr.fail td{background:#fde8e8}span.pass{color:#1a7f37;font-weight:600}span.fail{color:#c62828;font-weight:600}
figure{display:inline-block;margin:.5em 1em .5em 0;vertical-align:top}figcaption{color:#555;font-size:.9em}
img{max-width:100%;border:1px solid #ddd}video{max-width:100%;background:#000}.meta{color:#555}
)";

// Click a header to sort its column (numbers as numbers, "-" last).
constexpr const char *kScript = R"(
document.querySelectorAll('table.sortable th').forEach(function(th,i){th.addEventListener('click',function(){
var tb=th.closest('table').tBodies[0],rows=Array.from(tb.rows),up=th.dataset.up!=='1';th.dataset.up=up?'1':'0';
function key(r){var t=r.cells[i].textContent.trim(),v=parseFloat(t);return isNaN(v)?(t==='-'?Infinity:t):v;}
rows.sort(function(a,b){var x=key(a),y=key(b);return (x<y?-1:x>y?1:0)*(up?1:-1);});rows.forEach(function(r){tb.appendChild(r);});});});
var v=document.querySelector('video');if(v){var info=document.getElementById('video-info');
v.addEventListener('loadedmetadata',function(){info.textContent='duration '+v.duration.toFixed(2)+' s, '+v.videoWidth+'x'+v.videoHeight;info.dataset.duration=v.duration;});
v.addEventListener('error',function(){info.textContent='this browser cannot play video.mp4 (written as mp4v? run with --video-codec avc1)';});}
)";

std::string page(const std::string &title, const std::string &body) {
  return fmt::format("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
                     "<meta name=\"viewport\" content=\"width=device-width\">"
                     "<title>{}</title><style>{}</style></head>\n<body>\n{}\n<script>{}</script>\n"
                     "</body></html>\n",
                     html_escape(title), kStyle, body, kScript);
}

std::string num(const std::optional<double> &v) { return html_escape(cell(v)); }

std::string expectations_section(const json &outcomes) {
  if (!outcomes.is_array() || outcomes.empty())
    return "";
  int failed = 0;
  std::string rows;
  for (const auto &o : outcomes) {
    const bool ok = o.value("passed", false);
    failed += !ok;
    rows += fmt::format("<tr class=\"{}\"><td><span class=\"{}\">{}</span></td><td>{}</td>"
                        "<td>{}</td><td>{}</td><td>{}</td></tr>\n",
                        ok ? "pass" : "fail", ok ? "pass" : "fail", ok ? "PASS" : "FAIL",
                        html_escape(o.value("scenario", "")), html_escape(o.value("predictor", "")),
                        html_escape(o.value("metric", "")), html_escape(o.value("message", "")));
  }
  return fmt::format("<h2>Expectations: {} passed, {} failed</h2>\n<table class=\"sortable\" "
                     "id=\"expectations\"><thead><tr><th>result</th><th>scenario</th>"
                     "<th>predictor</th><th>metric</th><th>measured</th></tr></thead><tbody>\n{}"
                     "</tbody></table>\n",
                     outcomes.size() - failed, failed, rows);
}

std::string horizon_label(const json &h) {
  return fmt::format("{} ({:g} s)", h.value("horizon", 1), h.value("seconds", 0.0));
}

std::string metrics_section(const json &m) {
  const auto &preds = m["predictors"];
  std::vector<json> horizons;
  if (!preds.empty() && preds[0].contains("horizons"))
    for (const auto &h : preds[0]["horizons"])
      horizons.push_back(h);
  std::string head = "<th>predictor</th><th>type</th><th>scored</th>";
  for (const auto &h : horizons)
    head += fmt::format("<th>3-D RMSE (m) at {}</th>", html_escape(horizon_label(h)));
  head += "<th>max 3-D error (m)</th><th>fraction above threshold</th><th>coverage 95 %</th>"
          "<th>95 % region, mean semi-axis (m)</th><th>whole space</th>"
          "<th>step median (us)</th>";
  std::string rows;
  for (const auto &p : preds) {
    const auto truth = p.value("against_truth", json::object());
    rows += fmt::format("<tr><td>{}</td><td>{}</td><td class=\"n\">{}</td>",
                        html_escape(p.value("name", "")), html_escape(p.value("type", "")),
                        truth.value("scored", 0));
    for (const auto &h : horizons) {
      std::optional<double> v;
      for (const auto &ph : p.value("horizons", json::array()))
        if (ph.value("horizon", 0) == h.value("horizon", 0)) {
          const auto t = ph.value("against_truth", json::object());
          if (t.value("scored", 0) > 0)
            v = json_number(t, "rmse_3d");
        }
      rows += fmt::format("<td class=\"n\">{}</td>", num(v));
    }
    const bool scored = truth.value("scored", 0) > 0;
    // Coverage beside the region's size, flagged where it says little.
    const json regions = p.value("consistency", json());
    std::string coverage = num(json_number(regions, "coverage_95"));
    if (regions.is_object())
      for (const auto &flag : regions.value("flags", json::array()))
        coverage += fmt::format(" <span class=\"flag\" title=\"{}\">!</span>",
                                html_escape(flag.get<std::string>()));
    const auto whole = json_number(regions, "whole_space_share");
    rows += fmt::format("<td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>"
                        "<td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>"
                        "</tr>\n",
                        num(scored ? json_number(p, "max_error_3d") : std::nullopt),
                        num(scored ? json_number(truth, "fraction_above_threshold") : std::nullopt),
                        coverage, num(json_number(regions, "sharpness_95")),
                        whole ? fmt::format("{:.1f} %", 100 * *whole) : std::string("-"),
                        num(json_number(p.value("step_time_us", json()), "median")));
  }
  return fmt::format("<h2>Metrics (against the truth)</h2>\n<table class=\"sortable\" "
                     "id=\"metrics\"><thead><tr>{}</tr></thead><tbody>\n{}</tbody></table>\n",
                     head, rows);
}

struct Figure {
  const char *file, *caption;
};
const Figure kRunFigures[] = {
    {"trajectory.png", "the track, the measurements and each predictor's predictions"},
    {"errors.png", "3-D error of each predictor over time"},
    {"horizon_errors.png", "3-D RMSE against the horizon"},
    {"block_mae.png", "mean absolute error per block of samples"},
    {"nees.png", "NEES of the predicted covariances"},
    {"weights.png", "the weights a mixture or an IMM gives its components over time"},
    {"step_time.png", "wall time of a step"}};

std::string figure(const std::string &file, const std::string &caption) {
  return fmt::format("<figure><img src=\"{0}\" alt=\"{1}\" loading=\"lazy\"><figcaption>{0}: {1}"
                     "</figcaption></figure>\n",
                     html_escape(file), html_escape(caption));
}

std::string csv_table(const fs::path &file) {
  std::ifstream in(file);
  std::string line, rows, head;
  for (bool first = true; std::getline(in, line); first = false) {
    std::vector<std::string> cells;
    std::string c;
    bool quoted = false;
    for (char ch : line) {
      if (ch == '"')
        quoted = !quoted;
      else if (ch == ',' && !quoted)
        cells.push_back(std::exchange(c, {}));
      else
        c += ch;
    }
    cells.push_back(c);
    std::string tr;
    for (const auto &cell_text : cells)
      tr += first ? "<th>" + html_escape(cell_text) + "</th>"
                  : "<td>" + html_escape(cell_text) + "</td>";
    (first ? head : rows) += "<tr>" + tr + "</tr>\n";
  }
  return fmt::format("<table class=\"sortable\"><thead>{}</thead><tbody>\n{}</tbody></table>\n",
                     head, rows);
}

} // namespace

std::string html_escape(const std::string &text) {
  std::string out = xml_escape(text);
  std::string::size_type at = 0;
  while ((at = out.find('\'', at)) != std::string::npos)
    out.replace(at, 1, "&#39;"), at += 5;
  return out;
}

void write_run_report(const RunRecord &run) {
  const auto &m = run.metrics;
  std::string b = fmt::format("<h1>{}</h1>\n", html_escape(run.scenario));
  const auto description = m.value("description", std::string());
  if (!description.empty())
    b += fmt::format("<p>{}</p>\n", html_escape(description));
  std::vector<std::string> horizons;
  for (const auto &h : m.value("horizons", json::array()))
    horizons.push_back(std::to_string(h.get<int>()));
  b += fmt::format("<p class=\"meta\">seed {}, {} samples every {:g} s, horizons {} samples; "
                   "warm-up {} samples</p>\n",
                   m.value("seed", 0), m.value("samples", 0), m.value("interval_s", 0.0),
                   fmt::join(horizons, ", "), m.value("warmup", 0));
  b += expectations_section(m.value("expectations", json::array()));
  b += metrics_section(m);
  if (fs::exists(run.directory / "video.mp4"))
    b += "<h2>Error video</h2>\n<video controls preload=\"metadata\" src=\"video.mp4\" "
         "width=\"1280\"></video>\n<p class=\"meta\" id=\"video-info\">loading video.mp4</p>\n";
  std::string figures;
  for (const auto &f : kRunFigures)
    if (fs::exists(run.directory / f.file))
      figures += figure(f.file, f.caption);
  if (!figures.empty())
    b += "<h2>Plots</h2>\n" + figures;
  std::string files;
  for (const char *f : {"metrics.json", "metrics.csv", "trajectory.csv", "scenario.resolved.yaml"})
    if (fs::exists(run.directory / f))
      files += fmt::format("<li><a href=\"{0}\">{0}</a></li>", f);
  b += "<h2>Files</h2>\n<ul>" + files + "</ul>\n";
  write_text_file(run.directory / "report.html", page(run.scenario + " - chaostrack", b));
}

void write_suite_index(const fs::path &root, const std::vector<RunRecord> &runs,
                       const std::vector<FailedRun> &failed, const std::string &title) {
  std::string rows;
  json outcomes = json::array();
  for (const auto &r : runs) {
    std::string best = "-";
    std::optional<double> best_rmse;
    for (const auto &p : r.metrics["predictors"])
      if (const auto v = json_number(p, "rmse_3d");
          v && p.value("against_truth", json::object()).value("scored", 0) > 0 &&
          (!best_rmse || *v < *best_rmse))
        best_rmse = v, best = p.value("name", "");
    int checked = 0, missed = 0;
    for (const auto &o : r.metrics.value("expectations", json::array())) {
      outcomes.push_back(o);
      ++checked;
      missed += !o.value("passed", false);
    }
    const auto rel = fs::absolute(r.directory).lexically_relative(fs::absolute(root));
    const std::string link = (rel / "report.html").generic_string();
    rows += fmt::format("<tr class=\"{}\"><td><a href=\"{}\">{}</a></td><td>{}</td><td>{}</td>"
                        "<td class=\"n\">{}</td><td class=\"n\">{}</td><td>{}</td></tr>\n",
                        missed ? "fail" : "pass", html_escape(link), html_escape(r.scenario),
                        html_escape(r.metrics.value("description", "")), html_escape(best),
                        num(best_rmse), r.metrics["predictors"].size(),
                        checked == 0
                            ? std::string("-")
                            : fmt::format("<span class=\"{}\">{}/{} passed</span>",
                                          missed ? "fail" : "pass", checked - missed, checked));
  }
  for (const auto &f : failed)
    rows += fmt::format("<tr class=\"fail\"><td>{}</td><td colspan=\"5\"><span class=\"fail\">"
                        "run failed</span>: {}</td></tr>\n",
                        html_escape(f.scenario), html_escape(f.message));
  std::string b = fmt::format("<h1>{}</h1>\n<p class=\"meta\">{} scenarios, {} failed runs</p>\n",
                              html_escape(title), runs.size() + failed.size(), failed.size());
  b += fmt::format("<table class=\"sortable\" id=\"scenarios\"><thead><tr><th>scenario</th>"
                   "<th>description</th><th>best predictor</th><th>its 3-D RMSE (m)</th>"
                   "<th>predictors</th><th>expectations</th></tr></thead><tbody>\n{}</tbody>"
                   "</table>\n",
                   rows);
  b += expectations_section(outcomes);
  write_text_file(root / "index.html", page(title, b));
}

void write_folder_index(const fs::path &folder, const FolderPage &p) {
  if (p.page == "index.html") // a run's report keeps its outcomes in metrics.json
    write_text_file(folder / "expectations.json", p.expectations.dump(2) + "\n");
  std::string b = fmt::format("<h1>{}</h1>\n", html_escape(p.title));
  if (!p.description.empty())
    b += fmt::format("<p>{}</p>\n", html_escape(p.description));
  b += expectations_section(p.expectations);
  for (const auto &t : p.tables)
    if (fs::exists(folder / t))
      b += fmt::format("<h2>{}</h2>\n", html_escape(t)) + csv_table(folder / t);
  if (fs::exists(folder / "video.mp4"))
    b += "<h2>Video</h2>\n<video src=\"video.mp4\" controls preload=\"metadata\" "
         "style=\"max-width:100%\"></video>\n";
  std::vector<std::string> images;
  std::error_code ec;
  for (const auto &e : fs::directory_iterator(folder, ec))
    if (e.path().extension() == ".png")
      images.push_back(e.path().filename().string());
  std::sort(images.begin(), images.end());
  if (!images.empty()) {
    b += "<h2>Plots</h2>\n";
    for (const auto &i : images)
      b += figure(i, fs::path(i).stem().string());
  }
  write_text_file(folder / p.page, page(p.title, b));
}

} // namespace chaostrack::report
