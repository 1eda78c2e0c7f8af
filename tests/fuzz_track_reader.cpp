// libFuzzer target for the track readers (CSV, IGC, GPX): any input either
// loads or is refused with a ScenarioError; anything else (a crash, another
// exception, a sanitizer report) is a bug. What loads must hold strictly
// increasing times and finite positions within sim::kMaxLength. The first
// byte picks the reader (0xF0-0xF3: IGC with GPS or pressure altitude, GPX)
// or the CSV column form and time unit; the rest is the file.
#include "chaostrack/scenarios/tracks/flight_logs.hpp"
#include "chaostrack/scenarios/tracks/recorded_track.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/sim/units.hpp"

#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {
std::filesystem::path file;

[[noreturn]] void bug(const std::string &what) {
  std::fprintf(stderr, "fuzz: %s\n", what.c_str());
  std::abort();
}
} // namespace

extern "C" int LLVMFuzzerInitialize(int *, char ***) {
  file = std::filesystem::temp_directory_path() /
         ("chaostrack-fuzz-track-" + std::to_string(::getpid()) + ".csv");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  using namespace chaostrack::scenarios;
  if (size == 0)
    return 0;
  TrackFormat format;
  const std::uint8_t pick = data[0];
  format.columns = pick % 4 == 0   ? "auto"
                   : pick % 4 == 1 ? "xyz"
                   : pick % 4 == 2 ? "geodetic"
                                   : "map";
  if (format.columns == "map")
    format.column_map = {{"t", "#1"}, {"x", "X"}, {"y", "#3"}, {"z", "z"}};
  format.time_unit = pick / 4 % 3 == 0 ? "s" : pick / 4 % 3 == 1 ? "ms" : "iso8601";
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char *>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  RecordedTrack track;
  try {
    if (pick >= 0xF0 && pick % 4 < 2)
      track = load_track_igc(file, pick % 4 == 0 ? IgcAltitude::gps : IgcAltitude::pressure,
                             std::nullopt);
    else if (pick >= 0xF0)
      track = load_track_gpx(file, std::nullopt);
    else
      track = load_track_csv(file, format, std::nullopt);
  } catch (const ScenarioError &) {
    return 0; // refused with a clear message: fine
  }
  if (track.t.size() < 2 || track.t.size() != track.position.size())
    bug("a loaded track has fewer than 2 samples or unequal columns");
  for (std::size_t k = 0; k < track.t.size(); ++k) {
    if (!std::isfinite(track.t[k]) || (k > 0 && !(track.t[k] > track.t[k - 1])))
      bug("a loaded track's times are not finite and strictly increasing");
    if (!track.position[k].allFinite() ||
        track.position[k].cwiseAbs().maxCoeff() > chaostrack::sim::kMaxLength)
      bug("a loaded track holds a position that is not finite or beyond kMaxLength");
  }
  return 0;
}
