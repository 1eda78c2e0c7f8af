#include "chaostrack/scenarios/run/run_outputs.hpp"

#include "chaostrack/sim/csv_output.hpp"

#include <fstream>
#include <string>

namespace chaostrack::scenarios {

void write_suite_summary(const std::filesystem::path &file,
                         const std::vector<std::filesystem::path> &run_directories) {
  sim::AtomicOutputFile summary(file);
  bool header = true;
  for (const auto &dir : run_directories) {
    std::ifstream in(dir / "metrics.csv");
    std::string line;
    for (bool first = true; std::getline(in, line); first = false)
      if (!first || header)
        summary.stream() << line << '\n';
    header = false;
  }
  summary.commit();
}

} // namespace chaostrack::scenarios
