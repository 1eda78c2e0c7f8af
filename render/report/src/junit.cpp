// Written by hand: no Debian XML library the project uses writes XML, and
// JUnit needs only elements, attributes and escaping.
#include "chaostrack/report/junit.hpp"

#include "chaostrack/report/results_folder.hpp"

#include <fmt/format.h>

namespace chaostrack::report {

std::string xml_escape(const std::string &text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    switch (c) {
    case '&':
      out += "&amp;";
      break;
    case '<':
      out += "&lt;";
      break;
    case '>':
      out += "&gt;";
      break;
    case '"':
      out += "&quot;";
      break;
    default:
      if (c < 0x20 && c != '\t' && c != '\n' && c != '\r')
        out += "\xEF\xBF\xBD"; // not allowed in XML 1.0
      else
        out += static_cast<char>(c);
    }
  }
  return out;
}

void add_expectation_cases(TestSuite &suite, const nlohmann::json &outcomes) {
  if (!outcomes.is_array())
    return;
  for (const auto &o : outcomes) {
    TestCase c;
    const std::string scenario = o.value("scenario", suite.name);
    c.classname = scenario;
    c.name = fmt::format("expect {} {}", o.value("predictor", ""), o.value("metric", ""));
    if (scenario != suite.name) // a sweep's curve: name the setting
      c.name += " (" + scenario + ")";
    // Names unique within the suite (two expectations on one subject, say):
    // a CI's report keys its cases by name.
    int same = 0;
    for (const auto &other : suite.cases)
      same += other.name == c.name || other.name.rfind(c.name + " #", 0) == 0;
    if (same > 0)
      c.name += fmt::format(" #{}", same + 1);
    const std::string message = o.value("message", "");
    if (!o.value("passed", false))
      c.failure = message;
    c.detail = message;
    suite.cases.push_back(std::move(c));
  }
}

TestSuite run_suite(const nlohmann::json &m, double seconds) {
  TestSuite s;
  s.name = m.value("scenario", "");
  s.seconds = seconds;
  for (const auto &p : m["predictors"]) {
    TestCase c;
    c.classname = s.name;
    c.name = "run " + p.value("name", "");
    const double mean_us = json_number(p["step_time_us"], "mean").value_or(0.0);
    c.seconds = mean_us * m.value("samples", 0) * 1e-6;
    const auto rmse = json_number(p, "rmse_3d");
    c.detail = rmse ? fmt::format("3-D RMSE {:.4g} m", *rmse) : "nothing scored";
    if (p.contains("unscored")) // a predictor that scored nothing fails its run
      c.error = c.detail = p["unscored"].get<std::string>();
    s.cases.push_back(std::move(c));
  }
  if (m.contains("expectations"))
    add_expectation_cases(s, m["expectations"]);
  return s;
}

TestSuite folder_suite(const std::string &name, double seconds,
                       const std::vector<std::pair<std::string, std::string>> &runs,
                       const nlohmann::json &outcomes) {
  TestSuite suite;
  suite.name = name;
  suite.seconds = seconds;
  for (const auto &[run, error] : runs) {
    TestCase c;
    c.classname = name;
    c.name = "run " + run;
    if (!error.empty())
      c.error = error, c.detail = error;
    suite.cases.push_back(c);
  }
  add_expectation_cases(suite, outcomes);
  return suite;
}

TestSuite failed_run_suite(const std::string &scenario, const std::vector<std::string> &predictors,
                           const std::string &message, double seconds) {
  TestSuite s;
  s.name = scenario;
  s.seconds = seconds;
  for (const auto &p : predictors) {
    TestCase c;
    c.classname = scenario;
    c.name = "run " + p;
    c.error = message;
    c.detail = message;
    s.cases.push_back(std::move(c));
  }
  return s;
}

std::string junit_xml(const std::vector<TestSuite> &suites, const std::string &name) {
  int tests = 0, failures = 0, errors = 0;
  double seconds = 0;
  for (const auto &s : suites) {
    seconds += s.seconds;
    for (const auto &c : s.cases) {
      ++tests;
      failures += c.failure.has_value();
      errors += c.error.has_value();
    }
  }
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += fmt::format("<testsuites name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"{}\" "
                   "time=\"{:.3f}\">\n",
                   xml_escape(name), tests, failures, errors, seconds);
  for (std::size_t i = 0; i < suites.size(); ++i) {
    const auto &s = suites[i];
    int f = 0, e = 0;
    for (const auto &c : s.cases) {
      f += c.failure.has_value();
      e += c.error.has_value();
    }
    x += fmt::format("  <testsuite name=\"{}\" id=\"{}\" tests=\"{}\" failures=\"{}\" "
                     "errors=\"{}\" skipped=\"0\" time=\"{:.3f}\">\n",
                     xml_escape(s.name), i, s.cases.size(), f, e, s.seconds);
    for (const auto &c : s.cases) {
      x += fmt::format("    <testcase name=\"{}\" classname=\"{}\" time=\"{:.6f}\"",
                       xml_escape(c.name), xml_escape(c.classname), c.seconds);
      if (c.failure)
        x += fmt::format(">\n      <failure message=\"{}\" type=\"expectation\">{}</failure>\n"
                         "    </testcase>\n",
                         xml_escape(*c.failure), xml_escape(c.detail));
      else if (c.error)
        x += fmt::format(">\n      <error message=\"{}\" type=\"run\">{}</error>\n"
                         "    </testcase>\n",
                         xml_escape(*c.error), xml_escape(c.detail));
      else if (!c.detail.empty())
        x += fmt::format(">\n      <system-out>{}</system-out>\n    </testcase>\n",
                         xml_escape(c.detail));
      else
        x += "/>\n";
    }
    x += "  </testsuite>\n";
  }
  x += "</testsuites>\n";
  return x;
}

void write_junit(const std::filesystem::path &path, const std::vector<TestSuite> &suites,
                 const std::string &name) {
  write_text_file(path, junit_xml(suites, name));
}

} // namespace chaostrack::report
